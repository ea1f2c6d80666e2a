/// @file body_acceleration.hpp
/// The body acceleration b_i of E2 and E5 as a function of a particle's kind and height instead of
/// a per-particle field (24 B per particle in double that no array holds, and no fill or ghost
/// copy per step): every fluid particle gets g (gravity), fluid particles with z >= z_min also
/// a_z e_z (the reservoir's vibration, E5); walls and buffer particles get none (§1). The effects
/// set their part once per force pass (Effect::add_body_acceleration); the driver, the outlet layer
/// and the wall extrapolation (E28, b of the fluid neighbours) evaluate it where they need it.
#pragma once
#include <cstdint>
#include <limits>

#include "core/real.hpp"

namespace jetsph {

struct BodyAcceleration {
  double g[3] = {0, 0, 0};                                 // on every fluid particle [m s^-2]
  double z_min = std::numeric_limits<double>::infinity();  // region of the extra term [m]
  double a_z = 0;                                          // + a_z e_z where z >= z_min [m s^-2]

  /// b of a particle, rounded as Real: g, then + a_z where it applies (the sum a field of b
  /// accumulated from 0 would hold, to the bit).
  void at(bool fluid, Real z, Real& bx, Real& by, Real& bz) const {
    if (!fluid) {
      bx = by = bz = Real(0);
      return;
    }
    bx = Real(g[0]), by = Real(g[1]), bz = Real(g[2]);
    if (z >= Real(z_min)) bz += Real(a_z);
  }
};

}  // namespace jetsph
