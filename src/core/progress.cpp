/// @file progress.cpp
#include "core/progress.hpp"

#include <unistd.h>

#include <algorithm>

#include <fmt/format.h>

namespace jetsph {

Progress::Progress(std::FILE* out, double end_time, double interval_s)
    : out_(out), tty_(out && isatty(fileno(out))), end_time_(end_time), interval_(interval_s),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

double Progress::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string Progress::line(double t, long long step, double dt, long long particles) const {
  const double frac = end_time_ > 0 ? t / end_time_ : 0;
  const double el = elapsed();
  const double eta = frac > 0 ? std::max(0.0, el * (1 - frac) / frac) : 0;
  return fmt::format("t = {:.4e} s ({:5.1f}%)  step {:>8}  dt {:.3e} s  {:>8} particles  {:8.1f} steps/s  "
                     "elapsed {:6.0f} s  ETA {:6.0f} s",
                     t, 100 * frac, step, dt, particles, rate_, el, eta);
}

void Progress::update(double t, long long step, double dt, long long particles, bool force) {
  if (!out_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  const double min_gap = tty_ ? 0.2 : interval_;
  if (!force && since < min_gap) return;
  if (since > 0) rate_ = static_cast<double>(step - last_step_) / since;
  last_ = now;
  last_step_ = step;
  if (tty_)
    fmt::print(out_, "\r{}\x1b[K", line(t, step, dt, particles));
  else
    fmt::print(out_, "{}\n", line(t, step, dt, particles));
  std::fflush(out_);
}

void Progress::finish(double t, long long step, double dt, long long particles) {
  if (!out_) return;
  const double el = elapsed();
  rate_ = el > 0 ? static_cast<double>(step) / el : 0;
  if (tty_) fmt::print(out_, "\r\x1b[K");
  fmt::print(out_, "{}\n", line(t, step, dt, particles));
}

}  // namespace jetsph
