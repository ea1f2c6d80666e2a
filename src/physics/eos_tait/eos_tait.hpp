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

  double B() const { return rho0 * cs * cs / gamma; }  // [Pa]
  /// E3: p = B [(ρ/ρ0)^γ − 1]
  double pressure(double rho) const { return B() * (std::pow(rho / rho0, gamma) - 1.0); }
  /// Inverse E3: ρ = ρ0 (1 + p/B)^{1/γ}, argument clamped to >= 1e-6 (E3, E29).
  double density(double p) const {
    return rho0 * std::pow(std::max(1.0 + p / B(), 1e-6), 1.0 / gamma);
  }
};

}  // namespace jetsph::physics
