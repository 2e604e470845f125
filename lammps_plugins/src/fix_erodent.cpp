/* ----------------------------------------------------------------------
   erosim - fix ID group erodent keyword values ...

   Rigid polyhedral erodents against the SPH target particles of the group.  Every erodent is a
   rigid body (mass, centroid and inertia tensor computed exactly from its convex pieces and its
   density), integrated with velocity Verlet for translation and the symmetric principal-axis
   splitting of Dullweber, Leimkuhler & McLachlan for rotation.  Contact: every convex piece of
   an erodent whose signed distance phi to a particle's centre is below the contact radius r_c
   pushes the particle out along its normal by a penalty force k (r_c - phi), the pieces' forces
   adding as a DEM clump's (geometry/body_contact.h); phi is minus the depth below the nearest face
   inside, and outside the Euclidean distance to the piece (surface exact, the default) or the
   largest face-plane distance (surface planes); with optional normal damping and regularised
   Coulomb friction; the
   erodent gets the opposite force, applied at the particle, so linear and angular momentum of
   erodents plus target are conserved exactly.  Erodents touch each other through the same
   penalty law: surface points of one (vertices and edge points, r_c apart) inside another are
   pushed out along the nearest face of the one they entered, with equal and opposite forces
   at the point; while two erodents may touch, their forces are advanced in substeps of the
   step (an inner velocity Verlet, as in r-RESPA), enough for their stiffer contact
   (docs/fix_erodent.md).  The erodent state is replicated on every rank;
   contact forces and torques with the target are summed over ranks, those between erodents
   are computed alike on every rank.
------------------------------------------------------------------------- */

#include "fix_erodent.h"

#include "pair_sph_solid.h"
#include "sph_solid_fault.h"

#include "geometry/body_contact.h"
#include "geometry/contact_law.h"
#include "geometry/pair_substeps.h"
#include "guards/tunnel_depth.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "force.h"
#include "memory.h"
#include "update.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

using namespace LAMMPS_NS;
using namespace FixConst;
using erosim::Quat;
using erosim::Vec3;

static constexpr int NCOLS = 20;
static constexpr int MAX_SUBSTEPS = 1000;

// the inverse of the least mass a surface point of erodents a and b (radii ra, rb) has against a
// push, translation and rotation about the least principal moment (in 2D the unit thickness
// makes the moments about in-plane axes large, so the least is the one about z)
static double pair_inverse_mass(const erosim::ErodentBody &a, double ra, const erosim::ErodentBody &b, double rb)
{
  auto least = [](const erosim::ErodentBody &e) {
    double out = 1e300;
    for (double i : {e.principal.x, e.principal.y, e.principal.z})
      if (i > 0.0) out = std::min(out, i);
    return out;
  };
  return erosim::point_inverse_mass(a.mass, least(a), ra, b.mass, least(b), rb);
}

/* ---------------------------------------------------------------------- */

FixErodent::FixErodent(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), contact_radius(0.0), stiffness(0.0), stiffness_factor(1.0), stiffness_given(0),
    damping_ratio(0.0), mu(0.1), slip_velocity(0.0), exact_surface(1), tunnel_fraction(0.05), leave_height(-1e300),
    rest_fraction(0.0), rest_time(0.0),
    up_axis(domain->dimension == 2 ? 1 : 2), reach_rc(-1.0), in_reach(0), erodent_contact(1), body_points(0), substeps_given(0),
    substep_angle(0.1), substeps(1), substeps_used(1), pair_h(0.0), dtv(0.0), dtf(0.0), contact_energy(0.0),
    friction_work(0.0), damping_work(0.0), traj_every(0), vtk_every(0), traj_fp(nullptr)
{
  // integrates its own bodies, not atoms: no time_integrate flag (the target has its own fix)
  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 11;
  array_flag = 1;
  size_array_cols = NCOLS;
  global_freq = 1;
  extscalar = 1;
  extvector = 0;
  extarray = 0;
  energy_global_flag = 1;
  restart_global = 1;
  dynamic_group_allow = 0;

  std::string definitions;
  std::string source = "fix erodent";
  int iarg = 3;
  auto need = [&](int n, const std::string &key) {
    if (iarg + n >= narg) error->all(FLERR, "fix erodent: keyword '{}' needs {} value(s)", key, n);
  };
  while (iarg < narg) {
    const std::string key = arg[iarg];
    if (key == "file") {
      need(1, key);
      std::ifstream in(arg[iarg + 1]);
      if (!in) error->all(FLERR, "fix erodent: cannot open erodent file '{}'", arg[iarg + 1]);
      std::stringstream ss;
      ss << in.rdbuf();
      definitions += ss.str() + "\n";
      source = std::string("file ") + arg[iarg + 1];
      iarg += 2;
    } else if (key == "body") {
      std::string text = "erodent";
      int k = iarg + 1;
      for (; k < narg && strcmp(arg[k], "end") != 0; ++k) text += std::string(" ") + arg[k];
      if (k >= narg) error->all(FLERR, "fix erodent: inline 'body' definition needs a closing 'end'");
      definitions += text + " end\n";
      iarg = k + 1;
    } else if (key == "radius") {
      need(1, key);
      contact_radius = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(contact_radius > 0.0)) error->all(FLERR, "fix erodent: radius = {} must be > 0", contact_radius);
      iarg += 2;
    } else if (key == "stiffness") {
      need(1, key);
      if (strcmp(arg[iarg + 1], "auto") != 0) {
        stiffness = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (!(stiffness > 0.0)) error->all(FLERR, "fix erodent: stiffness = {} must be > 0 (or auto)", stiffness);
        stiffness_given = 1;
      }
      iarg += 2;
    } else if (key == "stiffness_factor") {
      need(1, key);
      stiffness_factor = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(stiffness_factor > 0.0 && stiffness_factor <= 100.0))
        error->all(FLERR, "fix erodent: stiffness_factor = {} must be in (0, 100]", stiffness_factor);
      iarg += 2;
    } else if (key == "damping") {
      need(1, key);
      damping_ratio = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(damping_ratio >= 0.0 && damping_ratio <= 1.0))
        error->all(FLERR, "fix erodent: damping = {} (fraction of critical) must be in [0, 1]", damping_ratio);
      iarg += 2;
    } else if (key == "friction") {
      need(1, key);
      mu = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(mu >= 0.0 && mu <= 2.0)) error->all(FLERR, "fix erodent: friction = {} must be in [0, 2]", mu);
      iarg += 2;
    } else if (key == "slip_velocity") {
      need(1, key);
      slip_velocity = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(slip_velocity > 0.0)) error->all(FLERR, "fix erodent: slip_velocity = {} must be > 0", slip_velocity);
      iarg += 2;
    } else if (key == "surface") {
      need(1, key);
      if (strcmp(arg[iarg + 1], "exact") == 0)
        exact_surface = 1;
      else if (strcmp(arg[iarg + 1], "planes") == 0)
        exact_surface = 0;
      else
        error->all(FLERR, "fix erodent: surface = '{}' must be exact or planes", arg[iarg + 1]);
      iarg += 2;
    } else if (key == "tunnel_depth") {
      need(1, key);
      if (strcmp(arg[iarg + 1], "off") == 0) {
        tunnel_fraction = 0.0;
      } else {
        tunnel_fraction = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (!(tunnel_fraction > 0.0 && tunnel_fraction <= 10.0))
          error->all(FLERR, "fix erodent: tunnel_depth = {} must be in (0, 10] (a fraction of the erodent's size) or off",
                     tunnel_fraction);
      }
      iarg += 2;
    } else if (key == "leave_height") {
      need(1, key);
      leave_height = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (key == "at_rest") {
      need(2, key);
      rest_fraction = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      rest_time = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      if (!(rest_fraction > 0.0 && rest_fraction < 1.0))
        error->all(FLERR, "fix erodent: at_rest fraction = {} must be in (0, 1) (of the launch kinetic energy)",
                   rest_fraction);
      if (!(rest_time > 0.0)) error->all(FLERR, "fix erodent: at_rest time = {} must be > 0 (seconds)", rest_time);
      iarg += 3;
    } else if (key == "up") {
      need(1, key);
      const std::string axis = arg[iarg + 1];
      if (axis != "y" && axis != "z")
        error->all(FLERR, "fix erodent: up = {} must be y or z (the target's outward normal)", axis);
      if (axis == "z" && domain->dimension == 2)
        error->all(FLERR, "fix erodent: up = z in a 2D run: the 2D target's outward normal is +y");
      up_axis = axis == "y" ? 1 : 2;
      iarg += 2;
    } else if (key == "erodent_contact") {
      need(1, key);
      erodent_contact = utils::logical(FLERR, arg[iarg + 1], false, lmp);
      iarg += 2;
    } else if (key == "erodent_substeps") {
      need(1, key);
      if (strcmp(arg[iarg + 1], "auto") == 0) {
        substeps_given = 0;
      } else {
        substeps_given = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
        if (substeps_given < 1 || substeps_given > MAX_SUBSTEPS)
          error->all(FLERR, "fix erodent: erodent_substeps = {} must be in [1, {}] or auto", substeps_given,
                     MAX_SUBSTEPS);
      }
      iarg += 2;
    } else if (key == "substep_angle") {
      need(1, key);
      substep_angle = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(substep_angle > 0.0 && substep_angle <= 1.0))
        error->all(FLERR, "fix erodent: substep_angle = {} must be in (0, 1] (radians a substep)", substep_angle);
      iarg += 2;
    } else if (key == "trajectory") {
      need(2, key);
      traj_every = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      traj_file = arg[iarg + 2];
      if (traj_every < 1) error->all(FLERR, "fix erodent: trajectory interval = {} must be >= 1", traj_every);
      iarg += 3;
    } else if (key == "vtk") {
      need(2, key);
      vtk_every = utils::inumeric(FLERR, arg[iarg + 1], false, lmp);
      vtk_prefix = arg[iarg + 2];
      if (vtk_every < 1) error->all(FLERR, "fix erodent: vtk interval = {} must be >= 1", vtk_every);
      iarg += 3;
    } else {
      error->all(FLERR,
                 "fix erodent: unknown keyword '{}'; allowed: file, body, radius, stiffness, stiffness_factor, "
                 "damping, friction, slip_velocity, tunnel_depth, leave_height, at_rest, up, erodent_contact, "
                 "erodent_substeps, "
                 "substep_angle, trajectory, vtk",
                 key);
    }
  }
  if (definitions.empty()) error->all(FLERR, "fix erodent: no erodents; give 'file path' or 'body ... end'");
  read_definitions(definitions, source);
  size_array_rows = static_cast<int>(bodies.size());
  // the launch energies come from the definitions: a restart read later replaces the state
  launch_ke.resize(bodies.size());
  for (size_t e = 0; e < bodies.size(); ++e) launch_ke[e] = compute_array(static_cast<int>(e), 16);
  rest.assign(bodies.size(), erosim::RestClock());

  if (comm->me == 0 && traj_every) {
    traj_fp = fopen(traj_file.c_str(), "w");
    if (!traj_fp) error->one(FLERR, "fix erodent: cannot open trajectory file '{}'", traj_file);
    fprintf(traj_fp, "# erosim erodent trajectory: step time id x y z vx vy vz wx wy wz qw qx qy qz fx fy fz ke "
                     "contacts active\n");
  }
}

