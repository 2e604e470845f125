// Unit tests of the pure material laws in src/material (no LAMMPS).
#include "material/kernel.h"
#include "material/material_point.h"
#include "material/power.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace erosim;

namespace {

constexpr double pi = 3.14159265358979323846;

Material al6061()
{
  Material m;
  m.rho0 = 2800.0;
  m.shear_modulus = 26.0e9;
  m.eos.kind = EosKind::MieGruneisen;
  m.eos.c0 = 5240.0;
  m.eos.S1 = 1.4;
  m.eos.gamma0 = 1.97;
  m.strength.kind = StrengthKind::JohnsonCook;
  m.strength.A = 335.0e6;
  m.strength.B = 85.0e6;
  m.strength.n = 0.11;
  m.strength.m = 1.0;
  m.strength.T_ref = 296.0;
  m.strength.T_melt = 925.0;
  m.strength.rate = RateModel::CowperSymonds;
  m.strength.D = 6500.0;
  m.strength.P = 4.0;
  m.thermal_softening = true;
  m.specific_heat = 885.0;
  m.taylor_quinney = 0.9;
  m.damage.enabled = true;
  m.damage.D1 = -0.77;
  m.damage.D2 = 1.45;
  m.damage.D3 = -0.47;
  m.damage.D4 = 0.0;
  m.damage.D5 = 1.6;
  return m;
}

double integrate(const Kernel &k, int dim)
{
  // midpoint rule over the support; the kernels are smooth so 20000 cells give ~1e-9
  const int n = 20000;
  const double dr = k.support() / n;
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    const double r = (i + 0.5) * dr;
    s += k.value(r) * (dim == 3 ? 4.0 * pi * r * r : 2.0 * pi * r) * dr;
  }
  return s;
}

}    // namespace

TEST(Kernel, NormalisedInTwoAndThreeDimensions)
{
  for (auto kind : {KernelKind::WendlandC2, KernelKind::CubicSpline})
    for (int dim : {2, 3}) {
      const Kernel k(kind, dim, 1.3e-3);
      EXPECT_NEAR(integrate(k, dim), 1.0, 1e-8) << "kind " << int(kind) << " dim " << dim;
    }
}

TEST(Kernel, GradientFactorIsDerivativeOverR)
{
  for (auto kind : {KernelKind::WendlandC2, KernelKind::CubicSpline}) {
    const Kernel k(kind, 3, 2.0);
    for (double r : {0.3, 0.9, 1.5, 2.5, 3.7}) {
      const double eps = 1e-6;
      const double dwdr = (k.value(r + eps) - k.value(r - eps)) / (2 * eps);
      EXPECT_NEAR(k.gradient_factor(r) * r, dwdr, 1e-7 * std::fabs(dwdr) + 1e-12);
    }
    EXPECT_EQ(k.value(4.0), 0.0);
    EXPECT_EQ(k.gradient_factor(4.1), 0.0);
  }
}

TEST(FlowStress, JohnsonCookByHand)
{
  StrengthParams p = al6061().strength;
  p.rate = RateModel::JohnsonCook;
  p.C = 0.012;
  p.epdot0 = 1.0;
  // (335 + 85 * 0.2^0.11) * (1 + 0.012 ln 1e4) * (1 - (400-296)/(925-296))
  const double expected = (335.0e6 + 85.0e6 * std::pow(0.2, 0.11)) * (1.0 + 0.012 * std::log(1.0e4)) *
      (1.0 - 104.0 / 629.0);
  EXPECT_NEAR(flow_stress(p, 0.2, 1.0e4, 400.0), expected, 1e-6 * expected);
  // below the reference rate the log term is not allowed to soften
  EXPECT_DOUBLE_EQ(rate_factor(p, 0.1), 1.0);
  // at and above the melting temperature the material has no strength
  EXPECT_DOUBLE_EQ(flow_stress(p, 0.2, 1.0e4, 1000.0), 0.0);
  // below the reference temperature no extra hardening
  EXPECT_DOUBLE_EQ(thermal_factor(p, 200.0), 1.0);
}

