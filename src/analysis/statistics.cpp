/// @file statistics.cpp
/// Mean, standard deviation, Student-t interval and dominant period (statistics.hpp, physics.md §11).
#include "analysis/statistics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

namespace jetsph::analysis::stats {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

// Continued fraction of I_x(a, b) (its convergent form for x < (a+1)/(a+b+2)), evaluated by the
// modified Lentz method: f = 1/(1 + d1/(1 + d2/(1 + ...))), with
//   d_{2m+1} = −(a+m)(a+b+m) x / ((a+2m)(a+2m+1)),   d_{2m} = m(b−m) x / ((a+2m−1)(a+2m)).
double beta_continued_fraction(double x, double a, double b) {
  constexpr double tiny = 1e-300;  // keeps the Lentz ratios finite
  constexpr double eps = 1e-15;
  constexpr int max_terms = 10000;
  auto guard = [](double v) { return std::abs(v) < tiny ? tiny : v; };
  // Start: f_0 = 1 / (1 + d_1).
  double c = 1.0;
  double d = 1.0 / guard(1.0 - (a + b) * x / (a + 1.0));
  double f = d;
  for (int m = 1; m <= max_terms; ++m) {
    const double dm = m;
    // Even term d_{2m}.
    const double even = dm * (b - dm) * x / ((a + 2 * dm - 1) * (a + 2 * dm));
    d = 1.0 / guard(1.0 + even * d);
    c = guard(1.0 + even / c);
    f *= c * d;
    // Odd term d_{2m+1}.
    const double odd = -(a + dm) * (a + b + dm) * x / ((a + 2 * dm) * (a + 2 * dm + 1));
    d = 1.0 / guard(1.0 + odd * d);
    c = guard(1.0 + odd / c);
    const double step = c * d;
    f *= step;
    if (std::abs(step - 1.0) < eps) break;
  }
  return f;
}

}  // namespace

double mean(std::span<const double> x) {
  if (x.empty()) return nan;
  double s = 0;
  for (const double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double sample_stddev(std::span<const double> x) {
  if (x.size() < 2) return nan;
  const double m = mean(x);
  double s2 = 0;
  for (const double v : x) s2 += (v - m) * (v - m);
  return std::sqrt(s2 / static_cast<double>(x.size() - 1));
}

double incomplete_beta(double x, double a, double b) {
  if (!(a > 0) || !(b > 0) || !(x >= 0) || !(x <= 1)) return nan;
  if (x == 0) return 0;
  if (x == 1) return 1;
  // Prefactor x^a (1−x)^b / (a B(a, b)), through logarithms to avoid overflow.
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                           b * std::log1p(-x);
  // The fraction converges fast below the mean of the beta distribution; above it use the
  // symmetry I_x(a, b) = 1 − I_{1−x}(b, a).
  if (x < (a + 1) / (a + b + 2)) return std::exp(log_front) * beta_continued_fraction(x, a, b) / a;
  return 1.0 - std::exp(log_front) * beta_continued_fraction(1.0 - x, b, a) / b;
}

double student_t_cdf(double t, double nu) {
  if (!(nu > 0) || std::isnan(t)) return nan;
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  // P(|T| > |t|) = I_{ν/(ν+t²)}(ν/2, 1/2).
  const double tail = 0.5 * incomplete_beta(nu / (nu + t * t), 0.5 * nu, 0.5);
  return t >= 0 ? 1.0 - tail : tail;
}

double student_t_quantile(double p, double nu) {
  if (!(p > 0) || !(p < 1) || !(nu > 0)) return nan;
  if (p == 0.5) return 0;
  if (p < 0.5) return -student_t_quantile(1.0 - p, nu);
  // Bracket [0, hi] with CDF(hi) ≥ p, then bisect: robust for every ν (the CDF is monotone).
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, nu) < p) {
    lo = hi;
    hi *= 2;
    if (hi > 1e300) return std::numeric_limits<double>::infinity();
  }
  for (int it = 0; it < 400 && hi - lo > 1e-13 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, nu) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double confidence_half_width(std::span<const double> x, double level) {
  if (x.size() < 2 || !(level > 0) || !(level < 1)) return nan;
  const double n = static_cast<double>(x.size());
  return student_t_quantile(0.5 * (1 + level), n - 1) * sample_stddev(x) / std::sqrt(n);
}

double relative_error(double a, double ref) { return std::abs(a - ref) / std::abs(ref); }

double dominant_period(std::span<const double> y, double dt) {
  const std::size_t n = y.size();
  if (n < 8 || !(dt > 0)) return nan;
  const double m = mean(y);
  // A series that varies by no more than rounding of its values (a constant L_b measured from
  // float positions varies by ~1e-7 of itself) has no dominant period: its spectrum is noise.
  double dev = 0;
  for (const double v : y) dev = std::max(dev, std::abs(v - m));
  if (!(dev > constant_tolerance * std::abs(m))) return nan;
  std::vector<double> w(n);  // windowed, mean-free samples
  for (std::size_t k = 0; k < n; ++k) {
    const double hann = 0.5 * (1 - std::cos(2 * std::numbers::pi * double(k) / double(n - 1)));
    w[k] = hann * (y[k] - m);
  }
  // Twiddle table: e^{-2πi q/n}, indexed by (j k) mod n so that large j k lose no accuracy.
  std::vector<double> cs(n), sn(n);
  for (std::size_t q = 0; q < n; ++q) {
    const double phi = 2 * std::numbers::pi * double(q) / double(n);
    cs[q] = std::cos(phi);
    sn[q] = std::sin(phi);
  }
  const std::size_t j_max = n / 2;
  std::vector<double> mag(j_max + 2);
  for (std::size_t j = 0; j <= j_max + 1; ++j) {
    double re = 0, im = 0;
    std::size_t q = 0;  // (j k) mod n
    for (std::size_t k = 0; k < n; ++k) {
      re += w[k] * cs[q];
      im -= w[k] * sn[q];
      q += j;
      if (q >= n) q -= n;
    }
    mag[j] = std::hypot(re, im);
  }
  std::size_t peak = 1;
  for (std::size_t j = 2; j <= j_max; ++j)
    if (mag[j] > mag[peak]) peak = j;
  if (!(mag[peak] > 0)) return nan;  // variation only where the window is 0
  // Parabola through the log magnitudes of the peak and its neighbours: vertex offset in bins.
  constexpr double floor = 1e-300;
  const double a = std::log(std::max(mag[peak - 1], floor));
  const double b = std::log(mag[peak]);
  const double c = std::log(std::max(mag[peak + 1], floor));
  const double curv = a - 2 * b + c;
  const double delta = curv < 0 ? std::clamp(0.5 * (a - c) / curv, -0.5, 0.5) : 0.0;
  return double(n) * dt / (double(peak) + delta);
}

double phase_coherence(std::span<const double> t, double f) {
  if (t.empty()) return nan;
  double c = 0, s = 0;
  for (const double tk : t) {
    const double phase = f * tk - std::floor(f * tk);  // reduced first: f t_k ~ 10–40 periods
    c += std::cos(2 * std::numbers::pi * phase);
    s += std::sin(2 * std::numbers::pi * phase);
  }
  return std::hypot(c, s) / double(t.size());
}

}  // namespace jetsph::analysis::stats
