// Tait EOS (physics.md §1, E3): the γ = 7 multiplication path against std::pow, and the inverse.
#include <gtest/gtest.h>

#include <cmath>

#include "physics/eos_tait/eos_tait.hpp"

using jetsph::physics::TaitEos;

// (ρ/ρ0)^7 by x³·x³·x rounds 4 times where pow rounds once: within 4 ulp of (ρ/ρ0)^7 relative,
// so p is within 4 ε B (ρ/ρ0)^7 of the pow form, plus the two roundings of B (x⁷ − 1) that both
// forms make (2 ε |p|): at most ~1e-9 Pa against B = 4.3 MPa at c_s = 55 m/s.
TEST(TaitEos, GammaSevenMatchesPow) {
  const TaitEos eos{1000.0, 55.0, 7.0};
  const double eps = std::ldexp(1.0, -52);
  for (int k = 0; k <= 1000; ++k) {
    const double rho = 300.0 + 1.5 * k;  // 0.3 .. 1.8 ρ0
    const double x = rho / eos.rho0;
    const double want = eos.B() * (std::pow(x, 7.0) - 1.0);
    EXPECT_NEAR(eos.pressure(rho), want, 4 * eps * eos.B() * std::pow(x, 7.0) + 2 * eps * std::abs(want))
        << "rho " << rho;
  }
  EXPECT_EQ(eos.pressure(1000.0), 0.0);  // exactly 0 at ρ0
}

TEST(TaitEos, OtherExponentsUsePowAndTheInverseRoundTrips) {
  for (double gamma : {1.0, 1.4, 7.0}) {
    const TaitEos eos{998.0, 30.0, gamma};
    for (double rho : {800.0, 998.0, 1050.0, 1200.0}) {
      if (gamma != 7.0) {
        EXPECT_DOUBLE_EQ(eos.pressure(rho), eos.B() * (std::pow(rho / 998.0, gamma) - 1.0));
      }
      EXPECT_NEAR(eos.density(eos.pressure(rho)), rho, 1e-12 * rho) << "gamma " << gamma << " rho " << rho;
    }
  }
}

// [fluid] tension_limit: −p is capped there, compression and smaller tensions are unchanged.
TEST(TaitEos, TensionLimitCapsOnlyTheTension) {
  TaitEos eos{1000.0, 55.0, 7.0};
  const double p_small = eos.pressure(999.0), p_large = eos.pressure(900.0), p_comp = eos.pressure(1010.0);
  ASSERT_GT(-p_small, 0.0);
  ASSERT_GT(-p_large, 5.0e4);
  eos.tension_limit = 5.0e4;
  EXPECT_EQ(eos.pressure(999.0), p_small);
  EXPECT_EQ(eos.pressure(900.0), -5.0e4);
  EXPECT_EQ(eos.pressure(1010.0), p_comp);
}