TEST(FlowStress, UnstrainedPointTakesTheInitialYieldStress)
{
  // ep = 0 skips the power: the static flow stress is A, exactly, and its slope (for Newton) is
  // the capped one of a tiny strain, as before the shortcut
  const StrengthParams p = al6061().strength;
  double slope = 0.0;
  EXPECT_EQ(static_flow_stress(p, 0.0, &slope), p.A);
  EXPECT_NEAR(slope, p.B * p.n * std::pow(1.0e-12, p.n - 1.0), 1e-12 * slope);
  EXPECT_EQ(static_flow_stress(p, -1.0e-9), p.A);
  EXPECT_NEAR(static_flow_stress(p, 1.0e-6), p.A + p.B * std::pow(1.0e-6, p.n), 1e-3);
}

TEST(Power, IntegerExponentsByMultiplicationOthersByPow)
{
  EXPECT_EQ(integer_exponent(4.0), 4);
  EXPECT_EQ(integer_exponent(1.0), 1);
  EXPECT_EQ(integer_exponent(2.5), 0);
  EXPECT_EQ(integer_exponent(0.0), 0);
  // 0.3^4 = 0.0081 by hand; within two roundings of pow
  EXPECT_NEAR(power(0.3, 4.0, integer_exponent(4.0)), 0.0081, 1e-17);
  for (double x : {0.0, 1e-3, 0.37, 0.999, 1.0, 1.7})
    EXPECT_NEAR(power(x, 4.0, 4), std::pow(x, 4.0), 4.0 * std::numeric_limits<double>::epsilon() * std::pow(x, 4.0));
  EXPECT_EQ(power(0.37, 2.5, integer_exponent(2.5)), std::pow(0.37, 2.5));
}

TEST(FlowStress, CowperSymondsByHand)
{
  const StrengthParams p = al6061().strength;
  const double r = 1.0 + std::pow(1.0e5 / 6500.0, 0.25);
  EXPECT_NEAR(rate_factor(p, 1.0e5), r, 1e-12);
  double dr = 0.0;
  rate_factor(p, 1.0e5, &dr);
  const double fd = (rate_factor(p, 1.0e5 * (1 + 1e-7)) - rate_factor(p, 1.0e5 * (1 - 1e-7))) / (2e-7 * 1.0e5);
  EXPECT_NEAR(dr, fd, 1e-6 * fd);
}

TEST(RadialReturn, SatisfiesConsistencyWithRateOfTheStep)
{
  const Material m = al6061();
  const double dt = 1.0e-8, ep = 0.1, T = 350.0;
  for (double strain_inc : {1e-4, 1e-3, 1e-2}) {
    const double sig0 = flow_stress(m.strength, ep, 0.0, T);
    const double trial = sig0 + 3.0 * m.shear_modulus * strain_inc;
    const ReturnResult r = radial_return(m.strength, m.shear_modulus, trial, ep, T, dt);
    ASSERT_TRUE(r.plastic);
    EXPECT_GT(r.dep, 0.0);
    EXPECT_LT(r.dep, strain_inc);
    const double flow = flow_stress(m.strength, ep + r.dep, r.dep / dt, T);
    EXPECT_NEAR(r.sigma_y, flow, 1e-9 * flow);
    EXPECT_NEAR(trial - 3.0 * m.shear_modulus * r.dep, flow, 1e-9 * flow);
    EXPECT_LT(r.iterations, 40);
  }
  // elastic: nothing happens
  const ReturnResult e = radial_return(m.strength, m.shear_modulus, 100.0e6, ep, T, dt);
  EXPECT_FALSE(e.plastic);
  EXPECT_EQ(e.dep, 0.0);
}

TEST(Eos, MieGruneisenFormulaAndSoundSpeed)
{
  const Material m = al6061();
  const double k0 = 2800.0 * 5240.0 * 5240.0;
  const double mu = 0.2, e = 1.0e5;
  const double expected = k0 * mu * (1 + (1 - 1.97 / 2) * mu) / std::pow(1 - 0.4 * mu, 2) + 1.97 * 2800.0 * e;
  EXPECT_NEAR(eos_pressure(m.eos, 2800.0, 2800.0 * (1 + mu), e), expected, 1e-12 * expected);
  // tension: linear in mu plus the energy term
  EXPECT_NEAR(eos_pressure(m.eos, 2800.0, 2800.0 * 0.95, 0.0), -0.05 * k0, 1e-6 * k0);
  // the reference study's printed denominator uses S1 - 2
  EosParams ref = m.eos;
  ref.reference_form = true;
  const double expected_ref = k0 * mu * (1 + (1 - 1.97 / 2) * mu) / std::pow(1 + 0.6 * mu, 2);
  EXPECT_NEAR(eos_pressure(ref, 2800.0, 2800.0 * (1 + mu), 0.0), expected_ref, 1e-12 * expected_ref);
  // isentropic derivative at rest gives the bulk sound speed c0
  double dp = 0.0;
  eos_pressure(m.eos, 2800.0, 2800.0, 0.0, &dp);
  EXPECT_NEAR(std::sqrt(dp), 5240.0, 1e-9 * 5240.0);
  EXPECT_NEAR(mu_singular(m.eos), 2.5, 1e-12);
}

