/// @file bench_stages.cpp
/// BM_<stage>/ref: the scalar reference pair loops on the lattice fixture. Reports listed pairs/s,
/// ns per pair, GFLOP/s and GB/s from each stage's counted flops_per_pair and bytes_per_pair, and
/// the arithmetic intensity. SIMD versions (issue "Speed") register BM_<stage>/simd beside them.
#include <benchmark/benchmark.h>

#include "bench/fixtures.hpp"
#include "kernels/density/density_sum.hpp"
#include "kernels/momentum/momentum.hpp"

using namespace jetsph;

namespace {

bench::LatticeBlock& fixture() {
  static bench::LatticeBlock block(48);
  return block;
}

template <class Stage>
void report(benchmark::State& state, long long pairs) {
  const double n = double(pairs) * double(state.iterations());
  state.counters["pairs/s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["ns/pair"] = benchmark::Counter(n * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["GFLOP/s"] = benchmark::Counter(n * Stage::flops_per_pair * 1e-9, benchmark::Counter::kIsRate);
  state.counters["GB/s"] = benchmark::Counter(n * Stage::bytes_per_pair * 1e-9, benchmark::Counter::kIsRate);
  state.counters["AI"] = Stage::flops_per_pair / Stage::bytes_per_pair;
}

void BM_density_sum_ref(benchmark::State& state) {
  auto& f = fixture();
  auto& s = f.store;
  const auto r = s.r();
  const auto list = f.search->list();
  for (auto _ : state) {
    kernels::density_sum_ref({r.x, r.y, r.z, s.kind()}, {s.wsum()}, list, {kernels::KernelKind::cubic_spike, f.h});
    benchmark::ClobberMemory();
  }
  report<kernels::DensitySumStage>(state, f.search->stats().padded);
}

void BM_momentum_ref(benchmark::State& state) {
  auto& f = fixture();
  auto& s = f.store;
  const auto r = s.r(), v = s.v(), a = s.a();
  const auto list = f.search->list();
  for (auto _ : state) {
    kernels::momentum_ref({r.x, r.y, r.z, v.x, v.y, v.z, v.x, v.y, v.z, s.m(), s.rho(), s.p(), s.kind()},
                          {a.x, a.y, a.z}, list, {kernels::KernelKind::cubic_spike, f.h, f.mu});
    benchmark::ClobberMemory();
  }
  report<kernels::MomentumStage>(state, f.search->stats().padded);
}

void BM_neighbour_rebuild(benchmark::State& state) {
  auto& f = fixture();
  for (auto _ : state) f.search->rebuild(f.store);
  state.counters["particles/s"] =
      benchmark::Counter(double(f.store.n_local()) * double(state.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_density_sum_ref)->Name("BM_density_sum/ref")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_momentum_ref)->Name("BM_momentum/ref")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_neighbour_rebuild)->Name("BM_neighbours/rebuild")->Unit(benchmark::kMillisecond)->UseRealTime();