/* ---------------------------------------------------------------------- */

FixErodent::~FixErodent()
{
  if (traj_fp) fclose(traj_fp);
}

/* ---------------------------------------------------------------------- */

int FixErodent::setmask()
{
  return INITIAL_INTEGRATE | POST_FORCE | FINAL_INTEGRATE | END_OF_STEP;
}

/* ---------------------------------------------------------------------- */

void FixErodent::read_definitions(const std::string &text, const std::string &source)
{
  std::vector<erosim::ErodentSpec> specs;
  const std::string err = erosim::parse_erodents(text, specs);
  if (!err.empty()) error->all(FLERR, "fix erodent: {}: {}", source, err);
  for (const auto &s : specs) {
    erosim::ErodentBody b;
    const std::string berr = erosim::build_body(s, domain->dimension, b);
    if (!berr.empty()) error->all(FLERR, "fix erodent: {}: {}", source, berr);
    bodies.push_back(b);
  }
  dyn.assign(bodies.size(), Dynamic());
}

/* ---------------------------------------------------------------------- */

double FixErodent::target_modulus()
{
  auto *pair = dynamic_cast<PairSPHSolid *>(force->pair_match("sph/solid", 1));
  if (!pair) error->all(FLERR, "fix erodent: needs pair_style sph/solid for the target");
  double modulus = 0.0;
  for (int t = 1; t <= atom->ntypes; t++) {
    const auto *m = pair->material(t);
    if (!m) continue;
    modulus = std::max(modulus, erosim::bulk_modulus0(m->eos, m->rho0) + 4.0 * m->shear_modulus / 3.0);
  }
  return modulus;
}

/* ---------------------------------------------------------------------- */

