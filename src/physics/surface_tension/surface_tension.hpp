/// @file surface_tension.hpp
/// Continuum surface force (physics.md §4, E25): a^s_i = −σ κ^F_i n̂_i δ_i / ρ_i on the force set,
/// from the normals, delta function and curvature of the free_surface effect (which this table
/// switches on). Adds the E33 capillary time-step bound and the E4 sound-speed term. Table
/// [surface_tension].
#pragma once
#include "kernels/surface/surface.hpp"
#include "physics/effect.hpp"

namespace jetsph::physics {

class SurfaceTension final : public Effect {
 public:
  struct Params {
    double sigma = 0.072;      // surface tension coefficient [N m^-1]
    double F_min = 0.01;       // force set |g| h >= F_min (E21), as read by free_surface
    double kappa_max = 0;      // largest curvature for E4 [m^-1] (default 1/h)
  };
  explicit SurfaceTension(const Params& p) : p_(p) {}
  static std::unique_ptr<Effect> from_scene(scene::Scene& scene, const Model& model);

  std::string_view name() const override { return "surface_tension"; }
  /// E25 reads n̂, δ and κ^F of the free surface (which this table switches on).
  bool uses_fields(std::string_view owner) const override {
    return owner == name() || owner == "free_surface" || owner == "surface_geometry";
  }
  double dt_bound(const Model& m) const override;        // E33: 0.25 (ρ0 h³/(2πσ))^{1/2}
  double sound_speed_sq(const Model& m) const override;  // E4: σ κ_max/(ρ0 δ)
  void add_force(StepContext& ctx) override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

}  // namespace jetsph::physics
