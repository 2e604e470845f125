/* -*- c++ -*- ----------------------------------------------------------
   erosim - solid particle erosion with LAMMPS
   pair_style sph/solid: updated-Lagrangian SPH for elastic-plastic solids with Johnson-Cook /
   Cowper-Symonds strength, adiabatic softening, Johnson-Cook damage and Mie-Grueneisen EOS.
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_SPH_SOLID_H
#define LMP_PAIR_SPH_SOLID_H

#include "pair.h"

#include "material/kernel.h"
#include "material/material_point.h"

#include <string>
#include <vector>

namespace erosim {
struct ParticleFault;
}

namespace LAMMPS_NS {

class PairSPHSolid : public Pair {
 public:
  // names of the per-atom state vectors (fix property/atom custom vectors, usable in dumps)
  static constexpr const char *STATE_FIX_ID = "SPH_SOLID_STATE";
  enum StateVector { RHO = 0, ENERGY, PRESSURE, EP, EPDOT, TEMP, DAMAGE, WP, EAV, EAS, SEQ, COST, NSTATE };
  static const char *const state_names[NSTATE];

  PairSPHSolid(class LAMMPS *);
  ~PairSPHSolid() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  void *extract(const char *, int &) override;
  double memory_usage() override;

  // for fix sph/solid/integrate and the computes
  double smoothing_length() const { return h; }
  // a type's own smoothing length (pair_coeff ... smoothing h_I; the pair_style h by default)
  double smoothing_length(int itype) const { return varh_flag ? h_type[itype] : h; }
  const double *signal_speed() const { return csound; }   // per local atom, last compute
  const double *xsph_velocity() const { return xsph_flag ? xsph_dv : nullptr; }
  const erosim::Material *material(int itype) const;
  double *state_vector(int which) const;
  double *deviatoric_stress(int i) const;
  int state_ready() const { return state_index_ok; }

 protected:
  // settings
  double h;                          // smoothing length (kernel support 2h)
  erosim::KernelKind kernel_kind;
  int correction_flag;               // Randles-Libersky kernel-gradient correction
  double av_alpha, av_beta;          // Monaghan artificial viscosity
  enum { SWITCH_NONE = 0, SWITCH_BALSARA = 1, SWITCH_VOLUMETRIC = 2 };
  int av_switch;                     // limiter of the viscosity to compressive flow
  int as_flag;                       // Gray-Monaghan-Swift artificial stress
  double as_eps, as_n, as_spacing;
  int clump_flag;                    // stop on tensile-instability clumping
  double clump_fraction, clump_spacing, clump_rsq;
  int xsph_flag;
  double xsph_eps;
  double cut_global;
  // per-type smoothing lengths (a graded target: finer particles where the crater forms); a pair
  // of types interacts with the mean h_ij = (h_I + h_J) / 2, so pair terms stay symmetric and
  // momentum and energy are conserved as with one h
  std::vector<double> h_given;       // per type, index 1..ntypes, as pair_coeff gave it; 0: the pair_style h
  std::vector<double> h_type;        // per type, in effect (set by init_style)
  int varh_flag;                     // some type's h differs from the pair_style h
  std::vector<erosim::Kernel> kernel_pair;    // per type pair, (ntypes + 1)^2, h_ij
  std::vector<double> pair_table;    // per type pair: h_ij, w_spacing_ij, clump rsq_ij, clump spacing_ij
  enum { PT_H = 0, PT_WSP, PT_CLUMP_RSQ, PT_CLUMP_SPACING, PT_N };

  std::vector<erosim::Material> materials;    // per type, index 1..ntypes
  std::vector<int> material_set;

  erosim::Kernel kernel;
  double w_spacing;                  // W(as_spacing) for the artificial stress

  // per-atom scratch, sized nmax
  int nmax;
  double **grad;      // accumulated A (6, symmetric) and B (9) of the gradient pass
  double **fwd;       // P (9), rho, c, viscosity switch, artificial stress R (6) for the force pass
  double **acc2;      // energy increments from viscosity and artificial stress, XSPH sum (3)
  double *mass;       // per-atom mass (rmass or per-type mass), local + ghost
  double *csound;     // signal speed of local atoms
  double *xsph_dv;    // XSPH velocity correction of local atoms (3 per atom)
  // the pairs within the kernel support that the gradient pass found, for the force pass: the
  // neighbour list also holds the skin's pairs, and the kernel gradient need not be evaluated twice
  int npair_max;
  int *pair_j;        // neighbour index of each pair, grouped by ilist entry
  double *pair_fac;   // its kernel gradient factor (dW/dr)/r
  double *pair_w;     // its kernel value W(r), kept only for the artificial stress and XSPH
  int npair_w_max;
  int *pair_end;      // one past the last pair of each ilist entry, sized inum_max
  int inum_max;
  int comm_stage;     // which array the comm callbacks move
  double compute_seconds;    // this rank's smoothed compute time per step, MPI waits excluded

  // per-atom state indices in atom->dvector / darray
  int state_index[NSTATE];
  int stress_index;
  int state_index_ok;

  void allocate();
  // the two neighbour passes of compute(), for 2D (plane strain, no z terms) and 3D
  // VARH: per-type smoothing lengths, the kernel, cutoff and scales looked up per type pair
  template <int DIM, bool VARH> void gradient_pass(double cut2, int newton, int nlocal);
  template <int DIM, bool VARH> void force_pass(int newton, int nlocal, erosim::ParticleFault &clump);
  void setup_type_pairs();
  void grow_scratch();
  void grow_pairs(int inum, int npairs, bool with_w);
  void create_state_fix();
  void find_state_vectors();
  void parse_material(int itype, int narg, char **arg, int iarg);
};

}    // namespace LAMMPS_NS

#endif
