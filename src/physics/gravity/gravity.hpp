/// @file gravity.hpp
/// Uniform gravity g (physics.md §0, E2) on fluid particles. Table [gravity].
#pragma once
#include <array>

#include "physics/effect.hpp"

namespace jetsph::physics {

class Gravity final : public Effect {
 public:
  struct Params {
    std::array<double, 3> g{0.0, 0.0, -9.81};  // [m s^-2]
  };
  explicit Gravity(const Params& p) : p_(p) {}
  static std::unique_ptr<Effect> from_scene(scene::Scene& scene, const Model& model);

  std::string_view name() const override { return "gravity"; }
  double max_body_acceleration() const override;
  void add_body_acceleration(BodyAcceleration& b, double t) const override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

}  // namespace jetsph::physics
