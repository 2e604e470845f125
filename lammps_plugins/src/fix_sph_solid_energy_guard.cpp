/* ----------------------------------------------------------------------
   erosim - fix ID group sph/solid/energy_guard N v_name tolerance X [scale E] [loss yes|no]

   Every N steps the equal-style variable v_name (the total energy: kinetic + internal + erodent
   + contact + dissipated) is compared with its value at the start of the first run; growth by
   more than X times the energy scale (|E0| unless 'scale' gives one) stops the run, and so
   does, with 'loss yes', a loss of as much.  An unstable run gains energy long before its
   positions turn non-finite; this check stops it while the output is still meaningful.
------------------------------------------------------------------------- */

#include "fix_sph_solid_energy_guard.h"

#include "guards/energy_drift.h"

#include "error.h"
#include "input.h"
#include "modify.h"
#include "update.h"
#include "variable.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

/* ---------------------------------------------------------------------- */

FixSPHSolidEnergyGuard::FixSPHSolidEnergyGuard(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), ivar(-1), tolerance(0.02), scale(0.0), both_ways(0), have_reference(0), e0(0.0),
    last_e(0.0), last_drift(0.0)
{
  if (narg < 7)
    error->all(FLERR, "fix sph/solid/energy_guard: expected 'fix ID group sph/solid/energy_guard N v_name "
                      "tolerance X [scale E] [loss yes|no] [reference E0]'");
  nevery = utils::inumeric(FLERR, arg[3], false, lmp);
  if (nevery < 1) error->all(FLERR, "fix sph/solid/energy_guard: N = {} must be >= 1", nevery);
  if (strncmp(arg[4], "v_", 2) != 0 || strlen(arg[4]) < 3)
    error->all(FLERR, "fix sph/solid/energy_guard: '{}' must name an equal-style variable as v_name", arg[4]);
  var_name = arg[4] + 2;
  vector_flag = 1;
  size_vector = 3;
  global_freq = nevery;
  extvector = 0;
  restart_global = 0;

  int iarg = 5;
  bool have_tolerance = false;
  while (iarg < narg) {
    const std::string key = arg[iarg];
    if (iarg + 1 >= narg) error->all(FLERR, "fix sph/solid/energy_guard: keyword '{}' needs a value", key);
    if (key == "tolerance") {
      tolerance = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(tolerance > 0.0 && tolerance < 10.0))
        error->all(FLERR, "fix sph/solid/energy_guard: tolerance = {} must be in (0, 10) (a fraction: 0.02 = 2 %)",
                   tolerance);
      have_tolerance = true;
    } else if (key == "scale") {
      scale = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!(scale > 0.0)) error->all(FLERR, "fix sph/solid/energy_guard: scale = {} must be > 0", scale);
    } else if (key == "loss") {
      both_ways = utils::logical(FLERR, arg[iarg + 1], false, lmp);
    } else if (key == "reference") {
      // a resumed run compares with the energy at the start of the whole run, not of this part
      e0 = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (!std::isfinite(e0)) error->all(FLERR, "fix sph/solid/energy_guard: reference = {} must be finite", e0);
      have_reference = 1;
    } else {
      error->all(FLERR, "fix sph/solid/energy_guard: unknown keyword '{}'; allowed: tolerance, scale, loss, reference",
                 key);
    }
    iarg += 2;
  }
  if (!have_tolerance) error->all(FLERR, "fix sph/solid/energy_guard: keyword 'tolerance X' is required");
}

/* ---------------------------------------------------------------------- */

int FixSPHSolidEnergyGuard::setmask()
{
  return END_OF_STEP;
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidEnergyGuard::init()
{
  ivar = input->variable->find(var_name.c_str());
  if (ivar < 0) error->all(FLERR, "fix sph/solid/energy_guard: variable '{}' does not exist", var_name);
  if (!input->variable->equalstyle(ivar))
    error->all(FLERR, "fix sph/solid/energy_guard: variable '{}' must be equal-style", var_name);
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidEnergyGuard::setup(int /*vflag*/)
{
  check(!have_reference);
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidEnergyGuard::end_of_step()
{
  check(false);
}

/* ----------------------------------------------------------------------
   0 reference energy E0, 1 last checked energy, 2 last relative drift
------------------------------------------------------------------------- */

double FixSPHSolidEnergyGuard::compute_vector(int n)
{
  if (n == 0) return e0;
  if (n == 1) return last_e;
  return last_drift;
}

/* ---------------------------------------------------------------------- */

void FixSPHSolidEnergyGuard::check(bool first)
{
  // the computes inside the variable must be current on this step (as fix halt does)
  modify->clearstep_compute();
  const double e = input->variable->compute_equal(ivar);
  modify->addstep_compute(update->ntimestep + nevery);
  if (first) {
    if (!std::isfinite(e))
      error->all(FLERR, "fix sph/solid/energy_guard: the total energy v_{} is not finite at the start (step {})",
                 var_name, update->ntimestep);
    e0 = e;
    have_reference = 1;
  }
  last_e = e;
  last_drift = erosim::relative_drift(e, e0, scale);
  const auto verdict = erosim::judge_drift(e, e0, scale, tolerance, both_ways);
  if (verdict == erosim::DriftVerdict::Within) return;
  const double t = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  if (verdict == erosim::DriftVerdict::NonFinite)
    error->all(FLERR,
               "fix sph/solid/energy_guard: the total energy v_{} is not finite at step {} (time {:.6g}); the run "
               "is unstable: lower cfl (fix sph/solid/integrate) and check the impact speed",
               var_name, update->ntimestep, t);
  if (verdict == erosim::DriftVerdict::Growth)
    error->all(FLERR,
               "fix sph/solid/energy_guard: energy growth: the total energy v_{} = {:.6g} at step {} (time {:.6g}) "
               "exceeds its initial value {:.6g} by {:.3g} % (tolerance {:.3g} %); the run gains energy and is "
               "unstable: lower cfl (fix sph/solid/integrate) or the time step, refine the spacing, raise the "
               "artificial viscosity, or switch on artificial_stress (pair sph/solid) if the target is in tension",
               var_name, e, update->ntimestep, t, e0, 100.0 * last_drift, 100.0 * tolerance);
  error->all(FLERR,
             "fix sph/solid/energy_guard: energy loss: the total energy v_{} = {:.6g} at step {} (time {:.6g}) is "
             "{:.3g} % below its initial value {:.6g} (tolerance {:.3g} %), although the total counts every "
             "dissipation: the contact or the time step is too coarse for the speed: lower cfl, refine the "
             "spacing, or raise stiffness_factor (fix erodent)",
             var_name, e, update->ntimestep, t, -100.0 * last_drift, e0, 100.0 * tolerance);
}
