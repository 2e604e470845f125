/* -*- c++ -*- ----------------------------------------------------------
   erosim: when an erodent has come to rest in its crater (fix erodent at_rest).
   Pure functions, unit-tested alone (tests/test_guards.cpp).
------------------------------------------------------------------------- */

#ifndef EROSIM_REST_CLOCK_H
#define EROSIM_REST_CLOCK_H

namespace erosim {

// An erodent rests, once it has struck, while its kinetic energy is below a fraction of its
// launch energy, in contact or out of contact but not rising: what energy it has left can then
// do at most that fraction of the impact's work.  Out of contact and sinking it hovers in its
// crater, over particles that have sprung back a little, and would otherwise hold the run to
// its time limit; out of contact and rising it is leaving, which is the other way of being done.
inline bool is_resting(bool touched, int contacts, bool rising, double kinetic_energy, double fraction,
                       double launch_energy)
{
  return touched && (contacts > 0 || !rising) && kinetic_energy < fraction * launch_energy;
}

// The time a rest began (since < 0: not resting) and whether it has lasted `duration`: the
// clock starts again whenever the erodent stops resting.  Once at rest it stays at rest.
struct RestClock {
  double since = -1.0;
  bool at_rest = false;
};

// advance the clock to time t; true in the step the rest first reaches `duration`
inline bool advance_rest(RestClock &clock, bool resting, double t, double duration)
{
  if (clock.at_rest) return false;
  if (!resting) {
    clock.since = -1.0;
    return false;
  }
  if (clock.since < 0.0) clock.since = t;
  // a relative tolerance: t is a sum of steps, and a rest of exactly `duration` must count
  if (t - clock.since < duration * (1.0 - 1e-12)) return false;
  clock.at_rest = true;
  return true;
}

}    // namespace erosim

#endif
