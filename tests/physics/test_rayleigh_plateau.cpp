/// @file test_rayleigh_plateau.cpp
/// Rayleigh–Plateau validation (physics.md §9.5; growth rate E34, Rayleigh's inviscid E35) on the
/// scene cases/validation/rayleigh_plateau/rayleigh_plateau.toml: a periodic water column with a
/// cosine radius perturbation, started at rest, no gravity, no walls.
///
/// Measurement (§9.5): every 10 µs the surface particles (E19 flag) are binned in z, the mean radius of
/// each bin is fitted by R̄ + a cos(k(z − z_c)) + b sin(k(z − z_c)), and A = a is the signed amplitude.
/// Linear theory for a start at rest gives A(t) = α e^{ωt} + β e^{−ωt} (α = β = A0/2 inviscid: A0
/// cosh ωt), so the growth rate is the ω that best fits A(t) while A < 0.3 R0 (the transient e^{−ωt}
/// is fitted, not cut away). The theory is E34 for the actual column: R_eq from the particle count
/// (geometric volume dx³ per particle, §11) and x = k R_eq.
///   kR = 0.70: ω within 15 % of E34 (the tolerance).
///   kR = 1.21 (same scene, --set overrides): stable, A stays below 1.2 A(0) and oscillates (A falls
///   below A(0)/2; E35 continued to x > 1 gives a period of 0.9 ms).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "geometry/blocks.hpp"
#include "scene/scene.hpp"
#include "tests/physics/physics_fixture.hpp"

