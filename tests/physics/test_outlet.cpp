/// @file test_outlet.cpp
/// The outflow layer of the open outlet (physics/outlet/outlet.hpp): fluid below z_min + layer moves
/// ballistically (a = b). cases/validation/inflow with the outlet plane raised into the tube
/// liquid, so that the layer holds liquid at t = 0: one force pass, then a step.
#include <gtest/gtest.h>

#include <cmath>

#include "physics_fixture.hpp"

namespace jetsph {
namespace {

constexpr double z_min = -3.0e-5;  // m: 2 dx below the exit plane
constexpr double layer = 4.5e-5;   // m: R_c, so the layer spans the tube's lowest 1 dx of liquid

struct Counts {
  int in_layer = 0, ballistic = 0, above = 0, forced_above = 0;
};

Counts count(integrator::Simulation& sim) {
  Counts c;
  auto& st = sim.store();
  const auto r = st.r(), a = st.a();
  const BodyAcceleration body = sim.body_acceleration();
  for (Index i = 0; i < st.n_local(); ++i) {
    if (st.kind()[i] != static_cast<std::int32_t>(Kind::fluid)) continue;
    Real bx, by, bz;
    body.at(true, r.z[i], bx, by, bz);
    const bool same = a.x[i] == bx && a.y[i] == by && a.z[i] == bz;
    if (r.z[i] < z_min + layer) {
      ++c.in_layer;
      c.ballistic += same;
    } else {
      ++c.above;
      c.forced_above += !same;
    }
  }
  return c;
}

TEST(Outlet, LayerMovesBallisticallyAndOnlyTheLayer) {
  for (const double l : {0.0, layer}) {
    auto sim = test::load_case("inflow", {"outlet.z_min=" + std::to_string(z_min), "outlet.layer=" + std::to_string(l)});
    test::forces_at_start(*sim);
    for (int pass = 0; pass < 2; ++pass) {  // at the start, and after a step (kicks, drift, forces)
      const Counts c = count(*sim);
      ASSERT_GT(c.above, 1000);
      EXPECT_GT(c.forced_above, c.above * 9 / 10) << "the liquid above the layer feels pressure and viscosity";
      if (l > 0) {
        EXPECT_GT(c.in_layer, 50);
        EXPECT_EQ(c.ballistic, c.in_layer) << "fluid in the layer: a = b";
      } else {
        EXPECT_LT(c.ballistic, c.in_layer / 10 + 1) << "no layer: the same particles feel the forces";
      }
      sim->step();
    }
  }
}

// With the continuity density the layer keeps its density (Outlet::adjust_density_rate): nothing
// there responds to pressure, so an integrated ρ would drift while the layer spreads.
TEST(Outlet, LayerKeepsItsContinuityDensity) {
  auto sim = test::load_case("inflow", {"outlet.z_min=" + std::to_string(z_min),
                                        "outlet.layer=" + std::to_string(layer), "fluid.density=\"continuity\""});
  test::forces_at_start(*sim);
  for (int step = 0; step < 3; ++step) sim->step();
  auto& st = sim->store();
  const auto r = st.r();
  int in_layer = 0, changing_above = 0;
  for (Index i = 0; i < st.n_local(); ++i) {
    if (st.kind()[i] != static_cast<std::int32_t>(Kind::fluid)) continue;
    if (r.z[i] < z_min + layer) {
      ++in_layer;
      EXPECT_EQ(st.drho()[i], 0) << "layer particle " << i;
    } else {
      changing_above += st.drho()[i] != 0;
    }
  }
  EXPECT_GT(in_layer, 50);
  EXPECT_GT(changing_above, 1000) << "the liquid above the layer integrates its density";
}

}  // namespace
}  // namespace jetsph
