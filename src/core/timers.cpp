/// @file timers.cpp
#include "core/timers.hpp"

#include <fmt/format.h>

namespace jetsph {

int StageTimers::id(std::string_view name) {
  for (std::size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].name == name) return static_cast<int>(i);
  entries_.push_back(Entry{std::string(name), 0.0, 0});
  return static_cast<int>(entries_.size() - 1);
}

std::string StageTimers::table(double total_s) const {
  std::string s = fmt::format("{:<22}{:>12}{:>9}{:>10}{:>14}\n", "stage", "seconds", "share", "calls",
                              "ms/call");
  double sum = 0;
  for (const auto& e : entries_) {
    if (e.calls == 0) continue;
    sum += e.seconds;
    s += fmt::format("{:<22}{:>12.3f}{:>8.1f}%{:>10}{:>14.4f}\n", e.name, e.seconds,
                     total_s > 0 ? 100.0 * e.seconds / total_s : 0.0, e.calls,
                     1e3 * e.seconds / static_cast<double>(e.calls));
  }
  s += fmt::format("{:<22}{:>12.3f}{:>8.1f}%   (wall {:.3f} s)\n", "sum of stages", sum,
                   total_s > 0 ? 100.0 * sum / total_s : 0.0, total_s);
  return s;
}

}  // namespace jetsph