namespace jetsph {
namespace {

const std::string kCase = "rayleigh_plateau";
constexpr double kSampleInterval = 1.0e-5;  // s between amplitude measurements (§9.5)
constexpr double kLinearLimit = 0.3;        // fit only while A < 0.3 R0 (§9.5)

struct Sample {
  double t, A;  // [s], signed cosine amplitude of the surface radius [m]
};

struct ColumnRun {
  std::vector<Sample> samples;
  double R_eq = 0;        // volume-equivalent radius sqrt(N dx³/(π λ)) [m]
  double x = 0;           // k R_eq
  double omega_th = 0;    // E34 growth rate for x < 1 [s^-1]
  double rho0 = 0, sigma = 0, mu = 0;
};

/// E34 (Weber, viscous): ω t_c = sqrt(x²(1 − x²)/2 + (9/4) Oh_R² x⁴) − (3/2) Oh_R x².
double weber_rate(double x, double R, double rho, double sigma, double mu) {
  const double tc = std::sqrt(rho * R * R * R / sigma), oh = mu / std::sqrt(rho * sigma * R);
  return (std::sqrt(x * x * (1 - x * x) / 2 + 2.25 * oh * oh * x * x * x * x) - 1.5 * oh * x * x) / tc;
}

/// Signed cosine amplitude of the surface radius about the column axis (the fluid centroid).
double surface_amplitude(particles::ParticleStore& s, double lambda, double z_c, double dx) {
  const Index n = s.n_local();
  const auto r = s.r();
  const std::int32_t* kind = s.kind();
  const std::int32_t* surf = s.surf();
  double cx = 0, cy = 0, nf = 0;
  for (Index i = 0; i < n; ++i)
    if (kind[i] == static_cast<std::int32_t>(Kind::fluid)) cx += r.x[i], cy += r.y[i], nf += 1;
  cx /= nf, cy /= nf;
  const int n_bins = std::max(4, static_cast<int>(std::lround(lambda / dx)));
  std::vector<double> sum(n_bins, 0), count(n_bins, 0);
  for (Index i = 0; i < n; ++i) {
    if (kind[i] != static_cast<std::int32_t>(Kind::fluid) || !surf[i]) continue;
    double u = std::fmod(double(r.z[i]) - z_c, lambda) / lambda;  // phase in [0, 1), periodic z
    if (u < 0) u += 1;
    const int b = std::min(n_bins - 1, static_cast<int>(u * n_bins));
    sum[b] += std::hypot(r.x[i] - cx, r.y[i] - cy);
    count[b] += 1;
  }
  // Least squares of the bin means on {1, cos, sin} (normal equations, 3x3, Cramer's rule).
  double M[3][3] = {}, rhs[3] = {};
  for (int b = 0; b < n_bins; ++b) {
    if (count[b] == 0) continue;
    const double phase = 2 * std::numbers::pi * (b + 0.5) / n_bins;
    const double f[3] = {1, std::cos(phase), std::sin(phase)}, R = sum[b] / count[b];
    for (int p = 0; p < 3; ++p) {
      rhs[p] += f[p] * R;
      for (int q = 0; q < 3; ++q) M[p][q] += f[p] * f[q];
    }
  }
  auto det3 = [](const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  };
  double Ma[3][3];
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q) Ma[p][q] = q == 1 ? rhs[p] : M[p][q];
  return det3(Ma) / det3(M);
}

/// Runs the scene (with overrides) to its end time, measuring A every kSampleInterval.
ColumnRun run_column(const std::vector<std::string>& overrides) {
  auto sim_ptr = test::load_case(kCase, overrides);
  auto& sim = *sim_ptr;
  // The column's wavelength and phase, read from the same scene the Simulation was built from.
  auto scene = scene::Scene::from_file(test::validation_scene(kCase), overrides);
  const auto blocks = geometry::read_blocks(scene);
  EXPECT_EQ(blocks.size(), 1u);
  const auto& column = blocks.front();
  EXPECT_EQ(column.shape, geometry::Shape::perturbed_cylinder);
  const double lambda = column.wavelength, z_c = column.center[2], dx = sim.model().dx;

  ColumnRun run;
  run.rho0 = sim.model().eos.rho0, run.mu = sim.model().mu;
  run.sigma = 0.072;
  run.R_eq = std::sqrt(sim.diagnostics().n_fluid * dx * dx * dx / (std::numbers::pi * lambda));
  run.x = 2 * std::numbers::pi * run.R_eq / lambda;
  if (run.x < 1) run.omega_th = weber_rate(run.x, run.R_eq, run.rho0, run.sigma, run.mu);

  test::forces_at_start(sim);  // surface flags of the initial state
  run.samples.push_back({0.0, surface_amplitude(sim.store(), lambda, z_c, dx)});
  const double end = sim.run_params().end_time;
  double next = kSampleInterval;
  while (sim.time() < end * (1 - 1e-9)) {
    sim.step();
    if (sim.time() >= next) {
      run.samples.push_back({sim.time(), surface_amplitude(sim.store(), lambda, z_c, dx)});
      next += kSampleInterval;
    }
  }
  const auto d = sim.diagnostics();
  std::printf("kR = %.4f: R_eq = %.2f um, %lld particles, %lld steps, last dt = %.3g s, rho %.1f..%.1f, "
              "max |v| = %.3g m/s\n",
              run.x, run.R_eq * 1e6, d.n_fluid, sim.steps(), sim.dt(), d.rho_min, d.rho_max, d.max_speed);
  for (const auto& s : run.samples) std::printf("  t = %7.2f us  A = %+8.3f um\n", s.t * 1e6, s.A * 1e6);
  return run;
}

/// Residual of the least-squares fit A(t) ≈ α e^{ωt} + β e^{−ωt} (2x2 normal equations).
double two_exponential_residual(const std::vector<Sample>& s, double omega) {
  double m11 = 0, m12 = 0, m22 = 0, r1 = 0, r2 = 0;
  for (const auto& p : s) {
    const double e1 = std::exp(omega * p.t), e2 = std::exp(-omega * p.t);
    m11 += e1 * e1, m12 += e1 * e2, m22 += e2 * e2, r1 += e1 * p.A, r2 += e2 * p.A;
  }
  const double det = m11 * m22 - m12 * m12;
  const double alpha = (r1 * m22 - r2 * m12) / det, beta = (m11 * r2 - m12 * r1) / det;
  double res = 0;
  for (const auto& p : s) {
    const double e = p.A - alpha * std::exp(omega * p.t) - beta * std::exp(-omega * p.t);
    res += e * e;
  }
  return res;
}

/// Growth rate: the ω in (0, omega_hi] minimising the two-exponential residual (scan, then golden section).
double fit_growth_rate(const std::vector<Sample>& s, double omega_hi) {
  constexpr int n_scan = 400;
  int best = 1;
  for (int k = 1; k <= n_scan; ++k)
    if (two_exponential_residual(s, omega_hi * k / n_scan) < two_exponential_residual(s, omega_hi * best / n_scan))
      best = k;
  double a = omega_hi * (best - 1) / n_scan, b = omega_hi * std::min(best + 1, n_scan) / n_scan;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int it = 0; it < 60; ++it) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (two_exponential_residual(s, c) < two_exponential_residual(s, d))
      b = d;
    else
      a = c;
  }
  return (a + b) / 2;
}

