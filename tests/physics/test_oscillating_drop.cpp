/// @file test_oscillating_drop.cpp
/// Shape oscillation n = 2 of a free drop (physics.md §9.5; CSF of §4 E17–E25, viscosity of §5
/// E26): a prolate ellipsoid released at rest oscillates with Rayleigh's frequency, damped at Lamb's
/// rate, ω2² = 8σ/(ρR³), β = 5ν/R², ω = √(ω2² − β²). The period must be within 10 % and the decay
/// rate within 30 %. Runs cases/validation/oscillating_drop/oscillating_drop.toml; the numbers are
/// in that folder's README.md.
///
/// Signal: the anisotropic second moment s(t) = I_xx − (I_yy + I_zz)/2, I_kk = ⟨(x_k − x̄_k)²⟩ over
/// the particles. It is ≈ (3/5) R² ε(t) for the mode, smooth (an average over all particles), and
/// blind to the isotropic breathing (acoustic) mode of the weakly compressible start.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "physics_fixture.hpp"

namespace jetsph {
namespace {

/// s(t) = I_xx − (I_yy + I_zz)/2 of the drop [m²].
double anisotropic_moment(integrator::Simulation& sim) {
  auto& s = sim.store();
  const Index n = s.n_local();
  const auto r = s.r();
  std::array<double, 3> c{0, 0, 0}, I{0, 0, 0};
  for (Index i = 0; i < n; ++i) c[0] += r.x[i], c[1] += r.y[i], c[2] += r.z[i];
  for (double& ck : c) ck /= double(n);
  for (Index i = 0; i < n; ++i) {
    const double d[3] = {r.x[i] - c[0], r.y[i] - c[1], r.z[i] - c[2]};
    for (int k = 0; k < 3; ++k) I[k] += d[k] * d[k];
  }
  return (I[0] - 0.5 * (I[1] + I[2])) / double(n);
}

/// Damped cosine s(τ) = e^{−βτ}(a cos ωτ + b sin ωτ) + c.
struct DampedCosine {
  double omega = 0, beta = 0;  // [s^-1]
  double a = 0, b = 0, c = 0;  // [m²]
  double rms = 0;              // residual [m²]
  double amplitude() const { return std::hypot(a, b); }
};

double det3(const std::array<std::array<double, 3>, 3>& M) {
  return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
         M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
}

/// For fixed (ω, β) the model is linear in (a, b, c): least squares by the 3×3 normal equations.
DampedCosine linear_fit(const std::vector<double>& t, const std::vector<double>& s, double omega, double beta) {
  std::array<std::array<double, 3>, 3> M{};
  std::array<double, 3> rhs{};
  auto basis = [&](double tau) {
    const double e = std::exp(-beta * tau);
    return std::array<double, 3>{e * std::cos(omega * tau), e * std::sin(omega * tau), 1.0};
  };
  for (std::size_t k = 0; k < t.size(); ++k) {
    const auto f = basis(t[k]);
    for (int i = 0; i < 3; ++i) {
      rhs[i] += f[i] * s[k];
      for (int j = 0; j < 3; ++j) M[i][j] += f[i] * f[j];
    }
  }
  const double D = det3(M);
  std::array<double, 3> x{};
  for (int col = 0; col < 3; ++col) {  // Cramer's rule
    auto A = M;
    for (int i = 0; i < 3; ++i) A[i][col] = rhs[i];
    x[col] = det3(A) / D;
  }
  DampedCosine fit{omega, beta, x[0], x[1], x[2], 0};
  double ss = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    const auto f = basis(t[k]);
    const double e = fit.a * f[0] + fit.b * f[1] + fit.c - s[k];
    ss += e * e;
  }
  fit.rms = std::sqrt(ss / double(t.size()));
  return fit;
}

/// Nonlinear fit in (ω, β): a grid over ω ∈ [0.5, 1.5] ω0, β ∈ [−β0, 3β0], then a pattern search
/// that halves its steps until they are 1e-6 of the start values.
DampedCosine fit_damped_cosine(const std::vector<double>& t, const std::vector<double>& s, double omega0,
                               double beta0) {
  DampedCosine best = linear_fit(t, s, omega0, beta0);
  const int n_grid = 40;
  for (int i = 0; i <= n_grid; ++i)
    for (int j = 0; j <= n_grid; ++j) {
      const double om = omega0 * (0.5 + double(i) / n_grid), be = beta0 * (-1.0 + 4.0 * j / n_grid);
      const DampedCosine f = linear_fit(t, s, om, be);
      if (f.rms < best.rms) best = f;
    }
  double h_om = omega0 / n_grid, h_be = 4 * beta0 / n_grid;
  while (h_om > 1e-6 * omega0) {
    bool moved = false;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j) {
        if (i == 0 && j == 0) continue;
        const DampedCosine f = linear_fit(t, s, best.omega + i * h_om, best.beta + j * h_be);
        if (f.rms < best.rms) best = f, moved = true;
      }
    if (!moved) h_om *= 0.5, h_be *= 0.5;
  }
  return best;
}

