/* ----------------------------------------------------------------------
   erosim - fix ID group sph/solid/absorbing rho c_p c_s area A layer L [faces F]
                [spring G alpha_n alpha_t x y z] [damping_limit X]

   Non-reflecting boundaries (Lysmer and Kuhlemeyer 1969) on the faces of the group's bounding
   box: each particle within L of a face feels the traction of the half-space it was cut from,
   -A (rho c_p v_n n + rho c_s v_t), so that a wave leaving the target is absorbed instead of
   returning to the crater.  With 'spring' the boundary is the viscous-spring one of Deeks and
   Randolph (1994): a spring to the particle's initial position with stiffness alpha G / R per
   unit area (normal and tangential, R the distance from the wave source x y z) carries the
   static part of the far field.  F names the faces (default every face but the top, +z in 3D
   and +y in 2D): x X y Y z Z for the low and high face along each axis.  A particle on an
   edge or a corner takes every face it lies on.  The dashpots' work is tallied: the scalar is
   absorbed + spring energy, to be added to a run's energy balance.
------------------------------------------------------------------------- */

#include "fix_sph_solid_absorbing.h"

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "error.h"
#include "group.h"
#include "modify.h"
#include "update.h"

#include <cctype>
#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static constexpr const char *FACE_LETTERS = "xXyYzZ";

/* ---------------------------------------------------------------------- */

FixSPHSolidAbsorbing::FixSPHSolidAbsorbing(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), rho(0.0), c_p(0.0), c_s(0.0), area(0.0), layer(0.0), spring(0), shear_modulus(0.0),
    alpha_n(0.0), alpha_t(0.0), source{0.0, 0.0, 0.0}, box_lo{0.0, 0.0, 0.0}, box_hi{0.0, 0.0, 0.0},
    absorbed(0.0), gamma_dt_limit(1.5), in_setup(0), index_x0(-1), index_faces(-1)
{
  const char *usage = "fix sph/solid/absorbing: expected 'fix ID group sph/solid/absorbing rho c_p c_s area A "
                      "layer L [faces F] [spring G alpha_n alpha_t x y z] [damping_limit X]'";
  if (narg < 6) error->all(FLERR, usage);
  rho = utils::numeric(FLERR, arg[3], false, lmp);
  c_p = utils::numeric(FLERR, arg[4], false, lmp);
  c_s = utils::numeric(FLERR, arg[5], false, lmp);
  if (!(rho > 0.0)) error->all(FLERR, "fix sph/solid/absorbing: density rho = {} must be > 0", rho);
  if (!(c_p > 0.0)) error->all(FLERR, "fix sph/solid/absorbing: P-wave speed c_p = {} must be > 0", c_p);
  if (!(c_s > 0.0 && c_s < c_p))
    error->all(FLERR, "fix sph/solid/absorbing: S-wave speed c_s = {} must be in (0, c_p = {})", c_s, c_p);
  faces = domain->dimension == 3 ? "xXyYz" : "xXy";
  bool have_area = false, have_layer = false;
  int iarg = 6;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    if (key == "area" || key == "layer" || key == "faces" || key == "damping_limit") {
      if (iarg + 1 >= narg) error->all(FLERR, "fix sph/solid/absorbing: keyword '{}' needs a value", key);
      if (key == "faces") {
        faces = arg[iarg + 1];
        const int allowed = domain->dimension == 3 ? 6 : 4;
        if (faces.empty() || faces.size() > 6)
          error->all(FLERR, "fix sph/solid/absorbing: faces '{}' must be 1 to {} of the letters {}", faces, allowed,
                     std::string(FACE_LETTERS, allowed));
        for (char c : faces) {
          const char *at = strchr(FACE_LETTERS, c);
          if (c == '\0' || !at || at - FACE_LETTERS >= allowed)
            error->all(FLERR, "fix sph/solid/absorbing: face letter '{}' in '{}' is not one of {} ({}D)", c, faces,
                       std::string(FACE_LETTERS, allowed), domain->dimension);
        }
      } else {
        const double val = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
        if (key == "area") {
          if (!(val > 0.0)) error->all(FLERR, "fix sph/solid/absorbing: area = {} must be > 0", val);
          area = val;
          have_area = true;
        } else if (key == "layer") {
          if (!(val > 0.0)) error->all(FLERR, "fix sph/solid/absorbing: layer = {} must be > 0", val);
          layer = val;
          have_layer = true;
        } else {
          if (!(val > 0.0 && val < 2.0))
            error->all(FLERR, "fix sph/solid/absorbing: damping_limit = {} must be in (0, 2) (explicit damping "
                              "is unstable from gamma dt / m = 2)", val);
          gamma_dt_limit = val;
        }
      }
      iarg += 2;
    } else if (key == "spring") {
      if (iarg + 1 < narg && strcmp(arg[iarg + 1], "off") == 0) {
        spring = 0;
        iarg += 2;
        continue;
      }
      if (iarg + 6 >= narg)
        error->all(FLERR, "fix sph/solid/absorbing: keyword 'spring' needs G alpha_n alpha_t x y z (or 'off')");
      shear_modulus = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      alpha_n = utils::numeric(FLERR, arg[iarg + 2], false, lmp);
      alpha_t = utils::numeric(FLERR, arg[iarg + 3], false, lmp);
      for (int k = 0; k < 3; k++) source[k] = utils::numeric(FLERR, arg[iarg + 4 + k], false, lmp);
      if (!(shear_modulus > 0.0))
        error->all(FLERR, "fix sph/solid/absorbing: spring shear modulus G = {} must be > 0", shear_modulus);
      if (!(alpha_n >= 0.0 && alpha_n <= 10.0) || !(alpha_t >= 0.0 && alpha_t <= 10.0))
        error->all(FLERR, "fix sph/solid/absorbing: spring alpha_n = {}, alpha_t = {} must be in [0, 10] "
                          "(Deeks and Randolph: about 1.33 and 0.67 in 3D, 1 and 0.5 in 2D)", alpha_n, alpha_t);
      spring = 1;
      iarg += 7;
    } else {
      error->all(FLERR, "fix sph/solid/absorbing: unknown keyword '{}'; allowed: area, layer, faces, spring, "
                        "damping_limit", key);
    }
  }
  if (!have_area) error->all(FLERR, "fix sph/solid/absorbing: keyword 'area A' is required (dx^2 in 3D, dx times "
                                    "the thickness in 2D)");
  if (!have_layer) error->all(FLERR, "fix sph/solid/absorbing: keyword 'layer L' is required (half a spacing "
                                     "takes the outermost particles)");

  scalar_flag = 1;
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extscalar = 1;
  extvector = 0;
  energy_global_flag = 1;
  restart_global = 1;
  dynamic_group_allow = 0;
  state_id = std::string(id) + "_STATE";
}

