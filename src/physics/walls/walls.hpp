/// @file walls.hpp
/// Generalized wall boundary condition (physics.md §6, Adami, Hu & Adams 2012): wall particles
/// (3 layers of fixed dummies) take pressure extrapolated from the fluid with the body-force term
/// (E28), density by the inverse EOS (E29) and a mirrored velocity for the no-slip viscous term
/// (E30). Buffer particles get p and ρ the same way but keep their prescribed velocity. Table [walls].
#pragma once
#include "physics/effect.hpp"

namespace jetsph::physics {

class Walls final : public Effect {
 public:
  struct Params {
    bool no_slip = true;  // E30 mirrored velocity; false = free slip (u_w = v_f, no wall shear)
  };
  explicit Walls(const Params& p) : p_(p) {}
  static std::unique_ptr<Effect> from_scene(scene::Scene& scene, const Model& model);

  std::string_view name() const override { return "walls"; }
  void boundary(StepContext& ctx) override;

 private:
  Params p_;
};

}  // namespace jetsph::physics
