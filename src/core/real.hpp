/// @file real.hpp
/// The floating-point type of particle fields (build option JETSPH_REAL) and small vector helpers.
#pragma once
#include <cstddef>
#include <cstdint>

namespace jetsph {

#if defined(JETSPH_REAL_FLOAT)
using Real = float;
inline constexpr const char* real_name = "float";
#else
using Real = double;
inline constexpr const char* real_name = "double";
#endif

/// Index type of particles and neighbour lists (a rank holds far fewer than 2^31 particles).
using Index = std::int32_t;
/// Stable particle identity, unique over the whole run and all ranks.
using ParticleId = std::int64_t;

/// Plain 3-vector used outside the hot loops (geometry, parameters, diagnostics).
struct Vec3 {
  double x = 0, y = 0, z = 0;
  constexpr double& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
  constexpr double operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
};

/// Particle kinds (physics.md §0). Stored as int32 in the field table.
enum class Kind : std::int32_t { fluid = 0, wall = 1, buffer = 2 };
inline constexpr const char* kind_name(Kind k) {
  return k == Kind::fluid ? "fluid" : (k == Kind::wall ? "wall" : "buffer");
}

inline constexpr std::size_t simd_alignment = 64;  // bytes: one cache line, one zmm register

}  // namespace jetsph
