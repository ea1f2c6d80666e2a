/// @file outlet.hpp
/// Open outlet and stray-particle removal (physics.md §7.3): at each neighbour-list rebuild, fluid
/// particles below z_min leave through the outlet, and any fluid or buffer particle farther than
/// `radius` from the axis or above z_max has escaped; their mass goes into the budget. Table [outlet].
#pragma once
#include <array>

#include "physics/effect.hpp"

namespace jetsph::physics {

class Outlet final : public Effect {
 public:
  struct Params {
    double z_min = 0;                     // [m] outlet plane (−L_jet)
    double z_max = 1e300;                 // [m] escaped above (top of the buffer)
    double radius = 1e300;                // [m] escaped beyond this distance from the axis
    std::array<double, 3> axis{0, 0, 0};  // a point of the (vertical) axis [m]
  };
  explicit Outlet(const Params& p) : p_(p) {}
  static std::unique_ptr<Effect> from_scene(scene::Scene& scene, const Model& model);

  std::string_view name() const override { return "outlet"; }
  void select_removals(StepContext& ctx, std::vector<char>& keep, MassBudget& budget) override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

}  // namespace jetsph::physics