/* ---------------------------------------------------------------------- */

FixSPHSolidAbsorbing::~FixSPHSolidAbsorbing()
{
  if (modify->get_fix_by_id(state_id)) modify->delete_fix(state_id);
}

/* ----------------------------------------------------------------------
   per-atom state (reference position, faces + 1; 0 = not assigned yet) lives in a fix
   property/atom, so it migrates with the atoms and is kept by write_restart/read_restart
------------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::post_constructor()
{
  const std::string x0 = std::string("abs_x0_") + id, fc = std::string("abs_faces_") + id;
  for (const char c : std::string(id))
    if (!(isalnum(static_cast<unsigned char>(c)) || c == '_'))
      error->all(FLERR, "fix sph/solid/absorbing: fix ID '{}' may hold only letters, digits and '_'", id);
  modify->add_fix(state_id + " all property/atom d2_" + x0 + " 3 i_" + fc + " ghost no");
  find_state();
  int *fl = atom->ivector[index_faces];
  bigint mine = 0, assigned = 0;
  for (int i = 0; i < atom->nlocal; i++)
    if ((atom->mask[i] & groupbit) && fl[i] != 0) mine++;
  MPI_Allreduce(&mine, &assigned, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (assigned == 0) assign_faces();    // fresh; after read_restart the stored faces are kept
}

/* ---------------------------------------------------------------------- */

