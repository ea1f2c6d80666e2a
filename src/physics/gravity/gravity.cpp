/// @file gravity.cpp
#include "physics/gravity/gravity.hpp"

#include <cmath>

#include "scene/scene.hpp"

namespace jetsph::physics {

std::unique_ptr<Effect> Gravity::from_scene(scene::Scene& scene, const Model&) {
  auto t = scene.table("gravity", "uniform gravity (E2)");
  Params p;
  p.g = t.get_vec3("g", p.g, "m s^-2", "gravitational acceleration");
  if (!t.present()) return nullptr;
  return std::make_unique<Gravity>(p);
}

double Gravity::max_body_acceleration() const {
  return std::sqrt(p_.g[0] * p_.g[0] + p_.g[1] * p_.g[1] + p_.g[2] * p_.g[2]);
}

void Gravity::add_body_acceleration(StepContext& ctx) {
  auto& s = ctx.store;
  const auto b = s.b();
  const auto* kind = s.kind();
  const Index n = s.n_local();
  const Real gx = Real(p_.g[0]), gy = Real(p_.g[1]), gz = Real(p_.g[2]);
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) {
    if (kind[i] != static_cast<std::int32_t>(Kind::fluid)) continue;
    b.x[i] += gx;
    b.y[i] += gy;
    b.z[i] += gz;
  }
}

}  // namespace jetsph::physics
