/// @file walls.cpp
/// Pass D of physics.md §8: E28 (kernel wall_extrapolation), then E29 and E30 per particle.
#include "physics/walls/walls.hpp"

#include <algorithm>

#include "kernels/walls/wall_extrapolation.hpp"
#include "scene/scene.hpp"

namespace jetsph::physics {

std::unique_ptr<Effect> Walls::from_scene(scene::Scene& scene, const Model&) {
  auto t = scene.table("walls", "generalized wall boundary condition (§6)");
  Params p;
  p.no_slip = t.get_bool("no_slip", p.no_slip, "mirror the wall velocity for a no-slip viscous term (E30)");
  if (!t.present()) return nullptr;
  return std::make_unique<Walls>(p);
}

void Walls::boundary(StepContext& ctx) {
  auto& s = ctx.store;
  const auto r = s.r(), v = s.v(), vw = s.v_wall();
  Real* rho = s.rho();
  Real* p = s.p();
  const std::int32_t* kind = s.kind();
  {
    ScopedTimer timer(ctx.timers, ctx.timers.id(kernels::WallExtrapolationStage::name));
    kernels::wall_extrapolation({r.x, r.y, r.z, v.x, v.y, v.z, rho, p, kind}, {p, vw.x, vw.y, vw.z, nullptr},
                                ctx.search.list(), {ctx.model.kernel, ctx.model.h, ctx.body}, ctx.model.kernels);
  }
  const TaitEos& eos = ctx.model.eos;
  const double p_min = -0.999 * eos.B();  // E29 clamp
  const Index n = s.n_local();
  const bool no_slip = p_.no_slip;
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < n; ++i) {
    const auto k = static_cast<Kind>(kind[i]);
    if (k != Kind::fluid) {
      p[i] = Real(std::max(double(p[i]), p_min));
      rho[i] = Real(eos.density(p[i]));  // E29
    }
    if (k == Kind::wall) {
      // E30: û_w = 2 v_w − ṽ_w (walls are fixed: v_w = 0). Free slip keeps the extrapolated ṽ_w,
      // which makes the wall shear vanish to first order.
      if (no_slip) {
        vw.x[i] = Real(2) * v.x[i] - vw.x[i];
        vw.y[i] = Real(2) * v.y[i] - vw.y[i];
        vw.z[i] = Real(2) * v.z[i] - vw.z[i];
      }
    } else {
      vw.x[i] = v.x[i];  // fluid unchanged; buffer: prescribed velocity, no mirroring (§6)
      vw.y[i] = v.y[i];
      vw.z[i] = v.z[i];
    }
  }
  ctx.search.refresh_ghosts(s, particles::Field::rho);
  ctx.search.refresh_ghosts(s, particles::Field::p);
  ctx.search.refresh_ghosts(s, particles::Field::v_wall);
}

}  // namespace jetsph::physics
