/// @file fuzz_scene.cpp
/// libFuzzer target: the input is a scene's TOML text; it goes through what `jetsph check` does —
/// Scene::from_string, Simulation construction (every table, the geometry, the initial particles)
/// and Scene::finish. InputError is the expected outcome of bad input; any other exception, a
/// crash or a sanitizer report is a bug. The lattice is capped with the override
/// geometry.max_particles = 20000 so that an input cannot ask for a multi-gigabyte particle set
/// (that path is the ordinary InputError "more lattice sites than geometry.max_particles").
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <typeinfo>

#include <omp.h>

#include "core/error.hpp"
#include "integrator/simulation.hpp"
#include "scene/scene.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  omp_set_num_threads(1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    auto scene = jetsph::scene::Scene::from_string(text, "<fuzz>", {"geometry.max_particles=20000"});
    jetsph::integrator::Simulation sim(scene);
    scene.finish();
  } catch (const jetsph::InputError&) {
    // expected for bad input
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_scene: unexpected %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
