/// @file density_correction.cpp
/// Empty-ratio closed forms and quadrature of physics.md §3.1 and §2.2, the per-particle correction
/// factor of §3.2. Derivation and reference values: derivations/derive_density_correction.py,
/// reference/density_correction_C_table.csv.
#include "kernels/density/density_correction.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace jetsph::kernels {

EmptyRatioBranch empty_ratio_branch(double d_tilde, double k_tilde) {
  if (d_tilde >= support_in_h) return EmptyRatioBranch::interior;
  // Far side of the sphere along the normal, seen from the particle: 2a - d (convex) or
  // 2|a| + d (concave). Written as 2/k -+ d like the derivation script so that grid points lying
  // exactly on a boundary (e.g. d = 1, k = 0.5) pick the same branch as the reference table.
  if (k_tilde > 0 && 2.0 / k_tilde - d_tilde < support_in_h) return EmptyRatioBranch::convex_clipped;
  if (k_tilde < 0 && -2.0 / k_tilde + d_tilde < support_in_h)
    return EmptyRatioBranch::concave_clipped;
  return EmptyRatioBranch::regular;
}

double empty_ratio_cubic_spike(double d_tilde, double k_tilde) {
  const double d = d_tilde, k = k_tilde;
  switch (empty_ratio_branch(d, k)) {
    case EmptyRatioBranch::interior: return 0.0;
    case EmptyRatioBranch::regular: {
      // E12, multiplied through by k so that k = 0 (E13, planar) needs no special case.
      const double t = 3.0 - d, t2 = t * t, t5 = t2 * t2 * t;
      return t5 * (28.0 * d + 42.0 + k * (27.0 + 3.0 * d - 4.0 * d * d)) /
             (20412.0 * (1.0 - k * d));
    }
    case EmptyRatioBranch::convex_clipped: {
      // E14, Horner in a = 1/k (here k > 1/3, so a < 3 and the terms stay moderate).
      const double a = 1.0 / k;
      const double d2 = d * d, d3 = d2 * d, d4 = d2 * d2, d5 = d4 * d, d6 = d3 * d3;
      const double c5 = -576.0 * d - 2016.0;
      const double c4 = 432.0 * d2 + 2520.0 * d + 4536.0;
      const double c3 = -128.0 * d3 - 1260.0 * d2 - 3024.0 * d - 3780.0;
      const double c2 = 12.0 * d4 + 756.0 * d2;
      const double c1 = 12.0 * d5 + 756.0 * d3;
      const double c0 = -2.0 * d6 - 189.0 * d4 + 5103.0;
      const double num = (((((320.0 * a + c5) * a + c4) * a + c3) * a + c2) * a + c1) * a + c0;
      return num / 5103.0;
    }
    case EmptyRatioBranch::concave_clipped: {
      // E15 with a = 1/k < 0 (|a| < 3/2 here).
      const double a = 1.0 / k;
      const double d2 = d * d, d3 = d2 * d, d4 = d2 * d2;
      const double c3 = 504.0 - 224.0 * d;
      const double c2 = 252.0 * d2 - 1134.0 * d + 1134.0;
      const double c1 = -140.0 * d3 + 945.0 * d2 - 1890.0 * d + 945.0;
      const double c0 = 35.0 * d4 - 315.0 * d3 + 945.0 * d2 - 945.0 * d;
      const double inner = (((80.0 * a + c3) * a + c2) * a + c1) * a + c0;
      return -4.0 * a * a * a * inner / (5103.0 * (a - d));
    }
  }
  return 0.0;  // unreachable
}

double empty_ratio_wendland_c2(double d_tilde, double k_tilde) {
  const double d = d_tilde;
  if (d >= support_in_h) return 0.0;
  // Keep k inside the regular regime (see the header): 2/k - d >= 3 and -2/k + d >= 3.
  const double k = std::clamp(k_tilde, -2.0 / (support_in_h - d), 2.0 / (support_in_h + d));
  // §2.2: R = (3-d)^6 (72 a d^2 + 216 a d + 216 a - 8d^3 - 9d^2 + 54d + 135) / (314928 (a - d)),
  // multiplied through by k (regular at k = 0; planar R0 = (3-d)^6 (d^2 + 3d + 3)/4374).
  const double t = 3.0 - d, t2 = t * t, t6 = t2 * t2 * t2;
  const double d2 = d * d, d3 = d2 * d;
  const double planar = 72.0 * d2 + 216.0 * d + 216.0;
  const double curved = -8.0 * d3 - 9.0 * d2 + 54.0 * d + 135.0;
  return t6 * (planar + k * curved) / (314928.0 * (1.0 - k * d));
}