void FixErodent::init()
{
  if (contact_radius == 0.0 && !atom->radius_flag)
    error->all(FLERR, "fix erodent: the atom style has no radius; give 'radius r' (half the particle spacing)");
  double rmax = contact_radius;
  if (contact_radius == 0.0) {
    double local = 0.0;
    for (int i = 0; i < atom->nlocal; i++)
      if (atom->mask[i] & groupbit) local = std::max(local, atom->radius[i]);
    MPI_Allreduce(&local, &rmax, 1, MPI_DOUBLE, MPI_MAX, world);
    if (!(rmax > 0.0)) error->all(FLERR, "fix erodent: the target particles have zero radius; give 'radius r'");
  }
  const double modulus = target_modulus();
  if (!stiffness_given) {
    // (K + 4G/3) dx^(d-2): the stiffness of one particle's volume, so that a particle on the
    // contact spring oscillates with period 2 pi dx / c_L (c_L the target's longitudinal wave
    // speed), about 17 CFL steps at cfl 0.3 and h = 1.2 dx
    const double dx = 2.0 * rmax;
    stiffness = modulus * (domain->dimension == 3 ? dx : 1.0);
  }
  stiffness *= stiffness_given ? 1.0 : stiffness_factor;
  if (slip_velocity == 0.0) {
    double vmax = 0.0;
    for (const auto &b : bodies) vmax = std::max(vmax, erosim::norm(b.v));
    slip_velocity = vmax > 0.0 ? 1.0e-3 * vmax : 1.0e-6;
  }
  // depth limit of the tunnelling stop: r_c plus a fraction of the size of the erodent's
  // in-plane section (2D: the volume over the extruded length) or of the body (3D)
  tunnel_limit.assign(bodies.size(), 0.0);
  body_size.assign(bodies.size(), 0.0);
  for (size_t e = 0; e < bodies.size(); ++e) {
    double zlo = 1e300, zhi = -1e300;
    for (const auto &p : bodies[e].pieces)
      for (const auto &vtx : p.vertices) {
        zlo = std::min(zlo, vtx.z);
        zhi = std::max(zhi, vtx.z);
      }
    const int dim = domain->dimension;
    const double measure = (dim == 2 && zhi > zlo) ? bodies[e].volume / (zhi - zlo) : bodies[e].volume;
    body_size[e] = erosim::equivalent_radius(measure, dim);
    tunnel_limit[e] = erosim::tunnel_depth_limit(rmax, tunnel_fraction, body_size[e]);
  }
  reach_rc = -1.0;    // the particle radii may have changed since the last run
  // surface points for contact between erodents, as far apart as the contact radius: the
  // scale the target contact resolves, and fine enough that an edge crossing is caught early
  // (in 2D the in-plane outline's: the bounding radius also spans the unit thickness, so two
  // erodents would always look close)
  samples.assign(bodies.size(), {});
  sample_radius.assign(bodies.size(), 0.0);
  for (size_t e = 0; e < bodies.size(); ++e)
    for (const auto &piece : bodies[e].pieces)
      for (const auto &x : erosim::surface_samples(piece, rmax, domain->dimension == 2)) {
        samples[e].push_back(x);
        sample_radius[e] = std::max(sample_radius[e], erosim::norm(x));
      }
  reset_dt();
}

/* ----------------------------------------------------------------------
   per erodent, the radius about its centroid within which a particle of contact radius rc
   can touch it: in 3D that of its pieces grown by rc along their face normals, which reaches
   offset / sin(half the angle) beyond a sharp edge, farther than the bounding radius plus rc
   (a particle first tested there would start deep in contact and create penalty energy); in
   2D the bounding radius plus rc, which the unit-thickness extent already makes large
------------------------------------------------------------------------- */

void FixErodent::update_reach(double rc)
{
  if (rc == reach_rc) return;
  reach.assign(bodies.size(), 0.0);
  for (size_t e = 0; e < bodies.size(); ++e) {
    const auto &b = bodies[e];
    if (domain->dimension == 2) {
      reach[e] = b.bounding_radius + rc;
      continue;
    }
    for (const auto &piece : b.pieces) reach[e] = std::max(reach[e], erosim::offset_radius(piece, rc));
    // never below the old bound, and a little slack for rounding
    reach[e] = std::max(reach[e], b.bounding_radius + rc) * (1.0 + 1e-9);
  }
  reach_rc = rc;
}

/* ---------------------------------------------------------------------- */

void FixErodent::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
}

/* ---------------------------------------------------------------------- */

void FixErodent::activate_due()
{
  const double t = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  bool earlier_done = true;    // every erodent before e is done: struck and left, or at rest
  for (size_t e = 0; e < bodies.size(); ++e) {
    bool due;
    if (bodies[e].activate_with_previous)    // e > 0: the parser refuses it for the first
      due = dyn[e - 1].active != 0;
    else if (bodies[e].activate_after_previous)
      due = earlier_done && group_start_is_clear(static_cast<int>(e));
    else
      due = t >= bodies[e].activate_time * (1.0 - 1e-12);
    if (!dyn[e].active && due) {
      dyn[e].active = 1;
      dyn[e].checked = 0;
      dyn[e].touched = 0;
      rest[e] = erosim::RestClock();
      refuse_activation_inside(static_cast<int>(e));
    }
    earlier_done = earlier_done && is_done(e);
  }
}

/* ----------------------------------------------------------------------
   the surface samples of erodents ea and eb inside the other one (none when their sampling
   spheres are apart): for the contact between erodents and the activation check
------------------------------------------------------------------------- */

void FixErodent::erodent_hits(int ea, int eb, std::vector<ErodentHit> &hits) const
{
  hits.clear();
  const auto &A = bodies[ea];
  const auto &B = bodies[eb];
  // a point of one inside the other lies within both radii of the two centroids
  const double reach = sample_radius[ea] + sample_radius[eb];
  if (erosim::dot(A.x - B.x, A.x - B.x) > reach * reach) return;
  const bool two_d = domain->dimension == 2;
  double ra[3][3], rb[3][3];
  erosim::qmatrix(A.q, ra);
  erosim::qmatrix(B.q, rb);
  for (int side = 0; side < 2; ++side) {
    const auto &S = side ? B : A;
    const auto &O = side ? A : B;
    const auto &rs = side ? rb : ra;
    const auto &ro = side ? ra : rb;
    for (const auto &s : samples[side ? eb : ea]) {
      const Vec3 p = S.x + erosim::rotate(rs, s);
      const erosim::Penetration pen = erosim::penetration(O.pieces, erosim::rotate_back(ro, p - O.x), two_d);
      if (pen.depth > 0.0) hits.push_back({p, erosim::rotate(ro, pen.normal), pen.depth, side});
    }
  }
}

/* ----------------------------------------------------------------------
   the first active erodent (other than e) that erodent e overlaps, with the deepest of e's
   overlap samples, or -1: the shared test of the activation wait and the activation stop
------------------------------------------------------------------------- */

int FixErodent::active_overlap(int e, double &depth) const
{
  std::vector<ErodentHit> hits;
  for (int o = 0; o < static_cast<int>(bodies.size()); ++o) {
    if (o == e || !dyn[o].active) continue;
    erodent_hits(e, o, hits);
    if (hits.empty()) continue;
    depth = 0.0;
    for (const auto &h : hits) depth = std::max(depth, h.depth);
    return o;
  }
  return -1;
}

/* ----------------------------------------------------------------------
   erodent e (after_previous) and the with_previous erodents after it start clear of every
   active erodent: one that has left may still pass through their start places on its way
   up, so the group waits for it rather than start inside it (always clear without contact
   between erodents, which then pass through each other)
------------------------------------------------------------------------- */

bool FixErodent::group_start_is_clear(int e) const
{
  if (!erodent_contact) return true;
  const int n = static_cast<int>(bodies.size());
  double depth;
  for (int m = e; m < n && (m == e || bodies[m].activate_with_previous); ++m)
    if (active_overlap(m, depth) >= 0) return false;
  return true;
}

/* ----------------------------------------------------------------------
   an erodent activated inside another active one would be flung out of it by the penalty
   contact at the first step (far more energy than the impact has): stop, naming both
------------------------------------------------------------------------- */

void FixErodent::refuse_activation_inside(int e)
{
  if (!erodent_contact) return;
  double depth = 0.0;
  const int o = active_overlap(e, depth);
  if (o >= 0)
    error->all(FLERR,
               "fix erodent: erodent {} is activated at step {} overlapping erodent {} by {:.4g}{}: launch it "
               "later (activate after_previous, or a longer group time) or elsewhere (a wider impact area), or "
               "set erodent_contact no to let erodents pass through each other",
               bodies[e].id, update->ntimestep, bodies[o].id, depth,
               has_left(o) ? "" : ", which has not yet left the target");
}

