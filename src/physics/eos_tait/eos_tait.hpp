/// @file eos_tait.hpp
/// Tait equation of state and its inverse (physics.md §1, E3), background pressure 0.
#pragma once
#include <algorithm>
#include <cmath>

namespace jetsph::physics {

struct TaitEos {
  double rho0 = 1000;  // reference density [kg m^-3]
  double cs = 0;       // artificial sound speed [m s^-1] (E4)
  double gamma = 7;    // polytropic exponent [-]
  double tension_limit = 0;  // largest tension −p [Pa] ([fluid] tension_limit; 0: Tait's own, B)

  double B() const { return rho0 * cs * cs / gamma; }  // [Pa]
  /// E3: p = B [(ρ/ρ0)^γ − 1]. The paper's γ = 7 by x³·x³·x, four roundings (within 4 ulp of
  /// pow, tests/unit/test_eos.cpp), where libm's pow cost 2 % of a jet step.
  double pressure(double rho) const {
    const double x = rho / rho0;
    double p;
    if (gamma == 7) {
      const double x3 = x * x * x;
      p = B() * (x3 * x3 * x - 1.0);
    } else {
      p = B() * (std::pow(x, gamma) - 1.0);
    }
    return tension_limit > 0 ? std::max(p, -tension_limit) : p;
  }
  /// Inverse E3: ρ = ρ0 (1 + p/B)^{1/γ}, argument clamped to >= 1e-6 (E3, E29).
  double density(double p) const {
    return rho0 * std::pow(std::max(1.0 + p / B(), 1e-6), 1.0 / gamma);
  }
};

}  // namespace jetsph::physics