TEST(Damage, FailureStrainAndFloor)
{
  DamageParams d = al6061().damage;
  EXPECT_NEAR(jc_failure_strain(d, 0.0, 1.0, 0.0), 0.68, 1e-12);
  EXPECT_NEAR(jc_failure_strain(d, 1.0 / 3.0, 1.0, 0.5), (-0.77 + 1.45 * std::exp(-0.47 / 3.0)) * 1.8, 1e-12);
  // very high triaxiality: floored, never <= 0
  EXPECT_DOUBLE_EQ(jc_failure_strain(d, 5.0, 1.0, 0.0), d.eps_f_min);
}

TEST(MaterialPoint, ElasticCycleStoresAndReturnsEnergy)
{
  Material m = al6061();
  m.strength.kind = StrengthKind::Elastic;
  m.thermal_softening = false;
  m.damage.enabled = false;
  PointState st;
  st.rho = m.rho0;
  st.T = 296.0;
  Mat3 l;
  l.m[0][1] = 1.0e3;    // simple shear there and back
  const double dt = 1.0e-9;
  for (int i = 0; i < 2000; ++i) ASSERT_EQ(update_material_point(m, l, dt, st), PointStatus::Ok);
  // stored shear energy tau^2/(2 G rho) at gamma = 2e-3
  const double tau = m.shear_modulus * 2.0e-3;
  EXPECT_NEAR(st.e, tau * tau / (2.0 * m.shear_modulus * m.rho0), 1e-3 * st.e);
  l.m[0][1] = -1.0e3;
  for (int i = 0; i < 2000; ++i) update_material_point(m, l, dt, st);
  EXPECT_NEAR(st.e, 0.0, 1e-6 * tau * tau / (2.0 * m.shear_modulus * m.rho0));
  EXPECT_NEAR(st.s.xy, 0.0, 1e-6 * tau);
}

TEST(MaterialPoint, FailedPointCarriesNoTensionNorShear)
{
  Material m = al6061();
  PointState st;
  st.rho = 0.99 * m.rho0;    // in tension
  st.T = 296.0;
  st.D = 1.0;
  Mat3 l;
  l.m[0][1] = 1.0e4;
  ASSERT_EQ(update_material_point(m, l, 1.0e-9, st), PointStatus::Ok);
  EXPECT_EQ(st.p, 0.0);
  EXPECT_EQ(von_mises(st.s), 0.0);
  st.rho = 1.01 * m.rho0;    // compression is still carried
  update_material_point(m, l, 1.0e-9, st);
  EXPECT_GT(st.p, 0.0);
}

TEST(MaterialPoint, FailedPointPulledApartStopsAtTheDensityFloor)
{
  // 100 steps of free expansion at tr(D) dt = 0.3 would take the density to rho0 e^-30: a
  // failed point stops at FAILED_MIN_DENSITY rho0 with no stress, so no work and no change of
  // energy; an intact point follows continuity exactly, and so does a failed one compressed
  Material m = al6061();
  Mat3 l;
  l.m[0][0] = l.m[1][1] = l.m[2][2] = 1.0e6;
  const double dt = 1.0e-7;
  PointState failed;
  failed.rho = m.rho0;
  failed.T = 600.0;
  failed.e = 3.0e5;
  failed.D = 1.0;
  for (int i = 0; i < 100; ++i) ASSERT_EQ(update_material_point(m, l, dt, failed), PointStatus::Ok);
  EXPECT_EQ(failed.rho, FAILED_MIN_DENSITY * m.rho0);
  EXPECT_EQ(failed.p, 0.0);
  EXPECT_EQ(von_mises(failed.s), 0.0);
  EXPECT_NEAR(failed.e, 3.0e5, 1e-9 * 3.0e5);
  PointState intact;
  intact.rho = m.rho0;
  intact.T = 296.0;
  ASSERT_EQ(update_material_point(m, l, dt, intact), PointStatus::Ok);
  EXPECT_NEAR(intact.rho, m.rho0 * std::exp(-0.3), 1e-12 * m.rho0);
  PointState squeezed;
  squeezed.rho = 0.6 * m.rho0;
  squeezed.D = 1.0;
  Mat3 c;
  c.m[0][0] = -1.0e5;
  ASSERT_EQ(update_material_point(m, c, dt, squeezed), PointStatus::Ok);
  EXPECT_NEAR(squeezed.rho, 0.6 * m.rho0 * std::exp(0.01), 1e-12 * m.rho0);
}

