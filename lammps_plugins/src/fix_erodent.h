/* -*- c++ -*- ----------------------------------------------------------
   erosim - fix erodent: rigid polyhedral erodents (6-DOF bodies with exact convex-piece
   geometry) in frictional penalty contact with the SPH target particles of the fix group and
   with each other.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_ERODENT_H
#define LMP_FIX_ERODENT_H

#include "fix.h"

#include "geometry/erodent_spec.h"
#include "guards/rest_clock.h"

#include <cstdio>
#include <string>
#include <unordered_map>
#include <vector>

namespace LAMMPS_NS {

class FixErodent : public Fix {
 public:
  FixErodent(class LAMMPS *, int, char **);
  ~FixErodent() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void initial_integrate(int) override;
  void post_force(int) override;
  void final_integrate() override;
  void end_of_step() override;
  void reset_dt() override;
  double compute_scalar() override;
  double compute_vector(int) override;
  double compute_array(int, int) override;
  void write_restart(FILE *) override;
  void restart(char *) override;
  double memory_usage() override;

 private:
  std::vector<erosim::ErodentBody> bodies;
  struct Dynamic {             // per-erodent quantities of the current step
    erosim::Vec3 force, torque;              // from the target particles (summed over ranks)
    erosim::Vec3 pair_force, pair_torque;    // from other erodents
    int substepped = 0;        // in a pair close enough to touch: its pair forces are substepped
    int substep_next = 0;      // the same for the coming step (planned after the forces)
    int contacts = 0;
    int active = 0;            // moving and touching
    int checked = 0;           // start-up overlap check done
    int touched = 0;           // has been in contact since it was activated
  };
  std::vector<Dynamic> dyn;

  double contact_radius;       // of the target particles (0: per-atom radius)
  double stiffness;            // penalty stiffness (force / length, per unit thickness in 2D)
  double stiffness_factor;
  int stiffness_given;
  double damping_ratio;        // of critical damping of one particle on the contact spring
  double mu;                   // Coulomb friction coefficient
  double slip_velocity;        // regularisation of friction below this sliding speed
  int exact_surface;           // contact distance outside a piece: 1 Euclidean, 0 its plane distance
  double tunnel_fraction;      // tunnelling stop: depth > r_c + fraction * erodent size (0: off)
  double leave_height;         // has_left: the lowest vertex above this height (-1e300: not asked)
  double rest_fraction;        // at_rest: kinetic energy below this fraction of the launch's (0: off)
  double rest_time;            // ... while in contact, for this long (s)
  std::vector<double> launch_ke;       // per erodent: kinetic energy as defined (before any restart)
  std::vector<erosim::RestClock> rest; // per erodent: its rest in contact (guards/rest_clock.h)
  int up_axis;                 // the target's outward normal: 1 (+y) or 2 (+z); keyword up, y in 2D
  std::vector<double> tunnel_limit;    // per erodent, set in init()
  std::vector<double> body_size;       // per erodent: equivalent radius (2D: of its section)
  std::vector<double> reach;           // per erodent: radius within which a particle can touch it
  double reach_rc;                     // the contact radius `reach` was computed for
  int in_reach;                        // active erodents tested for contact this step
  int erodent_contact;                 // contact between erodents on (1) or off
  std::vector<std::vector<erosim::Vec3>> samples;    // per erodent: its surface points (body frame)
  std::vector<double> sample_radius;   // per erodent: farthest surface point from the centroid
  int body_points;                     // surface points of erodents inside other erodents, this step
  int substeps_given;                  // erodent_substeps N (0: auto)
  double substep_angle;                // auto: a pair's fastest oscillation per substep at most this
  int substeps;                        // substeps of the pair forces in the coming step
  int substeps_used;                   // those of the current step
  double pair_h;                       // the substep the pair forces were last computed for
  struct ErodentHit {                  // a surface point of one erodent inside another
    erosim::Vec3 p, n;                 // lab point, outward normal of the erodent it entered
    double depth;
    int sampler;                       // 0: a point of the first erodent of the pair, 1: of the second
  };
  struct BodyWork {                    // a contact point between erodents a and b, this step:
    int a, b;                          // its friction and damping forces on a (b gets the opposite),
    erosim::Vec3 p, friction, damping; // tallied against the end-of-substep velocities
  };
  std::vector<BodyWork> body_work;
  double dtv, dtf;

  // energies: this step's penalty energy, accumulated dissipation by friction and damping
  double contact_energy, friction_work, damping_work;

  int traj_every, vtk_every;
  std::string traj_file, vtk_prefix;
  FILE *traj_fp;

  void read_definitions(const std::string &text, const std::string &source);
  void compute_contacts();
  void activate_due();
  void erodent_hits(int ea, int eb, std::vector<ErodentHit> &hits) const;
  int active_overlap(int e, double &depth) const;
  bool group_start_is_clear(int e) const;
  void refuse_activation_inside(int e);
  bool has_left(size_t e) const;
  bool is_done(size_t e) const { return rest[e].at_rest || has_left(e); }
  void update_rest();
  bool flight_misses_the_target(size_t e) const;
  bool leave_height_given() const { return leave_height > -1e299; }
  void write_trajectory();
  void write_vtk();
  double target_modulus();
  void update_reach(double rc);
  void stop_if_tunnelling(const std::vector<int> &active, double bottom);
  void group_extent(int up, double &bottom, double &top) const;
  int plan_substeps();
  double erodent_pair_forces(double h, bool inner);
  void kick_pairs(double hf);
  void tally_erodent_work(double weight);
};

}    // namespace LAMMPS_NS

#endif