int FixSPHSolidAbsorbing::setmask()
{
  return POST_FORCE;
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::init()
{
  find_state();
  if (domain->xperiodic || domain->yperiodic || (domain->dimension == 3 && domain->zperiodic)) {
    for (char c : faces) {
      const int axis = static_cast<int>(strchr(FACE_LETTERS, c) - FACE_LETTERS) / 2;
      if (domain->periodicity[axis])
        error->all(FLERR, "fix sph/solid/absorbing: face '{}' lies across a periodic boundary; drop it from "
                          "'faces'", c);
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::setup(int vflag)
{
  // the time step of the set-up is not yet the CFL one of fix sph/solid/integrate: no check
  in_setup = 1;
  post_force(vflag);
  in_setup = 0;
}

/* ----------------------------------------------------------------------
   dashpot (and spring) tractions of the cut-away half-space on the boundary particles
------------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::post_force(int /*vflag*/)
{
  double **x = atom->x, **v = atom->v, **f = atom->f;
  const int *mask = atom->mask, *fl = atom->ivector[index_faces];
  double **x0 = atom->darray[index_x0];
  const int nlocal = atom->nlocal, dim = domain->dimension;
  const double dt = update->dt, z_n = rho * c_p * area, z_t = rho * c_s * area;
  double power = 0.0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit) || fl[i] <= 1) continue;
    const int bits = fl[i] - 1;
    double gamma[3] = {0.0, 0.0, 0.0}, kspring[3] = {0.0, 0.0, 0.0};
    const double g_over_r = spring ? spring_scale(x0[i]) : 0.0;
    for (int face = 0; face < 2 * dim; face++) {
      if (!(bits & (1 << face))) continue;
      const int axis = face / 2;
      for (int k = 0; k < dim; k++) {
        gamma[k] += k == axis ? z_n : z_t;
        kspring[k] += (k == axis ? alpha_n : alpha_t) * g_over_r;
      }
    }
    const double m = atom->rmass_flag ? atom->rmass[i] : atom->mass[atom->type[i]];
    for (int k = 0; k < dim; k++) {
      if (!in_setup && gamma[k] * dt > gamma_dt_limit * m)
        error->one(FLERR, "fix sph/solid/absorbing: boundary particle {} (atom ID) would be over-damped: gamma dt / m "
                          "= {:.3g} > {:.3g} at step {}; lower cfl (fix sph/solid/integrate) or raise the particle "
                          "mass to rho dx^dim and check 'area' (dx^2 in 3D, dx times the thickness in 2D)",
                   atom->tag[i], gamma[k] * dt / m, gamma_dt_limit, update->ntimestep);
      f[i][k] -= gamma[k] * v[i][k] + kspring[k] * (x[i][k] - x0[i][k]);
      power += gamma[k] * v[i][k] * v[i][k];
    }
  }
  // replicated on every rank (one reduction a step), so write_restart on rank 0 needs no messages
  double all = 0.0;
  MPI_Allreduce(&power, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  if (!in_setup) absorbed += all * dt;
}

/* ----------------------------------------------------------------------
   energy taken out of the target by the boundary: dashpot work + spring energy (all ranks)
------------------------------------------------------------------------- */

double FixSPHSolidAbsorbing::compute_scalar()
{
  return compute_vector(0) + compute_vector(1);
}

/* ----------------------------------------------------------------------
   0 energy absorbed by the dashpots, 1 energy stored in the springs, 2 boundary particles
------------------------------------------------------------------------- */

double FixSPHSolidAbsorbing::compute_vector(int n)
{
  if (n == 0) return absorbed;
  double mine = 0.0, all = 0.0;
  if (n == 1) {
    mine = spring_energy();
  } else {
    const int *fl = atom->ivector[index_faces];
    for (int i = 0; i < atom->nlocal; i++)
      if ((atom->mask[i] & groupbit) && fl[i] > 1) mine += 1.0;
  }
  MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, world);
  return all;
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::write_restart(FILE *fp)
{
  if (comm->me == 0) {
    double list[7] = {absorbed, box_lo[0], box_lo[1], box_lo[2], box_hi[0], box_hi[1], box_hi[2]};
    int size = sizeof(list);
    fwrite(&size, sizeof(int), 1, fp);
    fwrite(list, sizeof(double), 7, fp);
  }
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::restart(char *buf)
{
  auto *list = reinterpret_cast<double *>(buf);
  absorbed = list[0];
  for (int k = 0; k < 3; k++) {
    box_lo[k] = list[1 + k];
    box_hi[k] = list[4 + k];
  }
}

/* ----------------------------------------------------------------------
   the group's bounding box now; each group particle within 'layer' of a named face gets it
------------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::assign_faces()
{
  double **x = atom->x;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal, dim = domain->dimension;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  bigint mine = 0, count = 0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    mine++;
    for (int k = 0; k < 3; k++) {
      lo[k] = std::fmin(lo[k], x[i][k]);
      hi[k] = std::fmax(hi[k], x[i][k]);
    }
  }
  MPI_Allreduce(&mine, &count, 1, MPI_LMP_BIGINT, MPI_SUM, world);
  if (count == 0) error->all(FLERR, "fix sph/solid/absorbing: group '{}' has no atoms", group->names[igroup]);
  MPI_Allreduce(lo, box_lo, 3, MPI_DOUBLE, MPI_MIN, world);
  MPI_Allreduce(hi, box_hi, 3, MPI_DOUBLE, MPI_MAX, world);
  int face_bits = 0;
  for (char c : faces) face_bits |= 1 << static_cast<int>(strchr(FACE_LETTERS, c) - FACE_LETTERS);
  for (int k = 0; k < dim; k++)
    if (box_hi[k] - box_lo[k] < 2.0 * layer)
      error->all(FLERR, "fix sph/solid/absorbing: group '{}' is {:.3g} thick along axis {}, less than twice the "
                        "layer {:.3g}", group->names[igroup], box_hi[k] - box_lo[k], k, layer);
  int *fl = atom->ivector[index_faces];
  double **x0 = atom->darray[index_x0];
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    int bits = 0;
    for (int face = 0; face < 2 * dim; face++) {
      if (!(face_bits & (1 << face))) continue;
      const int axis = face / 2;
      const double gap = face % 2 ? box_hi[axis] - x[i][axis] : x[i][axis] - box_lo[axis];
      if (gap < layer) bits |= 1 << face;
    }
    fl[i] = bits + 1;
    for (int k = 0; k < 3; k++) x0[i][k] = x[i][k];
  }
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidAbsorbing::find_state()
{
  int flag, cols;
  index_x0 = atom->find_custom((std::string("abs_x0_") + id).c_str(), flag, cols);
  if (index_x0 < 0 || flag != 1 || cols != 3)
    error->all(FLERR, "fix sph/solid/absorbing: per-atom reference positions are missing (fix {})", state_id);
  index_faces = atom->find_custom((std::string("abs_faces_") + id).c_str(), flag, cols);
  if (index_faces < 0 || flag != 0 || cols != 0)
    error->all(FLERR, "fix sph/solid/absorbing: per-atom face flags are missing (fix {})", state_id);
}

/* ----------------------------------------------------------------------
   A G / R of a boundary particle (times alpha_n or alpha_t: its spring stiffness), R its
   reference distance from the wave source, at least the layer
------------------------------------------------------------------------- */

double FixSPHSolidAbsorbing::spring_scale(const double *x0) const
{
  double r2 = 0.0;
  for (int k = 0; k < domain->dimension; k++) r2 += (x0[k] - source[k]) * (x0[k] - source[k]);
  return area * shear_modulus / std::sqrt(std::fmax(r2, layer * layer));
}

/* ---------------------------------------------------------------------- */

double FixSPHSolidAbsorbing::spring_energy()
{
  if (!spring) return 0.0;
  double **x = atom->x, **x0 = atom->darray[index_x0];
  const int *mask = atom->mask, *fl = atom->ivector[index_faces];
  const int dim = domain->dimension;
  double e = 0.0;
  for (int i = 0; i < atom->nlocal; i++) {
    if (!(mask[i] & groupbit) || fl[i] <= 1) continue;
    const double g_over_r = spring_scale(x0[i]);
    for (int face = 0; face < 2 * dim; face++) {
      if (!((fl[i] - 1) & (1 << face))) continue;
      for (int k = 0; k < dim; k++) {
        const double u = x[i][k] - x0[i][k];
        e += 0.5 * (k == face / 2 ? alpha_n : alpha_t) * g_over_r * u * u;
      }
    }
  }
  return e;
}