TEST(MaterialPoint, FailedPointSignalSpeedHasNoShearTerm)
{
  // intact: sqrt(dp/drho + 4G/(3 rho)); failed: the bulk term alone, c0 at rest density, and
  // expanded twentyfold in free flight not the shear term that grows as 1/rho
  const Material m = al6061();
  PointState st;
  st.rho = m.rho0;
  const double shear0 = 4.0 * m.shear_modulus / (3.0 * m.rho0);
  EXPECT_NEAR(sound_speed(m, st), std::sqrt(5240.0 * 5240.0 + shear0), 1e-9 * 6000.0);
  st.D = 1.0;
  EXPECT_NEAR(sound_speed(m, st), 5240.0, 1e-9 * 5240.0);
  st.rho = m.rho0 / 20.0;
  double dp = 0.0;
  eos_pressure(m.eos, m.rho0, st.rho, st.e, &dp);
  const double bulk = dp > 0.0 ? dp : 0.0;
  EXPECT_NEAR(sound_speed(m, st), std::sqrt(bulk), 1e-9 * 5240.0);
  st.D = 0.0;
  EXPECT_NEAR(sound_speed(m, st), std::sqrt(bulk + 20.0 * shear0), 1e-9 * 16000.0);
  EXPECT_GT(sound_speed(m, st), 2.5 * 5240.0);    // what set the time step before
}

TEST(MaterialPoint, StopsNearTheEosSingularity)
{
  Material m = al6061();
  PointState st;
  st.rho = m.rho0 * 3.47;    // mu = 2.47, singular at 2.5
  st.T = 296.0;
  Mat3 l;
  l.m[0][0] = -1.0e5;
  EXPECT_EQ(update_material_point(m, l, 1.0e-7, st), PointStatus::EosSingular);
}

TEST(CheckMaterial, NamesTheKeywordAndRange)
{
  Material m = al6061();
  EXPECT_EQ(check_material(m), "");
  Material bad = m;
  bad.shear_modulus = -1.0;
  EXPECT_NE(check_material(bad).find("shear"), std::string::npos);
  bad = m;
  bad.strength.n = -0.1;
  EXPECT_NE(check_material(bad).find("n = -0.1 must be in [0, 1]"), std::string::npos);
  bad = m;
  bad.eos.S1 = 2.5;
  EXPECT_NE(check_material(bad).find("singular"), std::string::npos);
  bad = m;
  bad.strength.D = 0.0;
  EXPECT_NE(check_material(bad).find("cowper_symonds: D"), std::string::npos);
  bad = m;
  bad.specific_heat = 0.0;
  EXPECT_NE(check_material(bad).find("thermal: cp"), std::string::npos);
}

TEST(Tensor, InverseAndEigenDecomposition)
{
  const Sym3 a = {4.0, 3.0, 2.0, 0.5, -0.3, 0.2};
  Sym3 inv;
  ASSERT_GT(invert_sym(a, inv), 0.0);
  const Mat3 p = matmul(to_mat(a), to_mat(inv));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(p.m[i][j], i == j ? 1.0 : 0.0, 1e-14);
  double ev[3];
  Mat3 v;
  eigen_sym(a, ev, v);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += v.m[i][k] * ev[k] * v.m[j][k];
      EXPECT_NEAR(s, to_mat(a).m[i][j], 1e-12);
    }
  EXPECT_NEAR(ev[0] + ev[1] + ev[2], 9.0, 1e-12);
}