/* ----------------------------------------------------------------------
   erodent e has struck the target and left it: active, touched since its activation, out of
   contact now and moving away from the surface (+y in 2D, keyword up in 3D); contacts are summed over
   the ranks, so every rank decides alike.  With leave_height, one turned away above it before
   touching (by another erodent of its launch group) has left too: it would otherwise hold back
   every later erodent for ever
------------------------------------------------------------------------- */

bool FixErodent::has_left(size_t e) const
{
  const auto &b = bodies[e];
  const int up = up_axis;
  const double v_up = erosim::component(b.v, up);
  const bool height_set = leave_height_given();
  if (!dyn[e].active || dyn[e].contacts != 0) return false;
  if (flight_misses_the_target(e)) return true;
  if (!((dyn[e].touched || height_set) && v_up > 0.0)) return false;
  if (!height_set) return true;
  // a contact flickers off between the episodes of one impact: the lowest vertex must also be
  // above leave_height
  double r[3][3];
  erosim::qmatrix(b.q, r);
  for (const auto &piece : b.pieces)
    for (const auto &v : piece.vertices) {
      const erosim::Vec3 x = b.x + erosim::rotate(r, v);
      if (erosim::component(x, up) <= leave_height) return false;
    }
  return true;
}

/* ----------------------------------------------------------------------
   at_rest: an erodent that has struck the target and stays in contact with a kinetic energy
   below rest_fraction of its launch's for rest_time is done (lodged in its crater, or rocking
   in it): what energy it has left can do at most that fraction of the impact's work, and
   without this it would hold the run to its time limit.  Contacts are summed over the ranks
   and the body state is replicated, so every rank decides alike
------------------------------------------------------------------------- */

void FixErodent::update_rest()
{
  const double t = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  for (size_t e = 0; e < bodies.size(); ++e) {
    if (rest[e].at_rest || !dyn[e].active) continue;
    const double ke = compute_array(static_cast<int>(e), 16);
    const double v_up = up_axis == 1 ? bodies[e].v.y : bodies[e].v.z;
    const bool resting =
        erosim::is_resting(dyn[e].touched != 0, dyn[e].contacts, v_up > 0.0, ke, rest_fraction, launch_ke[e]);
    if (!erosim::advance_rest(rest[e], resting, t, rest_time)) continue;
    if (comm->me == 0)
      utils::logmesg(lmp,
                     "fix erodent: erodent {} at rest at step {} (t = {:.6g} s): in contact ({} contacts now) or "
                     "sinking, with kinetic energy below {:.3g} of its launch's ({:.6g} J) for {:.3g} s; counted as "
                     "done\n",
                     bodies[e].id, update->ntimestep, t, dyn[e].contacts, rest_fraction, launch_ke[e], rest_time);
  }
}

/* ----------------------------------------------------------------------
   erodent e can never touch the target again: its straight flight from here (nothing but
   another erodent acts on it out of contact) never enters the box, which holds every target
   particle, grown on its non-periodic faces by the erodent's in-plane (3D: full) radius plus
   two contact radii.  So one knocked sideways in flight, off past the target's edge, has left
   too: it would otherwise hold back every later erodent for ever.  The top face (along up: y in
   2D, y or z in 3D) is raised to leave_height plus that radius where this is higher: the surface
   itself moves (spring-back, pile-up), which is why leave_height exists
------------------------------------------------------------------------- */

bool FixErodent::flight_misses_the_target(size_t e) const
{
  const auto &b = bodies[e];
  const int up = up_axis;
  const double radius = sample_radius[e];    // of its vertices (2D: in the plane), set in init()
  const double margin = radius + 2.0 * std::max(contact_radius, std::max(reach_rc, 0.0));
  const double x[3] = {b.x.x, b.x.y, b.x.z};
  const double v[3] = {b.v.x, b.v.y, b.v.z};
  // the times at which the ray x + v t (t >= 0) is inside every slab of the grown box
  double t_in = 0.0, t_out = std::numeric_limits<double>::infinity();
  for (int d = 0; d < domain->dimension; ++d) {
    if (domain->periodicity[d]) continue;
    const double lo = domain->boxlo[d] - margin;
    double hi = domain->boxhi[d] + margin;
    if (d == up && leave_height_given()) hi = std::max(hi, leave_height + radius);
    if (v[d] == 0.0) {
      if (x[d] < lo || x[d] > hi) return true;
      continue;
    }
    const double t1 = (lo - x[d]) / v[d], t2 = (hi - x[d]) / v[d];
    t_in = std::max(t_in, std::min(t1, t2));
    t_out = std::min(t_out, std::max(t1, t2));
  }
  return t_in > t_out;
}

/* ---------------------------------------------------------------------- */

void FixErodent::setup(int /*vflag*/)
{
  activate_due();
  compute_contacts();
  if (update->ntimestep == update->beginstep || update->ntimestep == 0) {
    if (traj_every) write_trajectory();
    if (vtk_every) write_vtk();
  }
}

/* ---------------------------------------------------------------------- */

void FixErodent::initial_integrate(int /*vflag*/)
{
  const int m = substeps_used = substeps;
  for (auto &d : dyn) d.substepped = d.substep_next;
  for (size_t e = 0; e < bodies.size(); ++e) {
    if (!dyn[e].active) continue;
    auto &b = bodies[e];
    const double dtfm = dtf / b.mass;
    if (m > 1 && dyn[e].substepped) {    // the target's half kick; the pair's come in substeps
      b.v = b.v + dtfm * dyn[e].force;
      b.L = b.L + dtf * dyn[e].torque;
      continue;
    }
    b.v = b.v + dtfm * (dyn[e].force + dyn[e].pair_force);
    b.L = b.L + dtf * (dyn[e].torque + dyn[e].pair_torque);
    b.x = b.x + dtv * b.v;
    erosim::free_rotation(b.q, b.L, b.principal, dtv);
  }
  if (m == 1) return;
  // r-RESPA: velocity Verlet of the pair forces in m substeps within the target's half kicks;
  // the last substep's closing half kick comes with the target's in final_integrate
  const double h = dtv / m, hf = dtf / m;
  for (int s = 0; s < m; ++s) {
    kick_pairs(hf);
    for (size_t e = 0; e < bodies.size(); ++e) {
      if (!dyn[e].active || !dyn[e].substepped) continue;
      auto &b = bodies[e];
      b.x = b.x + h * b.v;
      erosim::free_rotation(b.q, b.L, b.principal, h);
    }
    if (s + 1 == m) break;
    erodent_pair_forces(h, true);
    kick_pairs(hf);
    tally_erodent_work(h);
  }
}

/* ----------------------------------------------------------------------
   half kick hf of the pair forces on the substepped erodents
------------------------------------------------------------------------- */

void FixErodent::kick_pairs(double hf)
{
  for (size_t e = 0; e < bodies.size(); ++e) {
    if (!dyn[e].active || !dyn[e].substepped) continue;
    auto &b = bodies[e];
    b.v = b.v + (hf / b.mass) * dyn[e].pair_force;
    b.L = b.L + hf * dyn[e].pair_torque;
  }
}

