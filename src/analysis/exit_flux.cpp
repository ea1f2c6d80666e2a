/// @file exit_flux.cpp
/// Crossing count and slab profile of ExitFlux (physics.md §2.1 particle volume dx³, §7.2, §7.4).
#include "analysis/exit_flux.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jetsph::analysis {

ExitFlux::ExitFlux(double z_plane, double dx, const Params& params)
    : z_plane_(z_plane), vol_(dx * dx * dx), p_(params) {
  if (!(dx > 0) || p_.n_bins < 1 || p_.r_max < 0 || p_.half_width < 0)
    throw std::invalid_argument("ExitFlux: need dx > 0, n_bins >= 1, r_max >= 0, half_width >= 0");
  if (p_.half_width == 0) p_.half_width = 0.5 * dx * (1 + 1e-9);
  clear_profile();
}

ExitFlux::State ExitFlux::state() const {
  State s;
  s.above.assign(above_.begin(), above_.end());
  std::sort(s.above.begin(), s.above.end());
  s.times = times_;
  s.volume = volume_;
  s.sum_vz = sum_vz_;
  s.sum_r = sum_r_;
  s.sum_r2 = sum_r2_;
  s.count = count_;
  s.profile_samples = profile_samples_;
  return s;
}

void ExitFlux::restore(const State& s) {
  if (s.count.size() != static_cast<std::size_t>(p_.n_bins) || s.times.size() != s.volume.size())
    throw std::invalid_argument("ExitFlux::restore: state of a different profile or inconsistent");
  above_.clear();
  above_.insert(s.above.begin(), s.above.end());
  times_ = s.times;
  volume_ = s.volume;
  sum_vz_ = s.sum_vz;
  sum_r_ = s.sum_r;
  sum_r2_ = s.sum_r2;
  count_ = s.count;
  profile_samples_ = s.profile_samples;
}

void ExitFlux::clear_profile() {
  sum_vz_.assign(p_.n_bins, 0.0);
  sum_r_.assign(p_.n_bins, 0.0);
  sum_r2_.assign(p_.n_bins, 0.0);
  count_.assign(p_.n_bins, 0);
  profile_samples_ = 0;
}

void ExitFlux::sample(particles::ParticleStore& store, double time) {
  const Index n = store.n_local();
  const auto r = store.r(), v = store.v();
  const std::int32_t* kind = store.kind();
  const std::int64_t* id = store.id();
  const double r2_cross = p_.r_max > 0 ? p_.r_max * p_.r_max : INFINITY;
  const double bin = bin_width();
  const bool first = times_.empty();
  long long net = 0;  // downward minus upward crossings
  std::unordered_map<std::int64_t, bool> above;
  above.reserve(above_.size() + 16);
  for (Index i = 0; i < n; ++i) {
    if (kind[i] != static_cast<std::int32_t>(Kind::fluid)) continue;
    const double dxa = r.x[i] - p_.axis[0], dya = r.y[i] - p_.axis[1], z = r.z[i];
    const double rr2 = dxa * dxa + dya * dya;
    const bool up = z >= z_plane_;
    if (rr2 < r2_cross) {
      above.emplace(id[i], up);
      if (const auto it = above_.find(id[i]); it != above_.end() && it->second != up) net += it->second ? 1 : -1;
    }
    if (std::abs(z - z_plane_) < p_.half_width && p_.r_max > 0) {
      const double rr = std::sqrt(rr2);
      const int k = static_cast<int>(rr / bin);
      if (k < p_.n_bins) {
        sum_vz_[k] += v.z[i];
        sum_r_[k] += rr;
        sum_r2_[k] += rr2;
        ++count_[k];
      }
    }
  }
  above_ = std::move(above);
  times_.push_back(time);
  volume_.push_back(first ? 0.0 : volume_.back() + vol_ * double(net));
  ++profile_samples_;
}

std::vector<double> ExitFlux::interval_flux() const {
  std::vector<double> q;
  for (std::size_t k = 0; k + 1 < times_.size(); ++k)
    q.push_back((volume_[k + 1] - volume_[k]) / (times_[k + 1] - times_[k]));
  return q;
}

double ExitFlux::mean_flux(double t_a, double t_b) const {
  const auto a = std::lower_bound(times_.begin(), times_.end(), t_a);
  auto b = std::upper_bound(times_.begin(), times_.end(), t_b);
  if (a == times_.end() || b == times_.begin()) return 0;
  --b;
  if (b <= a) return 0;
  const auto ia = a - times_.begin(), ib = b - times_.begin();
  return (volume_[ib] - volume_[ia]) / (times_[ib] - times_[ia]);
}

double ExitFlux::bin_mean_vz(int k) const { return count_[k] ? sum_vz_[k] / double(count_[k]) : 0.0; }
double ExitFlux::bin_mean_r(int k) const { return count_[k] ? sum_r_[k] / double(count_[k]) : 0.0; }
double ExitFlux::bin_mean_r2(int k) const { return count_[k] ? sum_r2_[k] / double(count_[k]) : 0.0; }

}  // namespace jetsph::analysis