TEST(OscillatingDrop, RayleighPeriodAndLambDamping) {
  auto sim = test::load_case("oscillating_drop");
  const double sigma = 0.072, rho0 = sim->model().eos.rho0, mu = sim->model().mu;  // as in the scene
  // Volume radius of the lattice drop (geometric volume dx³ per particle, §11).
  const double n = double(sim->store().n_local());
  const double R = std::cbrt(3 * n / (4 * std::numbers::pi)) * sim->model().dx;
  const double omega2 = std::sqrt(8 * sigma / (rho0 * R * R * R));
  const double beta = 5 * (mu / rho0) / (R * R);
  const double omega = std::sqrt(omega2 * omega2 - beta * beta);

  // Skip the first 20 µs (≈ 0.1 period, 4 acoustic times 2R/c_s): the lattice-start transient.
  const double t_skip = 2.0e-5;
  const int every = 5;  // sample every 5 steps (≈ 0.75 µs, 250 samples per period)
  std::vector<double> t, s;
  const double s0 = anisotropic_moment(*sim);
  while (sim->time() < sim->run_params().end_time) {
    sim->step();
    if (sim->steps() % every != 0 || sim->time() < t_skip) continue;
    t.push_back(sim->time() - t_skip);
    s.push_back(anisotropic_moment(*sim));
  }
  ASSERT_GT(t.size(), 100u);
  const DampedCosine fit = fit_damped_cosine(t, s, omega, beta);
  const double periods = t.back() * fit.omega / (2 * std::numbers::pi);
  std::printf("oscillating drop: R = %.4g m, s(0) = %.4g m², fit over %.2f periods: omega = %.0f 1/s "
              "(theory %.0f, %+.1f %%), period %.4g s (theory %.4g s), beta = %.0f 1/s (theory %.0f, %+.1f %%), "
              "amplitude %.3g m², offset %.3g m², rms %.3g m²\n",
              R, s0, periods, fit.omega, omega, 100 * (fit.omega / omega - 1), 2 * std::numbers::pi / fit.omega,
              2 * std::numbers::pi / omega, fit.beta, beta, 100 * (fit.beta / beta - 1), fit.amplitude(), fit.c,
              fit.rms);
  RecordProperty("omega_per_s", std::to_string(fit.omega));
  RecordProperty("beta_per_s", std::to_string(fit.beta));

  EXPECT_GT(periods, 2.0) << "the fit must cover at least two periods";
  EXPECT_LT(fit.rms, 0.25 * fit.amplitude()) << "the signal is not a damped cosine";
  EXPECT_NEAR(omega / fit.omega, 1.0, 0.10) << "period off Rayleigh's (with Lamb's damping)";
  EXPECT_NEAR(fit.beta / beta, 1.0, 0.30) << "decay rate off Lamb's 5ν/R²";
}

}  // namespace
}  // namespace jetsph
