/* ----------------------------------------------------------------------
   erosim - fix ID group sph/solid/integrate [cfl C] [dtmax dt] [dtmin dt] [cfl_limit X]

   Kick-drift-kick velocity Verlet; positions advance with the XSPH velocity when the pair style
   has it on.  After every step all particles of the group are checked for non-finite
   positions, velocities and forces, and the time step is set from the CFL condition
   dt = C min_i h / (c_i + |v_i|) (c_i the elastic signal speed).  Faults stop the run before
   any output of that step is written, naming the particle, the quantity, the step and a remedy.
------------------------------------------------------------------------- */

#include "fix_sph_solid_integrate.h"

#include "pair_sph_solid.h"
#include "sph_solid_fault.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "force.h"
#include "modify.h"
#include "output.h"
#include "update.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

enum { FAULT_X = 1, FAULT_V = 2, FAULT_F = 3 };

/* ---------------------------------------------------------------------- */

FixSPHSolidIntegrate::FixSPHSolidIntegrate(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), cfl(0.0), dt_max(0.0), dt_min(0.0), cfl_limit(1.0), dtv(0.0), dtf(0.0),
    last_cfl_number(0.0), last_signal_dt(0.0), pair(nullptr)
{
  time_integrate = 1;
  vector_flag = 1;
  size_vector = 3;
  global_freq = 1;
  extvector = 0;

  int iarg = 3;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg) error->all(FLERR, "fix sph/solid/integrate: keyword '{}' needs a value", key);
    const double val = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
    if (key == "cfl") {
      if (!(val > 0.0 && val <= 1.0))
        error->all(FLERR, "fix sph/solid/integrate: cfl = {} must be in (0, 1]", val);
      cfl = val;
    } else if (key == "dtmax") {
      if (!(val > 0.0)) error->all(FLERR, "fix sph/solid/integrate: dtmax = {} must be > 0", val);
      dt_max = val;
    } else if (key == "dtmin") {
      if (!(val >= 0.0)) error->all(FLERR, "fix sph/solid/integrate: dtmin = {} must be >= 0", val);
      dt_min = val;
    } else if (key == "cfl_limit") {
      if (!(val > 0.0 && val <= 10.0))
        error->all(FLERR, "fix sph/solid/integrate: cfl_limit = {} must be in (0, 10]", val);
      cfl_limit = val;
    } else {
      error->all(FLERR, "fix sph/solid/integrate: unknown keyword '{}'; allowed: cfl, dtmax, dtmin, cfl_limit",
                 key);
    }
    iarg += 2;
  }
  if (dt_max > 0.0 && dt_min > dt_max)
    error->all(FLERR, "fix sph/solid/integrate: dtmin = {} exceeds dtmax = {}", dt_min, dt_max);
  if (cfl > cfl_limit)
    error->all(FLERR, "fix sph/solid/integrate: cfl = {} exceeds cfl_limit = {}", cfl, cfl_limit);
}

/* ---------------------------------------------------------------------- */

