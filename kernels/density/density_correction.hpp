/// @file density_correction.hpp
/// Geometric free-surface density correction C = 1/(1 - R) of physics.md §3 (E11–E15, D7, D8):
/// R is the fraction of the kernel weight of a particle at depth d below a locally spherical free
/// surface of signed curvature k that falls in the (unsimulated) gas. Closed forms for the cubic
/// spike (E12–E15) and Wendland C2 (§2.2), a radial quadrature valid for any kernel (used for the
/// quintic spline and as a cross-check), and the per-particle factor with the curvature choice of
/// §3.2. Pure functions of dimensionless arguments: d~ = d/h, k~ = k h, a~ = 1/k~.
#pragma once
#include <string_view>

#include "kernels/common/smoothing_kernel.hpp"

namespace jetsph::kernels {

/// Which closed form of §3.1 applies at (d~, k~). The geometric conditions hold for every kernel of
/// support 3h; the names match the `branch` column of reference/density_correction_C_table.csv.
enum class EmptyRatioBranch {
  regular,          // E12: the support does not reach the far side of the sphere
  convex_clipped,   // E14: k~ > 0 and 2a~ - d~ < 3 (shells beyond the far side are fully empty)
  concave_clipped,  // E15: k~ < 0 and 2|a~| + d~ < 3 (the whole gas sphere is inside the support)
  interior,         // d~ >= 3: the support does not reach the surface, R = 0
};

constexpr std::string_view branch_name(EmptyRatioBranch b) {
  switch (b) {
    case EmptyRatioBranch::convex_clipped: return "convex_clipped";
    case EmptyRatioBranch::concave_clipped: return "concave_clipped";
    case EmptyRatioBranch::interior: return "interior";
    case EmptyRatioBranch::regular: break;
  }
  return "regular";
}

/// Branch selection of §3.1 (k~ = 0 is regular; d~ >= 3 is interior whatever k~).
EmptyRatioBranch empty_ratio_branch(double d_tilde, double k_tilde);

/// R(d~, k~) for the cubic spike kernel (E6): E12 (regular form, no special case at k~ = 0), E14,
/// E15, and 0 for d~ >= 3. Precondition: 0 <= d~ and, for k~ > 0, k~ d~ < 1 (the particle lies
/// between the surface and the centre of the liquid sphere; correction_factor guarantees it).
double empty_ratio_cubic_spike(double d_tilde, double k_tilde);

/// R(d~, k~) for Wendland C2 with support 3h (E9), closed form of §2.2 in its regular-at-k~=0 form.
/// Only the regular and planar forms exist for this kernel (no clipped closed forms are derived), so
/// k~ is clamped into the regular regime of §3.1 before evaluation:
///   convex  k~ <= 2/(3 + d~)  (2a~ - d~ >= 3),   concave  k~ >= -2/(3 - d~)  (2|a~| + d~ >= 3).
/// Within correction_factor's clamp |k~| <= 0.6 the concave limit never binds; the convex one binds
/// only for small drops (d~ > 1/3 at k~ = 0.6), where C is then that of a slightly flatter surface.
/// Use empty_ratio_numeric(KernelKind::wendland_c2, ...) for the exact value in those regimes.
double empty_ratio_wendland_c2(double d_tilde, double k_tilde);

/// R(d~, k~) for any kernel by 1-D radial quadrature of w(q) 4 pi q^2 f(q) over [d~, 3], with the
/// gas fraction of a shell (physics.md §3.1) written regular at k~ = 0,
///   f(r) = (r - d)(k (r - d) + 2) / (4 r (1 - k d))  =  (r - d)(r + 2a - d) / (4 r (a - d)),
/// clipped to [0, 1], so it covers E12–E15 without choosing a branch. Gauss–Legendre on the pieces
/// between the kinks of f and of w; q^2 w f is a polynomial on each piece, so the rule is exact up
/// to rounding. Same precondition as empty_ratio_cubic_spike.
double empty_ratio_numeric(KernelKind kind, double d_tilde, double k_tilde);

/// R with the kernel chosen at run time: closed form for the cubic spike and Wendland C2, quadrature
/// for the quintic spline (no closed form given in physics.md).
double empty_ratio(KernelKind kind, double d_tilde, double k_tilde);

struct DensityCorrectionParams {
  KernelKind kernel = KernelKind::cubic_spike;
  bool literal_curvature = false;  // D8 switch: k~ = kappa h (paper-literal) instead of kappa h / 2
  double h_clamp = 0.6;            // |k~| <= h_clamp (physics.md §3.2) [-]
  double offset_in_dx = 0.5;       // E16 offset delta_off / dx, applied by the caller, not here [-]
};

/// C = 1/(1 - R) (E11) for one particle. `d_over_h` is the distance to the nearest surface particle
/// already including the E16 offset, in units of h; `kappa_times_h` is the CSF curvature
/// kappa^F h (E23/E24, kappa = div n_hat = twice the mean curvature) of that surface particle.
/// Forms k~ = kappa h / 2 (D8; kappa h with literal_curvature), clamps it to [-h_clamp, h_clamp],
/// and for k~ > 0 with d~ >= 1/k~ (drop radius below the depth) sets k~ = 0.95/d~ (§3.2).
/// Returns 1 for d~ >= 3. Negative d~ is treated as 0.
double correction_factor(const DensityCorrectionParams& params, double d_over_h,
                         double kappa_times_h);

}  // namespace jetsph::kernels
