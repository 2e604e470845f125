// One material point of the SPH solid: its parameters, its state and the update of that state
// over one time step from the velocity gradient (no LAMMPS types, unit-testable alone).
//
// Update order for a step dt with velocity gradient L (evaluated at mid-step velocities):
//   1. density by continuity, rho <- rho exp(-tr(D) dt), a failed point's no lower than
//      FAILED_MIN_DENSITY rho0;
//   2. pressure from the EOS at the new density (energy predicted with the old stress);
//   3. deviatoric stress: Jaumann-rate elastic predictor, then J2 radial return to the flow stress
//      (Johnson-Cook or perfectly plastic, rate term JC or Cowper-Symonds, thermal softening);
//   4. adiabatic heating T <- T + chi dW_p / c_p (dW_p specific plastic work), when enabled;
//   5. Johnson-Cook damage; at D >= 1 the point fails: no deviatoric stress, no tension;
//   6. specific internal energy by the trapezoidal stress power, e <- e + dt (s_old+s_new):D/(2 rho).
#ifndef EROSIM_MATERIAL_MATERIAL_POINT_H
#define EROSIM_MATERIAL_MATERIAL_POINT_H

#include "damage.h"
#include "eos.h"
#include "flow_stress.h"
#include "radial_return.h"
#include "tensor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace erosim {

struct Material {
  double rho0 = 0.0;            // reference density
  double shear_modulus = 0.0;   // G
  EosParams eos;
  StrengthParams strength;
  DamageParams damage;
  bool thermal_softening = false;   // adiabatic temperature rise from plastic work
  double specific_heat = 0.0;       // c_p
  double taylor_quinney = 0.9;      // chi
};

struct PointState {
  double rho = 0.0;     // density
  double e = 0.0;       // specific internal energy
  double p = 0.0;       // pressure
  double ep = 0.0;      // equivalent plastic strain
  double epdot = 0.0;   // equivalent plastic strain rate
  double T = 0.0;       // temperature
  double D = 0.0;       // Johnson-Cook damage (failed at >= 1)
  double wp = 0.0;      // specific plastic work
  Sym3 s;               // deviatoric stress
};

enum class PointStatus : int { Ok = 0, NonPositiveDensity = 1, EosSingular = 2, NonFinite = 3 };

inline const char *status_text(PointStatus s)
{
  switch (s) {
    case PointStatus::NonPositiveDensity: return "non-positive density";
    case PointStatus::EosSingular: return "compression at the Mie-Grueneisen singularity";
    case PointStatus::NonFinite: return "non-finite stress or energy";
    default: return "ok";
  }
}

// A failed point pulled apart has cracked: the material separates between points rather than
// thinning within one, and the point carries no tension (step 5).  Its density stops at this
// fraction of rho0.  There its pressure is clipped to zero for any specific energy below
// (1 - 0.5) c0^2 / gamma0 (Mie-Grueneisen; 7 MJ/kg in Al6061-T6, about seven times the energy
// to heat it to melting and melt it), so its stress is as without the floor.  But an ejected
// fragment with too few neighbours for the kernel correction no longer runs its density away to
// zero: its uncorrected velocity gradient B / rho grows as rho falls, and the expansion fed
// itself (docs/stability.md, 500 m/s).
constexpr double FAILED_MIN_DENSITY = 0.5;

// Elastic longitudinal (P-wave) signal speed at the current state: sqrt(dp/drho + 4G/(3 rho)).
// A failed point (D >= 1) carries no deviatoric stress, so it has the bulk term alone: with
// the shear term, a failed fragment expanding in free flight (rho to about rho0/20) reached
// 4.5 times the intact speed and set the time step of the whole run.
inline double sound_speed(const Material &m, const PointState &st)
{
  double dpdrho = 0.0;
  eos_pressure(m.eos, m.rho0, st.rho, st.e, &dpdrho);
  const double shear = st.D >= 1.0 ? 0.0 : 4.0 * m.shear_modulus / (3.0 * st.rho);
  const double c2 = (dpdrho > 0.0 ? dpdrho : 0.0) + shear;
  return std::sqrt(c2 > 0.0 ? c2 : 0.0);
}

// Full Cauchy stress sigma = s - p I.
inline Sym3 cauchy_stress(const PointState &st)
{
  Sym3 sig = st.s;
  sig.xx -= st.p;
  sig.yy -= st.p;
  sig.zz -= st.p;
  return sig;
}

