/// @file bench_main.cpp
/// Google Benchmark main with the build context (git hash, precision, SIMD flags, threads).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <string>

#include "core/real.hpp"
#include "kernels/common/simd.hpp"
#include "jetsph/build_info.hpp"

int main(int argc, char** argv) {
  benchmark::AddCustomContext("jetsph_git", jetsph::build::git_hash);
  benchmark::AddCustomContext("jetsph_real", jetsph::real_name);
  benchmark::AddCustomContext("jetsph_simd_archs", jetsph::build::simd_archs);
  std::string archs;
  for (auto a : jetsph::kernels::available_archs()) archs += std::string(archs.empty() ? "" : ",") + std::string(jetsph::kernels::arch_name(a));
  benchmark::AddCustomContext("jetsph_simd_available", archs);
  benchmark::AddCustomContext("jetsph_simd_best", std::string(jetsph::kernels::arch_name(jetsph::kernels::best_arch())));
  benchmark::AddCustomContext("omp_threads", std::to_string(omp_get_max_threads()));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