int FixSPHSolidIntegrate::setmask()
{
  return INITIAL_INTEGRATE | FINAL_INTEGRATE | END_OF_STEP;
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidIntegrate::init()
{
  pair = dynamic_cast<PairSPHSolid *>(force->pair_match("sph/solid", 1));
  if (!pair) error->all(FLERR, "fix sph/solid/integrate: needs pair_style sph/solid");
  if (!atom->rmass_flag && !atom->mass_setflag)
    error->all(FLERR, "fix sph/solid/integrate: needs per-atom masses (rmass) or a mass for every type");
  reset_dt();
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidIntegrate::setup(int /*vflag*/)
{
  check_and_control_dt();
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidIntegrate::initial_integrate(int /*vflag*/)
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double *xsph = pair->xsph_velocity();

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = dtf / (rmass ? rmass[i] : mass[type[i]]);
    v[i][0] += dtfm * f[i][0];
    v[i][1] += dtfm * f[i][1];
    v[i][2] += dtfm * f[i][2];
    if (xsph) {
      x[i][0] += dtv * (v[i][0] + xsph[3 * i]);
      x[i][1] += dtv * (v[i][1] + xsph[3 * i + 1]);
      x[i][2] += dtv * (v[i][2] + xsph[3 * i + 2]);
    } else {
      x[i][0] += dtv * v[i][0];
      x[i][1] += dtv * v[i][1];
      x[i][2] += dtv * v[i][2];
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidIntegrate::final_integrate()
{
  double **v = atom->v;
  double **f = atom->f;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *type = atom->type;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double dtfm = dtf / (rmass ? rmass[i] : mass[type[i]]);
    v[i][0] += dtfm * f[i][0];
    v[i][1] += dtfm * f[i][1];
    v[i][2] += dtfm * f[i][2];
  }
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidIntegrate::end_of_step()
{
  check_and_control_dt();
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidIntegrate::reset_dt()
{
  dtv = update->dt;
  dtf = 0.5 * update->dt * force->ftm2v;
}

/* ---------------------------------------------------------------------- */

double FixSPHSolidIntegrate::compute_vector(int n)
{
  if (n == 0) return update->dt;
  if (n == 1) return last_cfl_number;
  return last_signal_dt;
}

/* ----------------------------------------------------------------------
   guard against non-finite values, then CFL control of the next step
------------------------------------------------------------------------- */

void FixSPHSolidIntegrate::check_and_control_dt()
{
  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  const tagint *tag = atom->tag;
  const int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double *csound = pair->signal_speed();
  const int *type = atom->type;

  erosim::ParticleFault fault;
  double min_signal_dt = 1.0e300;
  tagint limiting = 0;
  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    if (!std::isfinite(x[i][0] + x[i][1] + x[i][2])) fault.record(tag[i], FAULT_X, 0.0, x[i]);
    const double speed = sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    if (!std::isfinite(speed)) fault.record(tag[i], FAULT_V, speed, x[i]);
    if (!std::isfinite(f[i][0] + f[i][1] + f[i][2])) fault.record(tag[i], FAULT_F, 0.0, x[i]);
    const double signal = csound[i] + speed;
    // each particle's own smoothing length: in a graded target the fine part sets the step
    const double h = pair->smoothing_length(type[i]);
    if (signal > 0.0 && h / signal < min_signal_dt) {
      min_signal_dt = h / signal;
      limiting = tag[i];
    }
  }

  erosim::ParticleFault first;
  if (erosim::gather_fault(world, fault, first)) {
    const char *what = first.code == FAULT_X ? "position" : (first.code == FAULT_V ? "velocity" : "force");
    error->all(FLERR,
               "fix sph/solid/integrate: particle {} has a non-finite {} at step {} (last finite position "
               "({:.6g}, {:.6g}, {:.6g})); the run is unstable: lower cfl (now {}), raise the artificial "
               "viscosity, or switch on artificial_stress if the material is in tension",
               first.tag, what, update->ntimestep, first.x[0], first.x[1], first.x[2], cfl);
  }

  struct {
    double value;
    int rank;
  } mine = {min_signal_dt, comm->me}, best;
  MPI_Allreduce(&mine, &best, 1, MPI_DOUBLE_INT, MPI_MINLOC, world);
  tagint limiting_tag = limiting;
  MPI_Bcast(&limiting_tag, 1, MPI_LMP_TAGINT, best.rank, world);
  min_signal_dt = best.value;
  if (min_signal_dt >= 1.0e300) return;    // nothing to control (empty group or all at rest)
  last_signal_dt = min_signal_dt;

  if (cfl > 0.0) {
    double dt_new = cfl * min_signal_dt;
    if (dt_max > 0.0) dt_new = std::min(dt_new, dt_max);
    if (dt_new < dt_min)
      error->all(FLERR,
                 "fix sph/solid/integrate: the CFL time step {:.6g} fell below dtmin = {:.6g} at step {}, set by "
                 "particle {} (signal time h/(c + |v|) = {:.6g}); the material is being compressed or accelerated "
                 "without bound: check the impact speed, the contact stiffness and the EOS",
                 dt_new, dt_min, update->ntimestep, limiting_tag, min_signal_dt);
    if (dt_new != update->dt) {
      update->update_time();
      update->dt = dt_new;
      update->dt_default = 0;
      if (force->pair) force->pair->reset_dt();
      for (auto &ifix : modify->get_fix_list()) ifix->reset_dt();
      output->reset_dt();
    }
  }
  last_cfl_number = update->dt / min_signal_dt;
  if (last_cfl_number > cfl_limit)
    error->all(FLERR,
               "fix sph/solid/integrate: CFL number dt (c + |v|)/h = {:.4g} exceeds cfl_limit = {} at step {}, set "
               "by particle {}; use a smaller timestep or 'cfl 0.3' for automatic control",
               last_cfl_number, cfl_limit, update->ntimestep, limiting_tag);
}
