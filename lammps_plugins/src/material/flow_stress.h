// Flow stress: Johnson-Cook strain hardening and thermal softening, with the strain-rate
// term either Johnson-Cook logarithmic or Cowper-Symonds (no LAMMPS types).
//
//   sigma_y = (A + B ep^n) * R(epdot) * (1 - T*^m),   T* = (T - T_ref)/(T_melt - T_ref) in [0, 1]
//   R_JC = 1 + C ln(max(epdot/epdot0, 1))     (rates below epdot0 give no rate hardening)
//   R_CS = 1 + (epdot/D)^(1/P)
#ifndef EROSIM_MATERIAL_FLOW_STRESS_H
#define EROSIM_MATERIAL_FLOW_STRESS_H

#include <algorithm>
#include <cmath>

namespace erosim {

enum class StrengthKind : int { Elastic = 0, PerfectlyPlastic = 1, JohnsonCook = 2 };
enum class RateModel : int { None = 0, JohnsonCook = 1, CowperSymonds = 2 };

struct StrengthParams {
  StrengthKind kind = StrengthKind::Elastic;
  double sigma_y = 0.0;                    // perfectly plastic yield stress
  double A = 0.0, B = 0.0, n = 1.0;        // Johnson-Cook hardening
  double m = 1.0;                          // thermal softening exponent
  double T_ref = 293.0, T_melt = 1.0e30;   // reference and melting temperatures
  RateModel rate = RateModel::None;
  double C = 0.0, epdot0 = 1.0;            // Johnson-Cook rate term
  double D = 1.0, P = 1.0;                 // Cowper-Symonds
};

inline double homologous_temperature(double T, double T_ref, double T_melt)
{
  const double t = (T - T_ref) / (T_melt - T_ref);
  return std::min(1.0, std::max(0.0, t));
}

inline double thermal_factor(const StrengthParams &p, double T)
{
  if (p.T_melt >= 1.0e29) return 1.0;
  const double ts = homologous_temperature(T, p.T_ref, p.T_melt);
  if (ts <= 0.0) return 1.0;
  return 1.0 - std::pow(ts, p.m);
}

// Static (rate-free, reference-temperature) flow stress and its derivative in ep.
inline double static_flow_stress(const StrengthParams &p, double ep, double *dsig_dep = nullptr)
{
  if (p.kind == StrengthKind::PerfectlyPlastic) {
    if (dsig_dep) *dsig_dep = 0.0;
    return p.sigma_y;
  }
  const double e = std::max(ep, 0.0);
  if (p.B == 0.0 || p.n == 0.0) {
    if (dsig_dep) *dsig_dep = 0.0;
    return p.A + (p.n == 0.0 ? p.B : 0.0);
  }
  const double en = (e > 0.0) ? std::pow(e, p.n) : 0.0;    // exact: n > 0 here; most points never yield
  if (dsig_dep) {
    // d/dep (B ep^n) is unbounded at ep = 0 for n < 1; cap it at a tiny strain for Newton.
    const double ee = std::max(e, 1.0e-12);
    *dsig_dep = p.B * p.n * en / ee;
    if (e < 1.0e-12) *dsig_dep = p.B * p.n * std::pow(ee, p.n - 1.0);
  }
  return p.A + p.B * en;
}

// Rate factor R(epdot) and dR/depdot.
inline double rate_factor(const StrengthParams &p, double epdot, double *dr_drate = nullptr)
{
  if (dr_drate) *dr_drate = 0.0;
  if (epdot <= 0.0) return 1.0;
  switch (p.rate) {
    case RateModel::JohnsonCook: {
      const double x = epdot / p.epdot0;
      if (x <= 1.0) return 1.0;
      if (dr_drate) *dr_drate = p.C / epdot;
      return 1.0 + p.C * std::log(x);
    }
    case RateModel::CowperSymonds: {
      const double t = std::pow(epdot / p.D, 1.0 / p.P);
      if (dr_drate) *dr_drate = t / (p.P * epdot);
      return 1.0 + t;
    }
    default:
      return 1.0;
  }
}

// Full flow stress at plastic strain ep, plastic strain rate epdot and temperature T.
inline double flow_stress(const StrengthParams &p, double ep, double epdot, double T)
{
  if (p.kind == StrengthKind::Elastic) return 1.0e300;
  return static_flow_stress(p, ep) * rate_factor(p, epdot) * thermal_factor(p, T);
}

}    // namespace erosim

#endif