/* ---------------------------------------------------------------------- */

void FixErodent::post_force(int /*vflag*/)
{
  activate_due();
  compute_contacts();
}

/* ---------------------------------------------------------------------- */

void FixErodent::final_integrate()
{
  const int m = substeps_used;
  for (size_t e = 0; e < bodies.size(); ++e) {
    if (!dyn[e].active) continue;
    auto &b = bodies[e];
    if (m > 1 && dyn[e].substepped) {
      b.v = b.v + (dtf / b.mass) * dyn[e].force + (dtf / m / b.mass) * dyn[e].pair_force;
      b.L = b.L + dtf * dyn[e].torque + (dtf / m) * dyn[e].pair_torque;
    } else {
      b.v = b.v + (dtf / b.mass) * (dyn[e].force + dyn[e].pair_force);
      b.L = b.L + dtf * (dyn[e].torque + dyn[e].pair_torque);
    }
  }
  // the forces of this evaluation close this step's last substep and open the next step's first
  tally_erodent_work(0.5 * (dtv / m + pair_h));
}

/* ----------------------------------------------------------------------
   work of the friction and damping forces between erodents over the time `weight` they act
   for, with the velocities at the end of the (sub)step: the forces were computed from the
   half-step velocities, which lead the end-of-step ones by half a kick, and a tally with those
   overstates the loss (by 1-6 % of the energy in a strongly damped collision of 30-90 steps);
   the step's own velocities keep it to the integrator's order
------------------------------------------------------------------------- */

void FixErodent::tally_erodent_work(double weight)
{
  for (const auto &w : body_work) {
    const auto &A = bodies[w.a];
    const auto &B = bodies[w.b];
    const Vec3 va = A.v + erosim::cross(erosim::angular_velocity(A.q, A.L, A.principal), w.p - A.x);
    const Vec3 vb = B.v + erosim::cross(erosim::angular_velocity(B.q, B.L, B.principal), w.p - B.x);
    friction_work -= weight * erosim::dot(w.friction, va - vb);
    damping_work -= weight * erosim::dot(w.damping, va - vb);
  }
  body_work.clear();
}

/* ---------------------------------------------------------------------- */

void FixErodent::end_of_step()
{
  const bigint step = update->ntimestep;
  if (rest_fraction > 0.0) update_rest();
  if (traj_every && step % traj_every == 0) write_trajectory();
  if (vtk_every && step % vtk_every == 0) write_vtk();
}

/* ----------------------------------------------------------------------
   penalty contact of every group particle with every active erodent; an erodent's first
   contact evaluation after it became active also checks that it does not start inside
------------------------------------------------------------------------- */

void FixErodent::compute_contacts()
{
  const int nbody = static_cast<int>(bodies.size());
  const bool two_d = domain->dimension == 2;
  const int up = up_axis;    // the target's outward normal: +y in 2D, +y or +z in 3D (keyword up)
  double rc_max = contact_radius;
  if (contact_radius == 0.0)
    for (int i = 0; i < atom->nlocal; i++) rc_max = std::max(rc_max, atom->radius[i]);
  update_reach(rc_max);
  double bottom, top;    // of the group along `up`, over all ranks
  group_extent(up, bottom, top);
  // an active erodent whose reach lies wholly above the highest group particle touches nothing:
  // it flies on (integrated as before) but is not tested, so erodents that struck and left cost
  // no contact tests, and the forces are exactly those of testing it
  std::vector<int> active;
  for (int e = 0; e < nbody; ++e) {
    dyn[e].force = Vec3();
    dyn[e].torque = Vec3();
    dyn[e].contacts = 0;
    if (!dyn[e].active) continue;
    const double centre_up = erosim::component(bodies[e].x, up);
    if (centre_up - reach[e] > top) continue;
    active.push_back(e);
  }
  in_reach = static_cast<int>(active.size());
  contact_energy = 0.0;
  if (active.empty()) {
    substeps = plan_substeps();
    contact_energy += erodent_pair_forces(update->dt / substeps, false);
    return;
  }

  struct Frame {
    double r[3][3];
    Vec3 x, v, w;
    double reach2;
  };
  std::vector<Frame> frames(active.size());
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t a = 0; a < active.size(); ++a) {
    const auto &b = bodies[active[a]];
    auto &fr = frames[a];
    erosim::qmatrix(b.q, fr.r);
    fr.x = b.x;
    fr.v = b.v;
    fr.w = erosim::angular_velocity(b.q, b.L, b.principal);
    const double r = reach[active[a]];
    fr.reach2 = r * r;
    const double c[3] = {b.x.x, b.x.y, b.x.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k] - r);
      hi[k] = std::max(hi[k], c[k] + r);
    }
  }

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const tagint *tag = atom->tag;
  const int nlocal = atom->nlocal;
  const double k = stiffness;
  const double dt = update->setupflag ? 0.0 : update->dt;
  double friction_inc = 0.0, damping_inc = 0.0;
  erosim::ParticleFault inside;
  std::vector<double> sums(7 * active.size() + 3, 0.0);
  // tunnelling: per active erodent the deepest particle beyond the depth limit
  std::vector<erosim::ParticleFault> tunnel(active.size());

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const Vec3 xi = {x[i][0], x[i][1], x[i][2]};
    if (xi.x < lo[0] || xi.x > hi[0] || xi.y < lo[1] || xi.y > hi[1] || xi.z < lo[2] || xi.z > hi[2]) continue;
    const double rc = contact_radius > 0.0 ? contact_radius : atom->radius[i];
    const double mi = atom->rmass ? atom->rmass[i] : atom->mass[type[i]];
    for (size_t a = 0; a < active.size(); ++a) {
      const auto &fr = frames[a];
      const Vec3 d = xi - fr.x;
      if (erosim::dot(d, d) > fr.reach2) continue;
      const auto &b = bodies[active[a]];
      const Vec3 p = erosim::rotate_back(fr.r, d);
      const Vec3 vi = {v[i][0], v[i][1], v[i][2]};
      const Vec3 vrel = vi - (fr.v + erosim::cross(fr.w, d));
      const double damper = 2.0 * damping_ratio * std::sqrt(k * mi);
      double deepest = -1e300;    // -phi of the piece the particle is deepest in
      // every piece within reach pushes with its own spring (body_contact.h: a clump's contacts)
      const int touching = erosim::for_each_piece_contact(b.pieces, p, rc, 1e-9 * rc, two_d, exact_surface,
                                                          [&](const erosim::PieceContact &c) {
        deepest = std::max(deepest, -c.phi);
        const double delta = rc - c.phi;
        const Vec3 n = erosim::rotate(fr.r, c.normal);
        const double vn = erosim::dot(vrel, n);
        const Vec3 vt = vrel - vn * n;
        const double spring = k * delta;
        const erosim::ContactForce cf =
            erosim::penalty_contact(spring, damper, vn, vt, mu, slip_velocity, update->dt, mi);
        Vec3 force = cf.fn * n + cf.ft;
        if (two_d) force.z = 0.0;
        f[i][0] += force.x;
        f[i][1] += force.y;
        f[i][2] += force.z;
        const Vec3 torque = erosim::cross(d, force);
        double *s = &sums[7 * a];
        s[0] -= force.x;
        s[1] -= force.y;
        s[2] -= force.z;
        s[3] -= torque.x;
        s[4] -= torque.y;
        s[5] -= torque.z;
        contact_energy += 0.5 * k * delta * delta;
        friction_inc -= dt * erosim::dot(cf.ft, vt);
        damping_inc -= dt * (cf.fn - spring) * vn;
      });
      if (touching == 0) continue;
      sums[7 * a + 6] += 1.0;    // particles in contact, once however many pieces they touch
      if (!dyn[active[a]].checked && deepest > 0.0) inside.record(tag[i], b.id, deepest, x[i]);
      if (tunnel_fraction > 0.0 && erosim::is_tunnelling(-deepest, tunnel_limit[active[a]]) &&
          deepest > tunnel[a].value) {
        tunnel[a] = erosim::ParticleFault();    // keep the deepest one
        tunnel[a].record(tag[i], b.id, deepest, x[i]);
      }
    }
  }

  erosim::ParticleFault first;
  if (erosim::gather_fault(world, inside, first))
    error->all(FLERR,
               "fix erodent: erodent {} starts inside the target: particle {} at ({:.6g}, {:.6g}, {:.6g}) is {:.4g} "
               "inside its surface; place the erodent clear of the target (gap > 0) or activate it later",
               first.code, first.tag, first.x[0], first.x[1], first.x[2], first.value);
  for (int e : active) dyn[e].checked = 1;

  if (tunnel_fraction > 0.0 && !update->setupflag) {
    for (size_t a = 0; a < active.size(); ++a) {
      if (erosim::gather_fault(world, tunnel[a], first)) {
        const auto &b = bodies[active[a]];
        error->all(FLERR,
                   "fix erodent: erodent {} (speed {:.4g}) is passing through the target at step {}: particle {} at "
                   "({:.6g}, {:.6g}, {:.6g}) is {:.4g} inside its surface, deeper than the contact radius + {} x the "
                   "erodent's size ({:.4g}); the penalty contact is too soft or the step too long for this speed: "
                   "raise stiffness_factor (now {}), lower cfl (fix sph/solid/integrate), refine the spacing, or "
                   "make a thin target deeper",
                   b.id, erosim::norm(b.v), update->ntimestep, first.tag, first.x[0], first.x[1], first.x[2],
                   first.value, tunnel_fraction, tunnel_limit[active[a]], stiffness_factor);
      }
    }
    stop_if_tunnelling(active, bottom);
  }

  const int n = static_cast<int>(sums.size());
  sums[n - 3] = contact_energy;
  sums[n - 2] = friction_inc;
  sums[n - 1] = damping_inc;
  std::vector<double> total(n);
  MPI_Allreduce(sums.data(), total.data(), n, MPI_DOUBLE, MPI_SUM, world);
  for (size_t a = 0; a < active.size(); ++a) {
    auto &dd = dyn[active[a]];
    const double *s = &total[7 * a];
    dd.force = {s[0], s[1], two_d ? 0.0 : s[2]};
    dd.torque = two_d ? Vec3{0.0, 0.0, s[5]} : Vec3{s[3], s[4], s[5]};
    dd.contacts = static_cast<int>(s[6]);
    if (dd.contacts > 0) dd.touched = 1;
  }
  contact_energy = total[n - 3];
  friction_work += total[n - 2];
  damping_work += total[n - 1];
  substeps = plan_substeps();
  contact_energy += erodent_pair_forces(update->dt / substeps, false);
}

