/// @file bench_dambreak.cpp
/// BM_dambreak_step/threads:T: whole KDK steps of cases/dambreak/dambreak.toml (SPHERIC test 2
/// geometry, ~169k particles) on T OpenMP threads, so that jetsph can be compared with other SPH
/// codes on a common case. The scene is built once per benchmark run, one warm-up step is taken,
/// then each iteration is one step (fixed iteration count: the same steps in every repetition).
/// Counters:
///   particle-steps/s   Σ_steps (local particles) / wall
///   interactions/s     Σ_steps (listed pairs, padding excluded, of the current Verlet list) / wall:
///                      directed i–j pairs within R_c + skin that every neighbour pass walks
///   in_support         fraction of the listed pairs with r < R_c at the end (the pairs with a
///                      non-zero kernel; multiply interactions/s by it for a 2h-pair count)
///   particles, fluid, wall, pairs_per_particle, share_<stage> (StageTimers over the timed steps)
/// Run: bench/dambreak.sh (make bench-dambreak), which takes medians over repetitions.
#include <benchmark/benchmark.h>

#include <omp.h>

#include <memory>
#include <string>
#include <vector>

#include "integrator/simulation.hpp"
#include "scene/scene.hpp"

using namespace jetsph;

namespace {

std::string dambreak_scene() { return std::string(JETSPH_SOURCE_DIR) + "/cases/dambreak/dambreak.toml"; }

/// Listed pairs with |r_ij| < R_c (the rest lie in the skin).
double in_support_fraction(integrator::Simulation& sim) {
  const auto list = sim.search().list();
  const auto r = sim.store().r();
  const Index dummy = sim.store().dummy();
  const double rc2 = sim.model().support * sim.model().support;
  long long listed = 0, inside = 0;
#pragma omp parallel for schedule(static) reduction(+ : listed, inside)
  for (Index i = 0; i < list.n_rows; ++i)
    for (Index q = list.offsets[i]; q < list.offsets[i + 1]; ++q) {
      const Index j = list.neighbour(i, q);
      if (j == dummy) continue;
      const double dx = double(r.x[i]) - r.x[j], dy = double(r.y[i]) - r.y[j], dz = double(r.z[i]) - r.z[j];
      ++listed;
      inside += dx * dx + dy * dy + dz * dz < rc2;
    }
  return listed > 0 ? double(inside) / double(listed) : 0.0;
}

void BM_dambreak_step(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  scene::Scene scene = scene::Scene::from_file(dambreak_scene());
  integrator::Simulation sim(scene);
  scene.finish();
  sim.step();  // warm: the a⁰ force pass, the first lists, the record buffers
  const auto before = sim.timers().entries();
  double particle_steps = 0, pairs = 0;
  for (auto _ : state) {
    sim.step();
    particle_steps += double(sim.store().n_local());
    pairs += double(sim.search().stats().pairs);  // the list this step's passes walked
  }
  using C = benchmark::Counter;
  state.counters["particle-steps/s"] = C(particle_steps, C::kIsRate);
  state.counters["interactions/s"] = C(pairs, C::kIsRate);
  state.counters["particles"] = double(sim.store().n_local());
  const auto d = sim.diagnostics();
  state.counters["fluid"] = double(d.n_fluid);
  state.counters["wall"] = double(d.n_wall);
  state.counters["pairs_per_particle"] = sim.search().stats().mean_neighbours;
  state.counters["in_support"] = in_support_fraction(sim);
  state.counters["rebuilds"] = double(sim.search().stats().builds);
  const auto& after = sim.timers().entries();
  double total = 0;
  std::vector<double> sec(after.size());
  for (std::size_t k = 0; k < after.size(); ++k) {
    sec[k] = after[k].seconds - (k < before.size() ? before[k].seconds : 0.0);
    total += sec[k];
  }
  for (std::size_t k = 0; k < after.size(); ++k)
    if (total > 0 && sec[k] > 0) state.counters["share_" + after[k].name] = sec[k] / total;
  omp_set_num_threads(saved);
}

const bool registered = [] {
  benchmark::RegisterBenchmark("BM_dambreak_step", BM_dambreak_step)
      ->ArgName("threads")
      ->Arg(1)
      ->Arg(2)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Iterations(20);
  return true;
}();

}  // namespace
