/// @file test_vibration.cpp
/// Vibration of the reservoir (physics.md E5, §7.4; validation 9 of §9.5: "the exit flux oscillates
/// at the vibration frequency (spectral peak within 2 % of F); report the modulation amplitude ε
/// against §7.4").
/// 1. Unit test: the body acceleration of E5 against a_v(t) = A0 (2πF)² sin(2πF t + φ) along −e_z,
///    on fluid particles with z >= region_z_min only (walls fixed, fluid below untouched).
/// 2. Validation: cases/validation/vibration (README.md there), the straight-tube inflow with the
///    upper column vibrated; the exit-flux series of analysis::ExitFlux, Hann-windowed, its DFT
///    evaluated on a fine frequency grid; peak vs F; ε vs ε ≈ A0 ω³ V_res L_res/(2 c_s² Q).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <vector>

#include "analysis/exit_flux.hpp"
#include "physics/vibration/vibration.hpp"
#include "physics_fixture.hpp"

namespace jetsph {
namespace {

constexpr double pi = std::numbers::pi;

TEST(Vibration, BodyForceMatchesE5OnTheRegionOnly) {
  const double A0 = 2.2e-5, F = 8400, phase = 0.7, z0 = 4.0e-3;
  auto scene = scene::Scene::from_string(R"(
[run]
end_time = 1.0e-3
[domain]
spacing = 1.0e-3
lo = [0.0, 0.0, 0.0]
hi = [6.0e-3, 6.0e-3, 1.0e-2]
[fluid]
sound_speed = 10.0
[walls]
[vibration]
amplitude = 2.2e-5
frequency = 8400.0
region_z_min = 4.0e-3
phase = 0.7
[[geometry.block]]
kind = "wall"
shape = "box"
lo = [0.0, 0.0, 0.0]
hi = [6.0e-3, 6.0e-3, 3.0e-3]
[[geometry.block]]
kind = "fluid"
shape = "box"
lo = [0.0, 0.0, 3.0e-3]
hi = [6.0e-3, 6.0e-3, 8.0e-3]
)", "vibration_unit");
  integrator::Simulation sim(scene);
  scene.finish();
  const physics::Vibration* vib = nullptr;
  for (const auto& e : sim.effects())
    if (e->name() == "vibration") vib = static_cast<const physics::Vibration*>(e.get());
  ASSERT_NE(vib, nullptr);
  const double w = 2 * pi * F;
  EXPECT_NEAR(vib->max_body_acceleration(), A0 * w * w, 1e-9 * A0 * w * w);
  for (double t : {0.0, 1.3e-5, 4.1e-5, 1.0e-4})
    EXPECT_NEAR(vib->acceleration(t), A0 * w * w * std::sin(w * t + phase), 1e-9 * A0 * w * w);

  test::forces_at_start(sim);  // t = 0: a_v = A0 ω² sin φ
  auto& s = sim.store();
  const double b_expected = -A0 * w * w * std::sin(phase);  // along e_f = −e_z
  int n_in = 0, n_out = 0, n_wall = 0;
  const BodyAcceleration body = sim.body_acceleration();
  for (Index i = 0; i < s.n_local(); ++i) {
    const auto k = static_cast<Kind>(s.kind()[i]);
    Real bx, by, bz;
    body.at(k == Kind::fluid, s.r().z[i], bx, by, bz);
    ASSERT_EQ(bx, 0);
    ASSERT_EQ(by, 0);
    if (k == Kind::wall) {
      ASSERT_EQ(bz, 0) << "walls are fixed";
      ++n_wall;
    } else if (s.r().z[i] >= z0) {
      ASSERT_NEAR(bz, b_expected, 1e-6 * std::abs(b_expected));
      ++n_in;
    } else {
      ASSERT_EQ(bz, 0) << "fluid below region_z_min";
      ++n_out;
    }
  }
  EXPECT_GT(n_in, 0);
  EXPECT_GT(n_out, 0);
  EXPECT_GT(n_wall, 0);
}

/// |Σ_k w_k (x_k − x̄) e^{−iωt_k}| with a Hann window w over the series (uniform sampling).
double windowed_dft(const std::vector<double>& t, const std::vector<double>& x, double mean, double f) {
  std::complex<double> sum = 0;
  const std::size_t n = x.size();
  for (std::size_t k = 0; k < n; ++k) {
    const double wk = 0.5 * (1 - std::cos(2 * pi * double(k) / double(n - 1)));
    sum += wk * (x[k] - mean) * std::exp(std::complex<double>(0, -2 * pi * f * t[k]));
  }
  return std::abs(sum);
}

TEST(Vibration, ExitFluxOscillatesAtF) {
  constexpr double dx = 1.5e-5, R = 7.5e-5, Q = 9.7193e-8;  // scene values [m, m, m³/s]
  constexpr double t_start = 7.0e-5;                         // s: after the start-up (test_inflow.cpp)
  auto sim = test::load_case("vibration");
  const physics::Vibration* vib = nullptr;
  for (const auto& e : sim->effects())
    if (e->name() == "vibration") vib = static_cast<const physics::Vibration*>(e.get());
  ASSERT_NE(vib, nullptr);
  const double F = vib->params().frequency, A0 = vib->params().amplitude;
  const double t_end = sim->run_params().end_time;
  analysis::ExitFlux exit(0.0, dx, {dx, R, 1, {0.0, 0.0}});
  while (sim->time() < t_end - 1e-12) {
    sim->step();
    exit.sample(sim->store(), sim->time());
  }
  // Flux on a uniform grid of Δ = 2 µs (about 60 samples per period) from the cumulative volume.
  const double delta = 2.0e-6;
  const auto& ts = exit.times();
  const auto& vol = exit.volume();
  auto volume_at = [&](double t) {
    const auto it = std::lower_bound(ts.begin(), ts.end(), t);
    const std::size_t j = std::clamp<std::size_t>(it - ts.begin(), 1, ts.size() - 1);
    return vol[j - 1] + (vol[j] - vol[j - 1]) * (t - ts[j - 1]) / (ts[j] - ts[j - 1]);
  };
  std::vector<double> tc, q;
  for (double t = t_start; t + delta <= t_end; t += delta) {
    tc.push_back(t + 0.5 * delta);
    q.push_back((volume_at(t + delta) - volume_at(t)) / delta);
  }
  double mean = 0;
  for (double x : q) mean += x;
  mean /= double(q.size());
  // Peak of the windowed spectrum over 2–30 kHz on a 10 Hz grid (the DFT bins of the record are
  // 1/T ≈ 2 kHz apart; the continuous transform locates a clean sinusoid's peak much finer).
  double f_peak = 0, a_peak = 0;
  for (double f = 2000; f <= 30000; f += 10) {
    const double a = windowed_dft(tc, q, mean, f);
    if (a > a_peak) a_peak = a, f_peak = f;
  }
  // Amplitude of the sinusoid: |X(f)| = A Σw / 2 for a Hann window (Σw = (n − 1)/2).
  const double amplitude = 2 * a_peak / (0.5 * double(q.size() - 1));
  const double eps = amplitude / mean;
  // §7.4 lumped estimate: vibrated column L_res = interface − region_z_min, V_res = π R² L_res.
  const double w = 2 * pi * F, cs = sim->model().eos.cs;
  const double L_res = 3.0e-4 - vib->params().region_z_min, V_res = pi * R * R * L_res;
  const double eps_lumped = A0 * w * w * w * V_res * L_res / (2 * cs * cs * Q);
  std::printf("[vibration] %zu flux samples over [%.2e, %.2e] s, mean flux %.4f Q; spectral peak %.0f Hz "
              "(F = %.0f Hz, %+.2f %%); ε = %.4f measured, %.4f lumped (§7.4, A0 = %.3g m, L_res = %.3g m)\n",
              q.size(), t_start, t_end, mean / Q, f_peak, F, 100 * (f_peak - F) / F, eps, eps_lumped, A0, L_res);
  for (double f : {0.5 * F, F, 1.5 * F, 2 * F, 3 * F})
    std::printf("[vibration] |X(%6.0f Hz)| / |X(peak)| = %.3f\n", f, windowed_dft(tc, q, mean, f) / a_peak);
  EXPECT_NEAR(f_peak / F, 1.0, 0.02);
  // ε and the mean flux are reported, not asserted: measured ε = 0.52 against 0.027 lumped, with a
  // second harmonic at half the fundamental — far outside the linear, quasi-static §7.4 regime
  // (README.md).
  EXPECT_GT(eps, 0.0);
}

}  // namespace
}  // namespace jetsph
