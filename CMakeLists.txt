# jetsph — weakly compressible SPH mini-app for vibrated liquid-jet break-up.
cmake_minimum_required(VERSION 3.25)
project(jetsph VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# ---- options ---------------------------------------------------------------------------------
set(JETSPH_REAL "double" CACHE STRING "floating-point type of particle fields: double or float")
set_property(CACHE JETSPH_REAL PROPERTY STRINGS double float)
set(JETSPH_SIMD_ARCHS "native" CACHE STRING "SIMD architectures compiled into the kernels")
option(JETSPH_ENABLE_MPI "domain decomposition over MPI ranks" OFF)
option(JETSPH_BUILD_TESTS "build the GoogleTest suite" ON)
option(JETSPH_BUILD_BENCH "build the Google Benchmark programs" ON)
option(JETSPH_BUILD_FUZZ "libFuzzer target over scene parsing and validation (Clang; fuzz/README.md)" OFF)
if(NOT JETSPH_REAL MATCHES "^(double|float)$")
  message(FATAL_ERROR "JETSPH_REAL must be 'double' or 'float', got '${JETSPH_REAL}'")
endif()

# ---- dependencies (Debian 12 packages; tools/install_deps.sh installs them) ---------------------
macro(jetsph_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "jetsph needs ${pkg} (Debian package ${debian}). Run tools/install_deps.sh or 'make deps'.")
  endif()
endmacro()
jetsph_require(Eigen3 libeigen3-dev NO_MODULE)
jetsph_require(OpenMP "g++ (libgomp)")
jetsph_require(fmt libfmt-dev)
jetsph_require(toml11 libtoml11-dev)
jetsph_require(CLI11 libcli11-dev)
jetsph_require(xsimd libxsimd-dev)
# Parallel HDF5 (libhdf5-openmpi-dev). Its hdf5.h includes mpi.h, so MPI's headers are needed
# even when the decomposition is off (deps-notes.md).
set(HDF5_PREFER_PARALLEL ON)
jetsph_require(MPI "libopenmpi-dev openmpi-bin" COMPONENTS C CXX)
jetsph_require(HDF5 libhdf5-openmpi-dev COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "jetsph needs the parallel (Open MPI) HDF5 build: install libhdf5-openmpi-dev "
                      "and configure a fresh build directory (FindHDF5 caches its choice).")
endif()
# Debian's python3 for h5py/numpy/matplotlib; the pyenv python3 on PATH lacks them (deps-notes.md).
find_program(JETSPH_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT JETSPH_PYTHON)
  find_program(JETSPH_PYTHON NAMES python3 REQUIRED)
endif()

if(JETSPH_BUILD_TESTS)
  jetsph_require(GTest "libgtest-dev libgmock-dev")
endif()
if(JETSPH_BUILD_BENCH)
  jetsph_require(benchmark libbenchmark-dev)
endif()

find_package(Git QUIET)
set(JETSPH_GIT_HASH "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE JETSPH_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE _dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_dirty)
    string(APPEND JETSPH_GIT_HASH "-dirty")
  endif()
  if(NOT JETSPH_GIT_HASH)
    set(JETSPH_GIT_HASH "unknown")
  endif()
endif()
configure_file(src/core/build_info.hpp.in ${PROJECT_BINARY_DIR}/generated/jetsph/build_info.hpp @ONLY)

# ---- common flags ---------------------------------------------------------------------------------
add_library(jetsph_options INTERFACE)
target_compile_features(jetsph_options INTERFACE cxx_std_20)
target_compile_options(jetsph_options INTERFACE -Wall -Wextra -Wpedantic -Wno-unknown-pragmas)
if(JETSPH_SIMD_ARCHS STREQUAL "native")
  target_compile_options(jetsph_options INTERFACE -march=native)
endif()
if(JETSPH_REAL STREQUAL "float")
  target_compile_definitions(jetsph_options INTERFACE JETSPH_REAL_FLOAT=1)
endif()
target_include_directories(jetsph_options INTERFACE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}
                                                    ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(jetsph_options INTERFACE OpenMP::OpenMP_CXX fmt::fmt Eigen3::Eigen)

if(JETSPH_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "JETSPH_BUILD_FUZZ needs Clang (libFuzzer): use the 'fuzz' preset (clang, libclang-rt-14-dev)")
  endif()
  # Everything instrumented for coverage and checked by ASan + UBSan; the fuzz target links libFuzzer.
  target_compile_options(jetsph_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                                                  -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(jetsph_options INTERFACE -fsanitize=address,undefined)
endif()

# ---- kernels: pair loops on plain arrays (see only src/core) ----------------------------------------
file(GLOB_RECURSE JETSPH_KERNEL_SOURCES CONFIGURE_DEPENDS kernels/*.cpp)
add_library(jetsph_kernels STATIC ${JETSPH_KERNEL_SOURCES})
target_link_libraries(jetsph_kernels PUBLIC jetsph_options)

# ---- core library: particles, neighbours, physics, integrator, scene, io, analysis -------------------
file(GLOB_RECURSE JETSPH_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER JETSPH_CORE_SOURCES EXCLUDE REGEX "/src/app/")
add_library(jetsph_core STATIC ${JETSPH_CORE_SOURCES})
target_link_libraries(jetsph_core PUBLIC jetsph_kernels jetsph_options
                      PRIVATE toml11::toml11 HDF5::HDF5 MPI::MPI_C)
target_compile_definitions(jetsph_core PRIVATE JETSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(JETSPH_ENABLE_MPI)
  target_compile_definitions(jetsph_core PUBLIC JETSPH_WITH_MPI=1)
  target_link_libraries(jetsph_core PUBLIC MPI::MPI_CXX)
endif()

add_executable(jetsph src/app/main.cpp)
target_link_libraries(jetsph PRIVATE jetsph_core CLI11::CLI11)

# ---- tests and benchmarks ---------------------------------------------------------------------------
if(JETSPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(JETSPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(JETSPH_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