/* ----------------------------------------------------------------------
   substeps of the pair forces for the coming step, and which erodents take them: those of the
   pairs that may touch within two steps (their surface spheres closing at their relative speed
   plus their spins at their radii); enough that the stiffest such pair, all its surface points
   on their springs against its least point mass, turns at most substep_angle a substep
   (erodent_substeps N: N for every close pair); 1 when no pair is close
------------------------------------------------------------------------- */

int FixErodent::plan_substeps()
{
  for (auto &d : dyn) d.substep_next = 0;
  if (!erodent_contact) return 1;
  int m = 1;
  const int nbody = static_cast<int>(bodies.size());
  std::vector<double> spin_speed(nbody, 0.0);    // spin times the surface radius
  for (int e = 0; e < nbody; ++e)
    if (dyn[e].active)
      spin_speed[e] = erosim::norm(erosim::angular_velocity(bodies[e].q, bodies[e].L, bodies[e].principal)) *
                      sample_radius[e];
  for (int a = 0; a < nbody; ++a) {
    if (!dyn[a].active) continue;
    const auto &A = bodies[a];
    for (int b = a + 1; b < nbody; ++b) {
      if (!dyn[b].active) continue;
      const auto &B = bodies[b];
      const double ra = sample_radius[a], rb = sample_radius[b];
      const double speed = erosim::norm(A.v - B.v) + spin_speed[a] + spin_speed[b];
      if (!erosim::may_touch_within(erosim::norm(A.x - B.x), ra, rb, speed, 2.0 * update->dt)) continue;
      dyn[a].substep_next = dyn[b].substep_next = 1;
      if (substeps_given) {
        m = substeps_given;
        continue;
      }
      const double inv_mass = pair_inverse_mass(A, ra, B, rb);
      const int points = static_cast<int>(samples[a].size() + samples[b].size());
      m = std::max(m, erosim::pair_substeps(stiffness * force->ftm2v * inv_mass, points, update->dt, substep_angle,
                                            MAX_SUBSTEPS));
    }
  }
  return m;
}

/* ----------------------------------------------------------------------
   penalty contact between active erodents, kept apart from the target's forces (the pair's are
   advanced in substeps, h long): every rank holds the same erodent state, so each computes the
   same forces and nothing is reduced.  A surface point of one erodent inside another, depth
   delta along the outward normal n of the face it is nearest to, gets the target contact's
   law; the damping of a pair is shared among its points so that the pair as a whole has the
   given fraction of critical damping, whatever the number of points in contact, and so is
   the friction's sticking limit (each point's share of the pair's least point mass).  inner:
   a substep's evaluation, of the substepped erodents only.  Returns the penalty energy.
------------------------------------------------------------------------- */