namespace {

/// Gauss–Legendre nodes and weights on [-1, 1], by Newton iteration on P_n (computed once).
template <int N>
struct GaussLegendre {
  std::array<double, N> x{}, w{};
  GaussLegendre() {
    for (int i = 0; i < N; ++i) {
      double z = std::cos(std::numbers::pi * (i + 0.75) / (N + 0.5));  // Tricomi initial guess
      double dp = 1.0;
      for (int it = 0; it < 100; ++it) {
        double p0 = 1.0, p1 = z;  // P_0, P_1; recurrence up to P_N
        for (int n = 2; n <= N; ++n) {
          const double p2 = ((2.0 * n - 1.0) * z * p1 - (n - 1.0) * p0) / n;
          p0 = p1;
          p1 = p2;
        }
        dp = N * (z * p1 - p0) / (z * z - 1.0);
        const double dz = p1 / dp;
        z -= dz;
        if (std::abs(dz) < 1e-16) break;
      }
      x[i] = z;
      w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
  }
};

// 16 points per piece: exact for degree 31, the integrands here are polynomials of degree <= 8.
constexpr int gl_points = 16;

const GaussLegendre<gl_points>& gauss_legendre() {
  static const GaussLegendre<gl_points> rule;
  return rule;
}

/// Integral of g over [lo, hi] with the 16-point rule.
template <class G>
double integrate_piece(G&& g, double lo, double hi) {
  const auto& gl = gauss_legendre();
  const double half = 0.5 * (hi - lo), mid = 0.5 * (hi + lo);
  double s = 0.0;
  for (int i = 0; i < gl_points; ++i) s += gl.w[i] * g(mid + half * gl.x[i]);
  return s * half;
}

}  // namespace

double empty_ratio_numeric(KernelKind kind, double d_tilde, double k_tilde) {
  const double d = std::max(d_tilde, 0.0), k = k_tilde;
  if (d >= support_in_h) return 0.0;
  const auto w = [kind](double q) { return kernel_w(kind, q, 1.0); };

  // Pieces: kernel kinks at q = 1, 2 (quintic; harmless for the others), the particle depth d and
  // the far side of the sphere (where f reaches 1 for a convex or returns to 0 for a concave drop).
  std::array<double, 6> cuts{d, 1.0, 2.0, support_in_h, support_in_h, support_in_h};
  if (k > 0) cuts[4] = 2.0 / k - d;
  if (k < 0) cuts[4] = -2.0 / k + d;
  for (double& c : cuts) c = std::clamp(c, d, support_in_h);
  std::sort(cuts.begin(), cuts.end());

  // Shell gas fraction (physics.md §3.1), regular at k = 0, clipped to [0, 1].
  const double inv_den = 1.0 / (4.0 * (1.0 - k * d));
  const auto shell_empty = [&](double r) {
    const double s = r - d;
    const double f = std::clamp(s * (k * s + 2.0) * inv_den / r, 0.0, 1.0);
    return r * r * w(r) * f;
  };
  double num = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
    if (cuts[i + 1] > cuts[i]) num += integrate_piece(shell_empty, cuts[i], cuts[i + 1]);

  // Whole-support weight over the same pieces (= 1/(4 pi) for a normalised kernel).
  const auto shell = [&](double r) { return r * r * w(r); };
  const double den = integrate_piece(shell, 0.0, 1.0) + integrate_piece(shell, 1.0, 2.0) +
                     integrate_piece(shell, 2.0, support_in_h);
  return num / den;
}

double empty_ratio(KernelKind kind, double d_tilde, double k_tilde) {
  switch (kind) {
    case KernelKind::wendland_c2: return empty_ratio_wendland_c2(d_tilde, k_tilde);
    case KernelKind::quintic: return empty_ratio_numeric(kind, d_tilde, k_tilde);
    case KernelKind::cubic_spike: break;
  }
  return empty_ratio_cubic_spike(d_tilde, k_tilde);
}

double correction_factor(const DensityCorrectionParams& params, double d_over_h,
                         double kappa_times_h) {
  const double d = std::max(d_over_h, 0.0);
  if (d >= support_in_h) return 1.0;  // E11 with R = 0: the support does not reach the surface
  // D8: a sphere of curvature k has kappa = div n_hat = 2k, so the sphere model takes the mean
  // curvature kappa/2 (exact for spheres, first-order exact otherwise); literal kappa is a switch.
  double k = params.literal_curvature ? kappa_times_h : 0.5 * kappa_times_h;
  k = std::clamp(k, -params.h_clamp, params.h_clamp);  // §3.2
  // §3.2 small drops (radius below the depth, so the particle would be past the centre): keep
  // the particle inside the sphere model.
  if (k > 0 && d >= 1.0 / k) k = 0.95 / d;
  const double R = empty_ratio(params.kernel, d, k);
  return 1.0 / (1.0 - R);  // E11
}

}  // namespace jetsph::kernels
