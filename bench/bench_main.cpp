/// @file bench_main.cpp
/// Google Benchmark main with the build context (git hash, precision, SIMD flags, threads).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>

#include "core/real.hpp"
#include "jetsph/build_info.hpp"

int main(int argc, char** argv) {
  benchmark::AddCustomContext("jetsph_git", jetsph::build::git_hash);
  benchmark::AddCustomContext("jetsph_real", jetsph::real_name);
  benchmark::AddCustomContext("jetsph_simd_archs", jetsph::build::simd_archs);
  benchmark::AddCustomContext("omp_threads", std::to_string(omp_get_max_threads()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
