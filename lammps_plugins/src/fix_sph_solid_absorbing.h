/* -*- c++ -*- ----------------------------------------------------------
   erosim - fix sph/solid/absorbing: non-reflecting (viscous, optionally viscous-spring)
   boundaries on the faces of an SPH target, so that a small local target behaves as the
   half-space of a real plate during an impact.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_SPH_SOLID_ABSORBING_H
#define LMP_FIX_SPH_SOLID_ABSORBING_H

#include "fix.h"

#include <string>

namespace LAMMPS_NS {

class FixSPHSolidAbsorbing : public Fix {
 public:
  FixSPHSolidAbsorbing(class LAMMPS *, int, char **);
  ~FixSPHSolidAbsorbing() override;
  void post_constructor() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  double rho, c_p, c_s;         // impedances rho c_p (normal) and rho c_s (tangential)
  double area;                  // boundary area each particle stands for
  double layer;                 // a particle within this distance of a face belongs to it
  std::string faces;            // letters x X y Y z Z: low and high faces of the group's box
  int spring;                   // viscous-spring boundary (Deeks and Randolph 1994)
  double shear_modulus, alpha_n, alpha_t, source[3];
  double box_lo[3], box_hi[3];  // the group's bounding box when the fix was defined
  double absorbed;              // energy taken out by the dashpots (summed over ranks)
  double gamma_dt_limit;        // largest allowed damping number gamma dt / m
  int in_setup;
  std::string state_id;         // fix property/atom holding the reference positions and faces
  int index_x0, index_faces;

  void assign_faces();
  void find_state();
  double spring_energy();
  double spring_scale(const double *x0) const;
};

}    // namespace LAMMPS_NS

#endif