double FixErodent::erodent_pair_forces(double h, bool inner)
{
  for (auto &d : dyn)    // a substep's evaluation leaves the others' (zero: none is near) alone
    if (!inner || d.substepped) d.pair_force = d.pair_torque = Vec3();
  body_points = 0;
  body_work.clear();
  pair_h = h;
  if (!erodent_contact) return 0.0;
  const bool two_d = domain->dimension == 2;
  std::vector<int> moving;
  for (int e = 0; e < static_cast<int>(bodies.size()); ++e)
    if (dyn[e].active && (!inner || dyn[e].substepped)) moving.push_back(e);
  if (moving.size() < 2) return 0.0;
  const double k = stiffness;
  const bool tally = !update->setupflag;
  double energy = 0.0;
  std::vector<ErodentHit> hits;
  for (size_t i = 0; i < moving.size(); ++i)
    for (size_t j = i + 1; j < moving.size(); ++j) {
      const int ea = moving[i], eb = moving[j];
      auto &A = bodies[ea];
      auto &B = bodies[eb];
      erodent_hits(ea, eb, hits);
      if (hits.empty()) continue;
      const double m_red = A.mass * B.mass / (A.mass + B.mass);
      const double c_point = 2.0 * damping_ratio * std::sqrt(k * m_red / static_cast<double>(hits.size()));
      const double m_point = 1.0 / (pair_inverse_mass(A, sample_radius[ea], B, sample_radius[eb]) * hits.size());
      const Vec3 wa = erosim::angular_velocity(A.q, A.L, A.principal);
      const Vec3 wb = erosim::angular_velocity(B.q, B.L, B.principal);
      double deepest = 0.0;
      for (const auto &hit : hits) {
        deepest = std::max(deepest, hit.depth);
        // velocity of the sampling erodent's point relative to the other's at the same place
        const Vec3 va = A.v + erosim::cross(wa, hit.p - A.x), vb = B.v + erosim::cross(wb, hit.p - B.x);
        const Vec3 vrel = hit.sampler ? vb - va : va - vb;
        const double vn = erosim::dot(vrel, hit.n);
        const Vec3 vt = vrel - vn * hit.n;
        const double spring = k * hit.depth;
        const erosim::ContactForce cf = erosim::penalty_contact(spring, c_point, vn, vt, mu, slip_velocity, h, m_point);
        const double fn = cf.fn;
        const Vec3 &ft = cf.ft;
        Vec3 force = fn * hit.n + ft;    // on the sampling erodent
        if (two_d) force.z = 0.0;
        const Vec3 on_a = hit.sampler ? -1.0 * force : force;
        dyn[ea].pair_force = dyn[ea].pair_force + on_a;
        dyn[eb].pair_force = dyn[eb].pair_force - on_a;
        Vec3 ta = erosim::cross(hit.p - A.x, on_a), tb = erosim::cross(hit.p - B.x, -1.0 * on_a);
        if (two_d) ta = {0.0, 0.0, ta.z}, tb = {0.0, 0.0, tb.z};
        dyn[ea].pair_torque = dyn[ea].pair_torque + ta;
        dyn[eb].pair_torque = dyn[eb].pair_torque + tb;
        energy += 0.5 * k * hit.depth * hit.depth;
        if (tally) {
          Vec3 damp = (fn - spring) * hit.n, fric = ft;
          if (two_d) damp.z = fric.z = 0.0;
          body_work.push_back({ea, eb, hit.p, hit.sampler ? -1.0 * fric : fric, hit.sampler ? -1.0 * damp : damp});
        }
      }
      body_points += static_cast<int>(hits.size());
      const double limit = tunnel_fraction * std::min(body_size[ea], body_size[eb]);
      if (tunnel_fraction > 0.0 && !update->setupflag && deepest > limit)
        error->all(FLERR,
                   "fix erodent: erodents {} and {} interpenetrate by {:.4g} at step {}, more than {} x the smaller "
                   "one's size ({:.4g}), at a relative speed of {:.4g}: their penalty contact is too soft or the step "
                   "too long for that speed; raise {} (now {:.4g}), lower cfl (fix sph/solid/integrate), "
                   "or launch them farther apart (erodent_contact no lets them pass through each other)",
                   A.id, B.id, deepest, update->ntimestep, tunnel_fraction, limit, erosim::norm(A.v - B.v),
                   stiffness_given ? "stiffness" : "stiffness_factor", stiffness_given ? stiffness : stiffness_factor);
    }
  return energy;
}

/* ----------------------------------------------------------------------
   lowest and highest coordinate along `up` of the group's particles over all ranks, in one
   pass and one reduction (1e300 and -1e300: no particles)
------------------------------------------------------------------------- */

void FixErodent::group_extent(int up, double &bottom, double &top) const
{
  double local[2] = {-1e300, -1e300};    // -bottom, top: both reduced with MPI_MAX
  double **x = atom->x;
  const int *mask = atom->mask;
  for (int i = 0; i < atom->nlocal; i++)
    if (mask[i] & groupbit) {
      local[0] = std::max(local[0], -x[i][up]);
      local[1] = std::max(local[1], x[i][up]);
    }
  double global[2];
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, world);
  bottom = -global[0];
  top = global[1];
}

/* ----------------------------------------------------------------------
   an erodent whose centroid is below the lowest target particle (bottom, over all ranks) has
   gone through the target
------------------------------------------------------------------------- */

void FixErodent::stop_if_tunnelling(const std::vector<int> &active, double bottom)
{
  if (bottom >= 1e300) return;    // no target particles
  const int up = up_axis;
  for (int e : active) {
    const auto &b = bodies[e];
    const double c = erosim::component(b.x, up);
    if (c < bottom)
      error->all(FLERR,
                 "fix erodent: erodent {} (speed {:.4g}) has passed through the target at step {}: its centroid "
                 "({:.6g}) is below the lowest target particle ({:.6g}); make the target deeper, raise "
                 "stiffness_factor (now {}), lower cfl or refine the spacing",
                 b.id, erosim::norm(b.v), update->ntimestep, c, bottom, stiffness_factor);
  }
}

/* ---------------------------------------------------------------------- */

double FixErodent::compute_scalar()
{
  return contact_energy;
}

/* ----------------------------------------------------------------------
   1 contact (penalty) energy, 2 friction work, 3 damping work, 4 erodent kinetic energy,
   5 contacts, 6 active erodents, 7 erodents done: struck and left (has_left) or at rest (at_rest),
   8 active erodents within reach of the target (tested for contact this step),
   9 surface points of erodents inside other erodents (contacts between erodents),
   10 substeps of the forces between erodents planned for the next step (1: no pair close),
   11 erodents at rest (at_rest)
------------------------------------------------------------------------- */

double FixErodent::compute_vector(int n)
{
  if (n == 0) return contact_energy;
  if (n == 1) return friction_work;
  if (n == 2) return damping_work;
  if (n == 3) {
    double ke = 0.0;
    for (size_t e = 0; e < bodies.size(); ++e) ke += compute_array(static_cast<int>(e), 16);
    return ke;
  }
  if (n == 7) return in_reach;
  if (n == 8) return body_points;
  if (n == 9) return substeps;
  double count = 0.0;
  for (size_t e = 0; e < dyn.size(); ++e)
    count += (n == 4) ? dyn[e].contacts : (n == 5) ? dyn[e].active : (n == 10) ? rest[e].at_rest : is_done(e);
  return count;
}

/* ----------------------------------------------------------------------
   per erodent: x y z vx vy vz wx wy wz qw qx qy qz fx fy fz ke contacts active id
------------------------------------------------------------------------- */

