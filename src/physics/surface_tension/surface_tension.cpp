/// @file surface_tension.cpp
#include "physics/surface_tension/surface_tension.hpp"

#include <cmath>
#include <numbers>

#include "scene/scene.hpp"

namespace jetsph::physics {

using scene::Range;

std::unique_ptr<Effect> SurfaceTension::from_scene(scene::Scene& scene, const Model& model) {
  auto t = scene.table("surface_tension", "continuum surface force (E25); switches free_surface on");
  if (!t.present() && !scene.documenting()) return nullptr;
  Params p;
  p.sigma = t.require_real("sigma", "N m^-1", Range::positive(), "surface tension coefficient");
  p.kappa_max = t.get_real("kappa_max", 0.0, "m^-1", Range::non_negative(),
                           "largest curvature for the E4 sound-speed term (0: 1/h)");
  // The force set F is a free-surface quantity: same key, same default as free_surface reads.
  p.F_min = scene.table("free_surface").get_real("force_set", 0.01, "-", Range::non_negative(),
                                                 "|g| h above which a particle is in the force set F (E21)");
  if (!t.present()) return nullptr;
  if (p.kappa_max == 0 && model.h > 0) p.kappa_max = 1.0 / model.h;
  return std::make_unique<SurfaceTension>(p);
}

double SurfaceTension::dt_bound(const Model& m) const {
  return m.cfl_surface * std::sqrt(m.eos.rho0 * m.h * m.h * m.h / (2 * std::numbers::pi * p_.sigma));
}

double SurfaceTension::sound_speed_sq(const Model& m) const {
  return p_.sigma * p_.kappa_max / (m.eos.rho0 * m.delta);
}

void SurfaceTension::add_force(StepContext& ctx) {
  ScopedTimer timer(ctx.timers, ctx.timers.id(kernels::SurfaceForceStage::name));
  auto& s = ctx.store;
  const auto g = s.grad_c(), n = s.n_hat(), as = s.a_s(), a = s.a();
  const std::int32_t* kind = s.kind();
  kernels::surface_force({s.rho(), kind, g.x, g.y, g.z, s.delta(), n.x, n.y, n.z, s.kappa_f()},
                         {as.x, as.y, as.z}, ctx.search.list(), {ctx.model.h, p_.sigma, p_.F_min}, ctx.model.kernels);
  const Index nl = s.n_local();
#pragma omp parallel for schedule(static)
  for (Index i = 0; i < nl; ++i) {
    a.x[i] += as.x[i];  // E26: + F^s_i/m_i
    a.y[i] += as.y[i];
    a.z[i] += as.z[i];
  }
}

}  // namespace jetsph::physics