TEST(RayleighPlateau, OptimumWavelengthGrowsAtTheWeberRate) {
  const auto run = run_column({});
  ASSERT_LT(run.x, 1.0);
  const double R0 = run.R_eq;
  // The linear part: samples up to the first one with A >= 0.3 R0 (excluded).
  std::vector<Sample> linear;
  for (const auto& s : run.samples) {
    if (s.A >= kLinearLimit * R0) break;
    linear.push_back(s);
  }
  ASSERT_GE(linear.size(), 10u) << "too few samples in the linear regime";
  const double A0 = run.samples.front().A;
  ASSERT_GT(A0, 0.0);
  EXPECT_GT(run.samples.back().A, 2 * A0) << "the column did not grow";
  const double omega = fit_growth_rate(linear, 3 * run.omega_th);
  // Late slope of ln A (last third of the linear window), for the report: biased low by tanh(ωt).
  const auto third = linear.begin() + 2 * static_cast<long>(linear.size()) / 3;
  const double slope = std::log(linear.back().A / third->A) / (linear.back().t - third->t);
  std::printf("kR = %.4f: fitted omega = %.0f 1/s (late d lnA/dt = %.0f), E34 = %.0f 1/s, ratio %.3f, "
              "A0 = %.2f um, %zu samples up to %.0f us\n",
              run.x, omega, slope, run.omega_th, omega / run.omega_th, A0 * 1e6, linear.size(),
              linear.back().t * 1e6);
  EXPECT_NEAR(omega / run.omega_th, 1.0, 0.15);
}

TEST(RayleighPlateau, ShortWavelengthOscillatesInsteadOfGrowing) {
  // λ = 26 dx = 390 µm: kR0 = 1.21 > 1, E35 has no growing root.
  const auto run = run_column({"run.end_time=3.0e-4", "domain.hi=[2.4e-4, 2.4e-4, 3.9e-4]",
                               "geometry.block[0].wavelength=3.9e-4", "geometry.block[0].center=[0.0, 0.0, 1.95e-4]",
                               "geometry.block[0].extent=[0.0, 3.9e-4, 0.0]"});
  ASSERT_GT(run.x, 1.0);
  const double A0 = run.samples.front().A;
  ASSERT_GT(A0, 0.0);
  double A_max = 0, A_min = A0;
  for (const auto& s : run.samples) A_max = std::max(A_max, s.A), A_min = std::min(A_min, s.A);
  std::printf("kR = %.4f: A0 = %.2f um, max A = %.2f um, min A = %.2f um, A(end) = %.2f um\n", run.x, A0 * 1e6,
              A_max * 1e6, A_min * 1e6, run.samples.back().A * 1e6);
  EXPECT_LT(A_max, 1.2 * A0) << "a kR > 1 perturbation grew";
  EXPECT_LT(A_min, 0.5 * A0) << "the perturbation did not oscillate back";
}

}  // namespace
}  // namespace jetsph
