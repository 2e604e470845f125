// Unit tests of the run guards in src/guards (no LAMMPS): energy drift, tunnelling depth,
// tensile clumping, the rest clock of fix erodent at_rest.
#include "guards/energy_drift.h"
#include "guards/rest_clock.h"
#include "guards/tensile_clump.h"
#include "guards/tunnel_depth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace erosim;

TEST(EnergyDrift, RelativeToInitialOrGivenScale)
{
  EXPECT_DOUBLE_EQ(relative_drift(102.0, 100.0, 0.0), 0.02);
  EXPECT_DOUBLE_EQ(relative_drift(98.0, 100.0, 0.0), -0.02);
  // a negative initial total (bound system) still scales by its magnitude
  EXPECT_DOUBLE_EQ(relative_drift(-98.0, -100.0, 0.0), 0.02);
  EXPECT_DOUBLE_EQ(relative_drift(105.0, 100.0, 50.0), 0.1);
  EXPECT_DOUBLE_EQ(relative_drift(5.0, 0.0, 0.0), 0.0);    // no scale: nothing to judge
}

TEST(EnergyDrift, GrowthAlwaysLossOnlyWhenAsked)
{
  EXPECT_EQ(judge_drift(101.9, 100.0, 0.0, 0.02, false), DriftVerdict::Within);
  EXPECT_EQ(judge_drift(102.1, 100.0, 0.0, 0.02, false), DriftVerdict::Growth);
  EXPECT_EQ(judge_drift(90.0, 100.0, 0.0, 0.02, false), DriftVerdict::Within);
  EXPECT_EQ(judge_drift(97.9, 100.0, 0.0, 0.02, true), DriftVerdict::Loss);
  EXPECT_EQ(judge_drift(std::numeric_limits<double>::quiet_NaN(), 100.0, 0.0, 0.02, true),
            DriftVerdict::NonFinite);
  EXPECT_EQ(judge_drift(std::numeric_limits<double>::infinity(), 100.0, 0.0, 0.02, false),
            DriftVerdict::NonFinite);
}

TEST(TunnelDepth, EquivalentRadiusOfDiscAndSphere)
{
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(equivalent_radius(pi * 4.0, 2), 2.0, 1e-12);
  EXPECT_NEAR(equivalent_radius(4.0 / 3.0 * pi * 8.0, 3), 2.0, 1e-12);
  EXPECT_EQ(equivalent_radius(0.0, 2), 0.0);
}

TEST(TunnelDepth, DeeperThanContactRadiusPlusFractionOfSize)
{
  const double limit = tunnel_depth_limit(30e-6, 0.05, 2e-3);
  EXPECT_NEAR(limit, 130e-6, 1e-15);
  EXPECT_FALSE(is_tunnelling(+10e-6, limit));     // outside: ordinary contact
  EXPECT_FALSE(is_tunnelling(-100e-6, limit));    // inside but within the limit
  EXPECT_TRUE(is_tunnelling(-131e-6, limit));
}

TEST(TensileClump, OnlyIntactParticlesInTension)
{
  EXPECT_TRUE(can_clump(-1e6, 0.5));
  EXPECT_FALSE(can_clump(+1e6, 0.0));    // compression: the EOS keeps particles apart
  EXPECT_FALSE(can_clump(-1e6, 1.0));    // failed point carries no tension
  EXPECT_DOUBLE_EQ(clump_distance_squared(0.3, 10.0), 9.0);
}

TEST(RestClock, RestsBelowTheFractionInContactOrSinking)
{
  EXPECT_TRUE(erosim::is_resting(true, 3, false, 0.9, 0.01, 100.0));
  EXPECT_TRUE(erosim::is_resting(true, 3, true, 0.9, 0.01, 100.0));      // rocking in contact
  EXPECT_FALSE(erosim::is_resting(true, 3, false, 1.0, 0.01, 100.0));    // at the fraction: not below
  EXPECT_TRUE(erosim::is_resting(true, 0, false, 0.0, 0.01, 100.0));     // out of contact, hovering
  EXPECT_FALSE(erosim::is_resting(true, 0, true, 0.0, 0.01, 100.0));     // out of contact and rising: leaving
  EXPECT_FALSE(erosim::is_resting(false, 3, false, 0.0, 0.01, 100.0));   // has not struck yet
}

TEST(RestClock, AtRestAfterAnUnbrokenSpanAndLatched)
{
  erosim::RestClock clock;
  // resting at t = 1, 2; broken at 3; resting again from 4: at rest at 4 + 2.5 = 6.5, not before
  EXPECT_FALSE(erosim::advance_rest(clock, true, 1.0, 2.5));
  EXPECT_FALSE(erosim::advance_rest(clock, true, 2.0, 2.5));
  EXPECT_FALSE(erosim::advance_rest(clock, false, 3.0, 2.5));
  EXPECT_LT(clock.since, 0.0);
  EXPECT_FALSE(erosim::advance_rest(clock, true, 4.0, 2.5));
  EXPECT_FALSE(erosim::advance_rest(clock, true, 6.0, 2.5));
  EXPECT_TRUE(erosim::advance_rest(clock, true, 6.5, 2.5));
  EXPECT_TRUE(clock.at_rest);
  EXPECT_DOUBLE_EQ(clock.since, 4.0);
  // latched: reported once, and kept when the erodent moves again
  EXPECT_FALSE(erosim::advance_rest(clock, false, 7.0, 2.5));
  EXPECT_TRUE(clock.at_rest);
}