double FixErodent::compute_array(int i, int j)
{
  const auto &b = bodies[i];
  const Vec3 w = erosim::angular_velocity(b.q, b.L, b.principal);
  switch (j) {
    case 0: return b.x.x;
    case 1: return b.x.y;
    case 2: return b.x.z;
    case 3: return b.v.x;
    case 4: return b.v.y;
    case 5: return b.v.z;
    case 6: return w.x;
    case 7: return w.y;
    case 8: return w.z;
    case 9: return b.q.w;
    case 10: return b.q.x;
    case 11: return b.q.y;
    case 12: return b.q.z;
    case 13: return dyn[i].force.x + dyn[i].pair_force.x;
    case 14: return dyn[i].force.y + dyn[i].pair_force.y;
    case 15: return dyn[i].force.z + dyn[i].pair_force.z;
    case 16: {
      double r[3][3];
      erosim::qmatrix(b.q, r);
      const Vec3 lb = erosim::rotate_back(r, b.L);
      double rot = 0.0;
      if (b.principal.x > 0) rot += lb.x * lb.x / b.principal.x;
      if (b.principal.y > 0) rot += lb.y * lb.y / b.principal.y;
      if (b.principal.z > 0) rot += lb.z * lb.z / b.principal.z;
      return 0.5 * b.mass * erosim::dot(b.v, b.v) * force->mvv2e + 0.5 * rot * force->mvv2e;
    }
    case 17: return dyn[i].contacts;
    case 18: return dyn[i].active;
    default: return b.id;
  }
}

/* ---------------------------------------------------------------------- */

void FixErodent::write_trajectory()
{
  if (comm->me != 0 || !traj_fp) return;
  const double t = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  for (size_t e = 0; e < bodies.size(); ++e) {
    fprintf(traj_fp, BIGINT_FORMAT " %.10g %d", update->ntimestep, t, bodies[e].id);
    for (int j = 0; j < 17; ++j) fprintf(traj_fp, " %.10g", compute_array(static_cast<int>(e), j));
    fprintf(traj_fp, " %d %d\n", dyn[e].contacts, dyn[e].active);
  }
  fflush(traj_fp);
}

/* ----------------------------------------------------------------------
   legacy VTK polydata of all erodent faces, one file per output step (OVITO, ParaView)
------------------------------------------------------------------------- */

void FixErodent::write_vtk()
{
  if (comm->me != 0) return;
  const std::string name = vtk_prefix + "." + std::to_string(update->ntimestep) + ".vtk";
  FILE *fp = fopen(name.c_str(), "w");
  if (!fp) error->one(FLERR, "fix erodent: cannot write geometry file '{}'", name);
  int npts = 0, nfaces = 0, nidx = 0;
  for (const auto &b : bodies)
    for (const auto &p : b.pieces) {
      npts += static_cast<int>(p.vertices.size());
      nfaces += static_cast<int>(p.faces.size());
      for (const auto &f : p.faces) nidx += static_cast<int>(f.size()) + 1;
    }
  fprintf(fp, "# vtk DataFile Version 3.0\nerosim erodents step " BIGINT_FORMAT "\nASCII\nDATASET POLYDATA\n",
          update->ntimestep);
  fprintf(fp, "POINTS %d double\n", npts);
  const double zscale = domain->dimension == 2 ? 0.0 : 1.0;
  for (const auto &b : bodies) {
    double r[3][3];
    erosim::qmatrix(b.q, r);
    for (const auto &p : b.pieces)
      for (const auto &vtx : p.vertices) {
        Vec3 lab = b.x + erosim::rotate(r, Vec3{vtx.x, vtx.y, vtx.z * zscale});
        fprintf(fp, "%.10g %.10g %.10g\n", lab.x, lab.y, lab.z);
      }
  }
  fprintf(fp, "POLYGONS %d %d\n", nfaces, nidx);
  int offset = 0;
  for (const auto &b : bodies)
    for (const auto &p : b.pieces) {
      for (const auto &f : p.faces) {
        fprintf(fp, "%d", static_cast<int>(f.size()));
        for (int idx : f) fprintf(fp, " %d", idx + offset);
        fprintf(fp, "\n");
      }
      offset += static_cast<int>(p.vertices.size());
    }
  fprintf(fp, "CELL_DATA %d\nSCALARS erodent_id int 1\nLOOKUP_TABLE default\n", nfaces);
  for (const auto &b : bodies)
    for (const auto &p : b.pieces)
      for (size_t f = 0; f < p.faces.size(); ++f) fprintf(fp, "%d\n", b.id);
  fclose(fp);
}

/* ----------------------------------------------------------------------
   restart: the dynamic state of every erodent and the dissipated energies
------------------------------------------------------------------------- */

void FixErodent::write_restart(FILE *fp)
{
  std::vector<double> buf;
  // a negative count marks the layout with the rest state (18 values an erodent, not 16)
  buf.push_back(-static_cast<double>(bodies.size()));
  buf.push_back(friction_work);
  buf.push_back(damping_work);
  for (size_t e = 0; e < bodies.size(); ++e) {
    const auto &b = bodies[e];
    const double vals[] = {static_cast<double>(b.id), b.x.x, b.x.y, b.x.z, b.v.x, b.v.y, b.v.z, b.q.w, b.q.x,
                           b.q.y, b.q.z, b.L.x, b.L.y, b.L.z, static_cast<double>(dyn[e].active),
                           static_cast<double>(dyn[e].checked + 2 * dyn[e].touched), rest[e].since,
                           static_cast<double>(rest[e].at_rest)};
    buf.insert(buf.end(), std::begin(vals), std::end(vals));
  }
  if (comm->me == 0) {
    const int size = static_cast<int>(buf.size() * sizeof(double));
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(buf.data(), sizeof(double), buf.size(), fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixErodent::restart(char *raw)
{
  const auto *buf = reinterpret_cast<const double *>(raw);
  const bool with_rest = buf[0] < 0.0;    // files written before at_rest: 16 values an erodent
  const auto n = static_cast<size_t>(std::fabs(buf[0]));
  const size_t stride = with_rest ? 18 : 16;
  if (n != bodies.size())
    error->all(FLERR, "fix erodent: the restart file has {} erodents, this fix defines {}; define the same erodents",
               n, bodies.size());
  friction_work = buf[1];
  damping_work = buf[2];
  const double *p = buf + 3;
  for (size_t e = 0; e < n; ++e, p += stride) {
    auto &b = bodies[e];
    if (static_cast<int>(p[0]) != b.id)
      error->all(FLERR, "fix erodent: restart erodent {} where this fix defines erodent {}", static_cast<int>(p[0]), b.id);
    b.x = {p[1], p[2], p[3]};
    b.v = {p[4], p[5], p[6]};
    b.q = {p[7], p[8], p[9], p[10]};
    b.L = {p[11], p[12], p[13]};
    dyn[e].active = static_cast<int>(p[14]);
    // checked + 2 touched (files written before the touched flag hold checked alone)
    dyn[e].checked = static_cast<int>(p[15]) & 1;
    dyn[e].touched = (static_cast<int>(p[15]) >> 1) & 1;
    rest[e].since = with_rest ? p[16] : -1.0;
    rest[e].at_rest = with_rest && p[17] != 0.0;
  }
}

/* ---------------------------------------------------------------------- */

double FixErodent::memory_usage()
{
  double bytes = 0.0;
  for (const auto &b : bodies)
    for (const auto &p : b.pieces) bytes += p.vertices.size() * sizeof(Vec3) + p.planes.size() * sizeof(erosim::Plane);
  for (const auto &s : samples) bytes += s.size() * sizeof(Vec3);    // surface points for erodent contact
  bytes += body_work.capacity() * sizeof(BodyWork);
  return bytes;
}
