// How finely fix erodent subdivides a time step while two erodents touch (no LAMMPS types).
// Pure functions, unit-tested alone (tests/test_geometry.cpp).
//
// The step is sized for a target particle on its contact spring.  Two erodents press on each
// other through many such springs at once and, at a corner, through little of their mass, so
// their contact can last only a few steps: 40 um cubes met in 6 steps and each meeting moved the
// total energy by 0.3-0.6 %.  The pair's forces are therefore advanced with substeps (an inner
// velocity Verlet inside the target's step, as in r-RESPA), as many as keep its fastest
// oscillation below a set angle per substep.
#ifndef EROSIM_GEOMETRY_PAIR_SUBSTEPS_H
#define EROSIM_GEOMETRY_PAIR_SUBSTEPS_H

#include <algorithm>
#include <cmath>

namespace erosim {

// The inverse of the least mass a contact point of two bodies can have against a push:
// translation of both, and the rotation of each about its least principal moment (i_a, i_b > 0)
// at its farthest surface point (r_a, r_b from the centroids); it bounds the inverse effective
// mass 1/m_a + 1/m_b + |r_a x n|^2 / I_a + |r_b x n|^2 / I_b of any point and direction.
inline double point_inverse_mass(double m_a, double i_a, double r_a, double m_b, double i_b, double r_b)
{
  return 1.0 / m_a + 1.0 / m_b + r_a * r_a / i_a + r_b * r_b / i_b;
}

// Substeps for one step of length dt: the pair's angular frequency with all its n surface
// points on springs of stiffness k (a bound: fewer touch) against that least mass, advanced at
// most `angle` radians a substep; at least 1, at most `most`.  k_inv_mass: k times the inverse
// mass, in the units' force-to-acceleration conversion.
inline int pair_substeps(double k_inv_mass, int n, double dt, double angle, int most)
{
  const double omega = std::sqrt(static_cast<double>(n) * k_inv_mass);
  const double m = std::ceil(omega * dt / angle - 1e-9);
  if (!(m >= 1.0)) return 1;
  return m >= most ? most : static_cast<int>(m);
}

// Whether two bodies whose surface points lie within r_a and r_b of their centroids, `distance`
// apart and closing at most at `speed` (their relative centroid speed plus each spin times its
// radius), can touch within `time`.
inline bool may_touch_within(double distance, double r_a, double r_b, double speed, double time)
{
  return distance - (r_a + r_b) <= speed * time;
}

}    // namespace erosim

#endif
