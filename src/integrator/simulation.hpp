/// @file simulation.hpp
/// The step driver: kick-drift-kick (E32) with the four-criterion time step (E33), assembled from
/// the effects the scene enables, in the per-step order of physics.md §8.
///
/// Construction reads and validates the whole scene (every table, the geometry) and builds the
/// initial particles, but writes nothing: `jetsph check` is construction alone.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/progress.hpp"
#include "core/timers.hpp"
#include "neighbours/neighbour_search.hpp"
#include "particles/particle_store.hpp"
#include "physics/effect.hpp"
#include "physics/model.hpp"

namespace jetsph::scene {
class Scene;
}
namespace jetsph::io {
class SnapshotWriter;
}

namespace jetsph::integrator {

struct RunParams {
  double end_time = 0;         // [s]
  double output_interval = 0;  // [s] between snapshots; 0 = only first and last
  long long max_steps = 0;     // 0 = unlimited
  double progress_interval = 5;  // wall seconds between progress lines when not a terminal
  double rho_bound = 0.5;        // stop when a fluid density leaves rho0 (1 ± rho_bound)
  kernels::Backend kernels = kernels::Backend::simd;  // pair loops: SIMD (default) or scalar reference
};

/// Diagnostics of the current state (progress, summaries, tests).
struct Diagnostics {
  long long n_fluid = 0, n_wall = 0, n_buffer = 0;
  double mass_fluid = 0;          // [kg]
  double kinetic_energy = 0;      // [J] fluid
  double max_speed = 0;           // [m s^-1] fluid
  double rho_min = 0, rho_max = 0;  // fluid [kg m^-3]
};

class Simulation {
 public:
  explicit Simulation(scene::Scene& scene);
  ~Simulation();
  /// Asks every table reader for its keys without building anything (for `jetsph keys` on a
  /// Scene::schema_only()).
  static void schema(scene::Scene& scene);

  /// Forces at t = 0 (steps 2–8 of §8 once), then steps until end_time or max_steps. Writes
  /// snapshots through `writer` if given.
  void run(io::SnapshotWriter* writer, Progress* progress);
  /// Computes a⁰ if not done yet; one KDK step of the current Δt.
  void step();
  /// Forces and densities at the current positions (steps 2–8 of §8).
  void compute_forces();

  double time() const { return time_; }
  long long steps() const { return step_; }
  double dt() const { return dt_; }
  /// The four criteria of E33 [s] (infinity where the effect is off) and their minimum.
  struct DtBounds {
    double acoustic, surface_tension, viscous, body;
    double min() const;
    const char* limiting() const;  // name of the smallest
  };
  DtBounds dt_bounds() const;
  /// E33 with the current velocities: dt_bounds().min().
  double stable_dt() const { return dt_bounds().min(); }
  Diagnostics diagnostics();

  particles::ParticleStore& store() { return store_; }
  neighbours::NeighbourSearch& search() { return *search_; }
  const physics::Model& model() const { return model_; }
  const RunParams& run_params() const { return run_; }
  const physics::MassBudget& mass_budget() const { return budget_; }
  const std::vector<std::unique_ptr<physics::Effect>>& effects() const { return effects_; }
  StageTimers& timers() { return timers_; }
  /// Multi-line description of the set-up (resolution, c_s, Δt bounds, effects, particles).
  std::string describe() const;

 private:
  physics::StepContext context();
  void rebuild_lists();
  void check_state() const;

  physics::Model model_;
  RunParams run_;
  neighbours::Box box_;
  std::vector<std::unique_ptr<physics::Effect>> effects_;
  particles::ParticleStore store_;
  std::unique_ptr<neighbours::NeighbourSearch> search_;
  physics::MassBudget budget_;
  StageTimers timers_;
  double time_ = 0, dt_ = 0;
  long long step_ = 0;
  bool forces_ready_ = false;
  bool walls_on_ = false;
  double body_max_ = 0;  // Σ of the effects' largest body accelerations [m s^-2]
};

}  // namespace jetsph::integrator
