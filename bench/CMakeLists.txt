file(GLOB _bench CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
list(FILTER _bench EXCLUDE REGEX "bench_main.cpp$")
if(_bench)
  add_executable(jetsph_bench ${_bench} ${CMAKE_CURRENT_SOURCE_DIR}/bench_main.cpp)
  target_link_libraries(jetsph_bench PRIVATE jetsph_core benchmark::benchmark)
  target_include_directories(jetsph_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(jetsph_bench PRIVATE JETSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Smoke test (label unit, seconds): the benchmarks build their fixtures from the real scenes
# (cases/jet/quick.toml), so a scene change that breaks `make bench` fails the suite. Speed is not
# checked here; benchmarks are measured, never timed in tests.
if(_bench AND JETSPH_BUILD_TESTS)
  add_test(NAME bench_smoke
           COMMAND jetsph_bench "--benchmark_filter=BM_density_sum/(jet|lattice)/simd" --benchmark_min_time=0.01)
  set_tests_properties(bench_smoke PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=1" TIMEOUT 300)
endif()
