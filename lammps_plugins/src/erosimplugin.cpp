/* ----------------------------------------------------------------------
   erosim - registers every erosim style with LAMMPS when the plugin is loaded
------------------------------------------------------------------------- */

#include "lammpsplugin_abi.h"

#include "compute_sph_solid_energy.h"
#include "fix_erodent.h"
#include "fix_sph_solid_absorbing.h"
#include "fix_sph_solid_energy_guard.h"
#include "fix_sph_solid_integrate.h"
#include "pair_sph_solid.h"

#include "lammps.h"

using namespace LAMMPS_NS;

static Pair *pair_sph_solid_creator(LAMMPS *lmp)
{
  return new PairSPHSolid(lmp);
}

static Fix *fix_sph_solid_integrate_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new FixSPHSolidIntegrate(lmp, narg, arg);
}

static Fix *fix_erodent_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new FixErodent(lmp, narg, arg);
}

static Fix *fix_sph_solid_energy_guard_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new FixSPHSolidEnergyGuard(lmp, narg, arg);
}

static Fix *fix_sph_solid_absorbing_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new FixSPHSolidAbsorbing(lmp, narg, arg);
}

static Compute *compute_sph_solid_energy_creator(LAMMPS *lmp, int narg, char **arg)
{
  return new ComputeSPHSolidEnergy(lmp, narg, arg);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  auto register_plugin = reinterpret_cast<lammpsplugin_regfunc>(regfunc);
  lammpsplugin_t plugin;
  plugin.version = static_cast<LAMMPS *>(lmp)->version;
  plugin.author = "erosim developers";
  plugin.handle = handle;

  plugin.style = "pair";
  plugin.name = "sph/solid";
  plugin.info = "erosim updated-Lagrangian SPH solid (Johnson-Cook, Cowper-Symonds, damage, Mie-Grueneisen)";
  plugin.creator.v1 = reinterpret_cast<lammpsplugin_factory1 *>(&pair_sph_solid_creator);
  register_plugin(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "sph/solid/integrate";
  plugin.info = "erosim velocity-Verlet integration with CFL control and fault guard";
  plugin.creator.v2 = reinterpret_cast<lammpsplugin_factory2 *>(&fix_sph_solid_integrate_creator);
  register_plugin(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "erodent";
  plugin.info = "erosim rigid polyhedral erodents with frictional penalty contact";
  plugin.creator.v2 = reinterpret_cast<lammpsplugin_factory2 *>(&fix_erodent_creator);
  register_plugin(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "sph/solid/energy_guard";
  plugin.info = "erosim stop on total-energy drift beyond a tolerance";
  plugin.creator.v2 = reinterpret_cast<lammpsplugin_factory2 *>(&fix_sph_solid_energy_guard_creator);
  register_plugin(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "sph/solid/absorbing";
  plugin.info = "erosim non-reflecting (viscous or viscous-spring) target boundaries";
  plugin.creator.v2 = reinterpret_cast<lammpsplugin_factory2 *>(&fix_sph_solid_absorbing_creator);
  register_plugin(&plugin, lmp);

  plugin.style = "compute";
  plugin.name = "sph/solid/energy";
  plugin.info = "erosim energy budget of SPH solid particles";
  plugin.creator.v2 = reinterpret_cast<lammpsplugin_factory2 *>(&compute_sph_solid_energy_creator);
  register_plugin(&plugin, lmp);
}
