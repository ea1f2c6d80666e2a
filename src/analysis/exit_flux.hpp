/// @file exit_flux.hpp
/// Volume flux and radial velocity profile through a horizontal plane z = z_plane (the nozzle
/// exit; physics.md §7.2 Q = π R² v_ref, §7.4 modulation ε, §9.5 validations 8–9).
///
/// Flux: between two calls of sample(), every fluid particle that crossed the plane downwards
/// (along the flow direction e_f = −e_z) adds its geometric volume dx³ (§2.1, §11: the lattice
/// volume, independent of the density), every upward crossing subtracts it; the flux of the
/// interval is that net volume over the elapsed time. Particles are followed by id, so the count
/// is exact however often one samples, as long as a particle does not both cross the plane and
/// leave the domain (outlet) between two calls: sample at least every (outlet distance)/|v|.
///
/// Profile: fluid particles in the slab |z − z_plane| < half_width and within r_max of the axis
/// are binned in r (bins of equal width r_max / n_bins); each bin accumulates Σ v_z, Σ r, Σ r² and the
/// count over all samples since the last clear_profile(), giving time-averaged means.
///
/// Knows nothing of the scene: it reads only r, v, kind and id of the store.
#pragma once
#include <array>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "particles/particle_store.hpp"

namespace jetsph::analysis {

class ExitFlux {
 public:
  struct Params {
    double half_width = 0;              // profile slab half-thickness [m] (0: dx/2 + ε, one layer)
    double r_max = 0;                   // outer radius of the profile bins and of counted crossings [m] (0: ∞ for crossings)
    int n_bins = 1;                     // radial bins of the profile
    std::array<double, 2> axis{0, 0};  // (x, y) of the vertical axis [m]
  };
  ExitFlux(double z_plane, double dx, const Params& params);

  /// Everything sample() carries between calls (checkpoint/restart): restore(state()) on a fresh
  /// ExitFlux of the same z_plane, dx and Params continues the count exactly.
  struct State {
    std::vector<std::pair<std::int64_t, bool>> above;  // id → above the plane, ascending id
    std::vector<double> times, volume;                 // [s], [m³]
    std::vector<double> sum_vz, sum_r, sum_r2;         // profile accumulators
    std::vector<long long> count;
    long long profile_samples = 0;
  };
  State state() const;
  void restore(const State& state);

  /// Counts the crossings since the previous call (none at the first call) and adds the slab's
  /// particles to the profile accumulators.
  void sample(particles::ParticleStore& store, double time);
  /// Restarts the time average of the profile (e.g. after the start-up transient).
  void clear_profile();

  double z_plane() const { return z_plane_; }
  double particle_volume() const { return vol_; }
  /// Sample times t_k (k = 0 … n−1) and the cumulative net volume V(t_k) that crossed since t_0 [m³].
  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& volume() const { return volume_; }
  /// Flux of interval k (t_k, t_{k+1}] [m³ s^-1], k = 0 … n−2.
  std::vector<double> interval_flux() const;
  /// Mean flux over [t_a, t_b] from the cumulative volume at the first samples ≥ t_a and ≤ t_b [m³ s^-1].
  double mean_flux(double t_a, double t_b) const;

  int n_bins() const { return p_.n_bins; }
  double bin_width() const { return p_.r_max / p_.n_bins; }
  long long bin_count(int k) const { return count_[k]; }
  /// Time-averaged v_z of bin k [m s^-1] (0 if empty) and the mean r of its particles [m].
  double bin_mean_vz(int k) const;
  double bin_mean_r(int k) const;
  /// Mean r² of the bin's particles [m²]: a profile linear in r² (a parabola) averages exactly with it.
  double bin_mean_r2(int k) const;
  long long profile_samples() const { return profile_samples_; }

 private:
  double z_plane_, vol_;
  Params p_;
  std::unordered_map<std::int64_t, bool> above_;  // id → above the plane at the previous sample
  std::vector<double> times_, volume_;
  std::vector<double> sum_vz_, sum_r_, sum_r2_;
  std::vector<long long> count_;
  long long profile_samples_ = 0;
};

}  // namespace jetsph::analysis