// Advance one material point by dt under the velocity gradient L (L_ab = dv_a/dx_b).
// Returns the plastic strain increment through dep_out when non-null.
inline PointStatus update_material_point(const Material &m, const Mat3 &L, double dt, PointState &st,
                                         double *dep_out = nullptr)
{
  const Sym3 d = symmetric_part(L);
  const double div = trace(d);
  const Sym3 sigma_old = cauchy_stress(st);
  const double rho_old = st.rho;

  // 1. continuity
  st.rho = rho_old * std::exp(-div * dt);
  if (st.D >= 1.0 && st.rho < FAILED_MIN_DENSITY * m.rho0) st.rho = std::min(rho_old, FAILED_MIN_DENSITY * m.rho0);
  if (!(st.rho > 0.0) || !std::isfinite(st.rho)) return PointStatus::NonPositiveDensity;
  const double rho_mid = 0.5 * (rho_old + st.rho);
  const double mu = st.rho / m.rho0 - 1.0;
  if (mu >= 0.98 * mu_singular(m.eos)) return PointStatus::EosSingular;

  // 2. pressure with the energy predicted from the old stress
  const double e_pred = st.e + dt * ddot(sigma_old, d) / rho_mid;
  double p = eos_pressure(m.eos, m.rho0, st.rho, e_pred);

  // 3. deviatoric stress
  const bool failed = st.D >= 1.0;
  double dep = 0.0;
  if (failed) {
    st.s = Sym3();
  } else {
    const Sym3 dd = deviator(d);
    const Sym3 spin = jaumann_spin_terms(L, st.s);
    const double g2 = 2.0 * m.shear_modulus;
    Sym3 trial = {st.s.xx + dt * (g2 * dd.xx + spin.xx), st.s.yy + dt * (g2 * dd.yy + spin.yy),
                  st.s.zz + dt * (g2 * dd.zz + spin.zz), st.s.xy + dt * (g2 * dd.xy + spin.xy),
                  st.s.xz + dt * (g2 * dd.xz + spin.xz), st.s.yz + dt * (g2 * dd.yz + spin.yz)};
    trial = deviator(trial);    // keep it exactly traceless against round-off
    const double seq_trial = von_mises(trial);
    const ReturnResult ret =
        radial_return(m.strength, m.shear_modulus, seq_trial, st.ep, st.T, dt, st.epdot * dt);
    if (ret.plastic && seq_trial > 0.0) {
      dep = ret.dep;
      trial = scaled(trial, ret.sigma_y / seq_trial);
    }
    st.s = trial;
    st.ep += dep;

    // 4. adiabatic heating from the plastic work of this step
    const double dwp = ret.sigma_y * dep / st.rho;
    st.wp += dwp;
    if (m.thermal_softening) st.T += m.taylor_quinney * dwp / m.specific_heat;

    // 5. damage
    if (m.damage.enabled && dep > 0.0) {
      const double tstar = homologous_temperature(st.T, m.strength.T_ref, m.strength.T_melt);
      st.D += damage_increment(m.damage, dep, p, ret.sigma_y, dep / dt, tstar);
      if (st.D >= 1.0) {
        st.D = 1.0;
        st.s = Sym3();
      }
    }
  }
  st.epdot = (dt > 0.0) ? dep / dt : 0.0;
  if (st.D >= 1.0 && p < 0.0) p = 0.0;    // a failed point carries no tension
  st.p = p;

  // 6. energy by the trapezoidal stress power
  const Sym3 sigma_new = cauchy_stress(st);
  Sym3 sigma_avg = {0.5 * (sigma_old.xx + sigma_new.xx), 0.5 * (sigma_old.yy + sigma_new.yy),
                    0.5 * (sigma_old.zz + sigma_new.zz), 0.5 * (sigma_old.xy + sigma_new.xy),
                    0.5 * (sigma_old.xz + sigma_new.xz), 0.5 * (sigma_old.yz + sigma_new.yz)};
  st.e += dt * ddot(sigma_avg, d) / rho_mid;

  if (dep_out) *dep_out = dep;
  if (!std::isfinite(st.e) || !std::isfinite(st.p) || !std::isfinite(st.s.xx + st.s.yy + st.s.xy + st.s.xz + st.s.yz))
    return PointStatus::NonFinite;
  return PointStatus::Ok;
}

