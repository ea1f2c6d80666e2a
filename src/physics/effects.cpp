/// @file effects.cpp
/// The effect registry: one line per effect in effects.def.
#include "physics/effect.hpp"
#include "physics/gravity/gravity.hpp"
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
  if (name == "core" || name == "density") return true;  // always-on stages
  return scene.has_table(name);
}

}  // namespace jetsph::physics
