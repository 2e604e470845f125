// The penalty contact law of fix erodent (no LAMMPS types), for a target particle on an erodent
// and for two erodents alike.  Pure function, unit-tested alone (tests/test_geometry.cpp).
#ifndef EROSIM_GEOMETRY_CONTACT_LAW_H
#define EROSIM_GEOMETRY_CONTACT_LAW_H

#include "quaternion.h"

#include <algorithm>

namespace erosim {

struct ContactForce {
  double fn = 0.0;    // normal force, along the outward normal of the surface pushed against
  Vec3 ft;            // friction force, against the sliding velocity
};

// Normal force: the spring k delta less the damper c v_n (v_n the normal relative velocity,
// negative while approaching), never attractive.  Regularised Coulomb friction: viscous below
// the slip speed, which is raised to mu fn dt / m where needed so that the sticking regime stays
// stable for the explicit step instead of chattering (a stiff damper c with c dt / m > 1
// overshoots).  vt: the tangential relative velocity; m: the particle's or the pair's reduced mass.
inline ContactForce penalty_contact(double spring, double damper, double vn, const Vec3 &vt, double mu,
                                    double slip_velocity, double dt, double mass)
{
  ContactForce out;
  out.fn = spring - damper * vn;
  if (out.fn < 0.0) out.fn = 0.0;
  const double vfloor = std::max(slip_velocity, mu * out.fn * dt / mass);
  out.ft = (-mu * out.fn / std::max(norm(vt), vfloor)) * vt;
  return out;
}

}    // namespace erosim

#endif