// First problem with a parameter set, as "keyword: message with the allowed range"; empty if none.
inline std::string check_material(const Material &m)
{
  auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  if (!(m.rho0 > 0.0)) return "density = " + num(m.rho0) + " must be > 0";
  if (!(m.shear_modulus > 0.0)) return "shear = " + num(m.shear_modulus) + " must be > 0";
  if (m.eos.kind == EosKind::Linear) {
    if (!(m.eos.K > 0.0)) return "eos linear: bulk modulus = " + num(m.eos.K) + " must be > 0";
  } else {
    if (!(m.eos.c0 > 0.0)) return "eos mie_gruneisen: c0 = " + num(m.eos.c0) + " must be > 0";
    if (!(m.eos.S1 >= 0.0)) return "eos mie_gruneisen: S1 = " + num(m.eos.S1) + " must be >= 0";
    if (!(m.eos.gamma0 >= 0.0 && m.eos.gamma0 <= 4.0))
      return "eos mie_gruneisen: gamma0 = " + num(m.eos.gamma0) + " must be in [0, 4]";
    const double mus = mu_singular(m.eos);
    if (mus < 1.0)
      return "eos mie_gruneisen: S1 = " + num(m.eos.S1) + " makes the pressure singular at rho/rho0 = " +
          num(1.0 + mus) + "; the denominator must stay positive up to rho/rho0 = 2 (allowed S1 < " +
          num(m.eos.reference_form ? 3.0 : 2.0) + ")";
  }
  const StrengthParams &s = m.strength;
  if (s.kind == StrengthKind::PerfectlyPlastic && !(s.sigma_y > 0.0))
    return "strength plastic: yield stress = " + num(s.sigma_y) + " must be > 0";
  if (s.kind == StrengthKind::JohnsonCook) {
    if (!(s.A > 0.0)) return "strength johnson_cook: A = " + num(s.A) + " must be > 0";
    if (!(s.B >= 0.0)) return "strength johnson_cook: B = " + num(s.B) + " must be >= 0";
    if (!(s.n >= 0.0 && s.n <= 1.0)) return "strength johnson_cook: n = " + num(s.n) + " must be in [0, 1]";
    if (!(s.m > 0.0)) return "strength johnson_cook: m = " + num(s.m) + " must be > 0";
  }
  if (s.kind != StrengthKind::Elastic && s.T_melt < 1.0e29 && !(s.T_melt > s.T_ref))
    return "temperatures: T_melt = " + num(s.T_melt) + " must exceed T_ref = " + num(s.T_ref);
  if (s.rate == RateModel::JohnsonCook) {
    if (!(s.C >= 0.0)) return "rate johnson_cook: C = " + num(s.C) + " must be >= 0";
    if (!(s.epdot0 > 0.0)) return "rate johnson_cook: epdot0 = " + num(s.epdot0) + " must be > 0";
  }
  if (s.rate == RateModel::CowperSymonds) {
    if (!(s.D > 0.0)) return "rate cowper_symonds: D = " + num(s.D) + " must be > 0";
    if (!(s.P > 0.0)) return "rate cowper_symonds: P = " + num(s.P) + " must be > 0";
  }
  if (m.thermal_softening) {
    if (!(m.specific_heat > 0.0)) return "thermal: cp = " + num(m.specific_heat) + " must be > 0";
    if (!(m.taylor_quinney >= 0.0 && m.taylor_quinney <= 1.0))
      return "thermal: chi = " + num(m.taylor_quinney) + " must be in [0, 1]";
    if (s.kind != StrengthKind::JohnsonCook)
      return "thermal: needs strength johnson_cook (its m, T_ref and T_melt define the softening)";
  }
  if (m.damage.enabled) {
    if (s.kind == StrengthKind::Elastic) return "damage: needs a plastic strength model";
    if (!(m.damage.epdot0 > 0.0)) return "damage johnson_cook: epdot0 = " + num(m.damage.epdot0) + " must be > 0";
    if (!(m.damage.D1 + m.damage.D2 > 0.0))
      return "damage johnson_cook: D1 + D2 = " + num(m.damage.D1 + m.damage.D2) +
          " (failure strain at zero triaxiality) must be > 0";
  }
  return std::string();
}

}    // namespace erosim

#endif
