/// @file effects.cpp
/// The effect registry: one line per effect in effects.def.
#include "physics/effect.hpp"
#include "physics/free_surface/free_surface.hpp"
#include "physics/gravity/gravity.hpp"
#include "physics/inflow/inflow.hpp"
#include "physics/outlet/outlet.hpp"
#include "physics/shifting/shifting.hpp"
#include "physics/surface_tension/surface_tension.hpp"
#include "physics/vibration/vibration.hpp"
#include "physics/walls/walls.hpp"
#include "scene/scene.hpp"

namespace jetsph::physics {

std::vector<std::unique_ptr<Effect>> make_effects(scene::Scene& scene, const Model& model) {
  std::vector<std::unique_ptr<Effect>> effects;
#define EFFECT(table, Type) \
  if (auto e = Type::from_scene(scene, model)) effects.push_back(std::move(e));
#include "physics/effects.def"
#undef EFFECT
  return effects;
}

bool effect_enabled(const scene::Scene& scene, std::string_view name) {
  if (name == "core") return true;
  // The surface force reads the free-surface geometry, so it switches that effect on too.
  if (name == "free_surface") return scene.has_table("free_surface") || scene.has_table("surface_tension");
  return scene.has_table(name);
}

}  // namespace jetsph::physics
