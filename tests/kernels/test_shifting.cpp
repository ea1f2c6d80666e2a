/// @file test_shifting.cpp
/// Particle shifting stage (kernels/shifting, δ+-SPH of Sun et al. 2017; not in physics.md):
/// on a randomly perturbed periodic lattice with a constructed close pair, repeated shifts break
/// the pair and narrow the nearest-neighbour distance distribution; at a flat free surface the
/// projected shift has no normal component (the unprojected one points outwards).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/shifting/shifting.hpp"
#include "kernels/surface/surface.hpp"
#include "tests/kernels/pair_fixture.hpp"

namespace jetsph {
namespace {

using kernels::ShiftingStage;
using test::LatticeBody;

constexpr int kSide = 8;  // periodic box of kSide³ particles, dx = h = 1

double wrap(double x) { return x - kSide * std::floor(x / kSide); }

/// Locals + periodic images within the support (+ skin) of the box faces, as a LatticeBody whose
/// rows are the locals only.
struct PeriodicBody {
  LatticeBody body;
  test::BruteList list;
};

PeriodicBody periodic_images(const std::vector<double>& x, const std::vector<double>& y,
                             const std::vector<double>& z) {
  const Index n = Index(x.size());
  const double margin = 3.4;
  LatticeBody b;
  for (Index i = 0; i < n; ++i) b.add(x[i], y[i], z[i]);
  for (int sx = -1; sx <= 1; ++sx)
    for (int sy = -1; sy <= 1; ++sy)
      for (int sz = -1; sz <= 1; ++sz) {
        if (sx == 0 && sy == 0 && sz == 0) continue;
        for (Index i = 0; i < n; ++i) {
          const double px = x[i] + sx * kSide, py = y[i] + sy * kSide, pz = z[i] + sz * kSide;
          if (px > -margin && px < kSide + margin && py > -margin && py < kSide + margin &&
              pz > -margin && pz < kSide + margin)
            b.add(px, py, pz);
        }
      }
  b.finish();
  PeriodicBody out{b, {}};
  out.list = test::BruteList(1, b.n + 1);
  std::vector<Index> row;
  for (Index i = 0; i < n; ++i) {
    row.clear();
    for (Index j = 0; j < b.n; ++j) {
      const double dx = double(b.x[i]) - b.x[j], dy = double(b.y[i]) - b.y[j], dz = double(b.z[i]) - b.z[j];
      if (j != i && dx * dx + dy * dy + dz * dz < 3.4 * 3.4) row.push_back(j);
    }
    out.list.add_row(row);
  }
  return out;
}

/// Nearest-neighbour distance of each particle (minimum image).
std::vector<double> nn_distances(const std::vector<double>& x, const std::vector<double>& y,
                                 const std::vector<double>& z) {
  std::vector<double> d(x.size(), 1e9);
  auto mi = [](double a) { return a - kSide * std::round(a / kSide); };
  for (std::size_t i = 0; i < x.size(); ++i)
    for (std::size_t j = 0; j < x.size(); ++j) {
      if (i == j) continue;
      const double dx = mi(x[i] - x[j]), dy = mi(y[i] - y[j]), dz = mi(z[i] - z[j]);
      d[i] = std::min(d[i], std::sqrt(dx * dx + dy * dy + dz * dz));
    }
  return d;
}

double stddev(const std::vector<double>& v) {
  double m = 0, s = 0;
  for (double a : v) m += a;
  m /= double(v.size());
  for (double a : v) s += (a - m) * (a - m);
  return std::sqrt(s / double(v.size()));
}

ShiftingStage::Params params(const LatticeBody& b) {
  ShiftingStage::Params p;
  p.h = b.h, p.dx = b.dx, p.rho0 = b.rho0;
  p.prefactor = 2 * kernels::support_in_h * 1.0;  // C = 1, U = 1; Δt = 0.05 below: U Δt = 0.05 dx
  return p;
}

TEST(Shifting, BreaksClosePairAndRegularisesPerturbedPeriodicLattice) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.15, 0.15);
  std::vector<double> x, y, z;
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      for (int k = 0; k < kSide; ++k) {
        x.push_back(i + 0.5 + jitter(rng));
        y.push_back(j + 0.5 + jitter(rng));
        z.push_back(k + 0.5 + jitter(rng));
      }
  // A close pair: particle 1 moved next to particle 0 (0.05 dx apart), leaving a hole.
  x[1] = x[0] + 0.03, y[1] = y[0] + 0.03, z[1] = z[0] + 0.02;
  auto pair = [&] {
    return std::sqrt((x[1] - x[0]) * (x[1] - x[0]) + (y[1] - y[0]) * (y[1] - y[0]) + (z[1] - z[0]) * (z[1] - z[0]));
  };
  const auto nn0 = nn_distances(x, y, z);
  const double spread0 = stddev(nn0), min0 = *std::min_element(nn0.begin(), nn0.end());
  ASSERT_LT(pair(), 0.05);
  const double dt = 0.05, dmax = 0.1;  // per step: U Δt = 0.05 dx, |δr| <= 0.1 dx (the effect's bound)
  for (int step = 0; step < 40; ++step) {
    auto pb = periodic_images(x, y, z);
    const std::size_t na = pb.body.x.size();
    std::vector<Real> ux(na, 0), uy(na, 0), uz(na, 0);
    kernels::shifting_velocity_ref({pb.body.x.data(), pb.body.y.data(), pb.body.z.data(), pb.body.m.data(),
                                    pb.body.kind.data()},
                                   {ux.data(), uy.data(), uz.data()}, pb.list.view(), params(pb.body));
    for (std::size_t i = 0; i < x.size(); ++i) {
      double d[3] = {dt * ux[i], dt * uy[i], dt * uz[i]};
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      const double f = len > dmax ? dmax / len : 1.0;
      x[i] = wrap(x[i] + f * d[0]), y[i] = wrap(y[i] + f * d[1]), z[i] = wrap(z[i] + f * d[2]);
    }
  }
  const auto nn1 = nn_distances(x, y, z);
  const double spread1 = stddev(nn1), min1 = *std::min_element(nn1.begin(), nn1.end());
  RecordProperty("nn_spread_before", std::to_string(spread0));
  RecordProperty("nn_spread_after", std::to_string(spread1));
  EXPECT_GT(pair(), 0.6) << "the close pair is not broken";
  EXPECT_GT(min1, 0.6) << "closest pair after shifting (before: " << min0 << ")";
  EXPECT_LT(spread1, 0.5 * spread0) << "nn spread before " << spread0 << ", after " << spread1;
}

TEST(Shifting, FlatFreeSurfaceHasNoNormalShift) {
  // Planar slab with its free surface at z = 0 (E19 flags the top layers), x and y jittered so
  // that the shift has tangential parts; the surface stays exactly flat.
  LatticeBody b = test::planar_slab(8, 10);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  for (Index i = 0; i < b.n; ++i) b.x[i] += Real(jitter(rng)), b.y[i] += Real(jitter(rng));
  const auto bl = test::brute_force_list(b, 3.4);
  const auto list = bl.view();
  const std::size_t na = b.x.size();
  std::vector<Real> c(na, 1), lxx(na, 1), lxy(na, 0), lxz(na, 0), lyy(na, 1), lyz(na, 0), lzz(na, 1), det(na, 1);
  std::vector<std::int32_t> surf(na, 0);
  std::vector<Real> gx(na, 0), gy(na, 0), gz(na, 0), delta(na, 0), nx(na, 0), ny(na, 0), nz(na, 0), d(na, 0);
  std::vector<Index> nearest(na, -1);
  kernels::ColourMatrixStage::Params pa;
  pa.h = b.h, pa.rho0 = b.rho0, pa.dx = b.dx;
  kernels::colour_matrix_ref({b.x.data(), b.y.data(), b.z.data(), b.m.data(), b.kind.data()},
                             {c.data(), lxx.data(), lxy.data(), lxz.data(), lyy.data(), lyz.data(), lzz.data(),
                              surf.data(), det.data()},
                             list, pa);
  kernels::ColourGradientStage::Params pg;
  pg.h = b.h, pg.rho0 = b.rho0, pg.dx = b.dx;
  kernels::colour_gradient_ref({b.x.data(), b.y.data(), b.z.data(), b.m.data(), b.kind.data(), c.data(), lxx.data(),
                                lxy.data(), lxz.data(), lyy.data(), lyz.data(), lzz.data(), surf.data()},
                               {gx.data(), gy.data(), gz.data(), delta.data(), nx.data(), ny.data(), nz.data(),
                                d.data(), nearest.data()},
                               list, pg);
  const auto p = params(b);
  std::vector<Real> ux(na), uy(na), uz(na), fx(na), fy(na), fz(na);
  kernels::ShiftingStage::In in{b.x.data(), b.y.data(), b.z.data(), b.m.data(), b.kind.data()};
  kernels::shifting_velocity_ref(in, {fx.data(), fy.data(), fz.data()}, list, p);  // no projection
  in.colour = c.data(), in.surf = surf.data(), in.n_hat_x = nx.data(), in.n_hat_y = ny.data(),
  in.n_hat_z = nz.data(), in.nearest = nearest.data();
  kernels::shifting_velocity_ref(in, {ux.data(), uy.data(), uz.data()}, list, p);
  int top = 0, flagged = 0;
  double free_out = 0, proj_normal = 0, proj_tangent = 0;
  for (Index i = 0; i < b.n; ++i) {
    if (std::abs(b.x[i]) > 2.5 || std::abs(b.y[i]) > 2.5) continue;  // away from the slab's sides
    if (b.z[i] == 0) {
      ++top;
      flagged += surf[i] != 0;
      free_out += fz[i];  // unprojected: outward (+z) push of the missing half-support
      proj_normal = std::max(proj_normal, std::abs(double(uz[i])));
      proj_tangent = std::max(proj_tangent, std::hypot(double(ux[i]), double(uy[i])));
    }
  }
  ASSERT_GT(top, 0);
  EXPECT_EQ(flagged, top) << "E19 flags the top layer";
  EXPECT_GT(free_out / top, 0.5) << "without the projection the surface particles are pushed out";
  EXPECT_GT(proj_tangent, 1e-3) << "the tangential shift is kept";
  // n̂ of a jittered flat surface tilts by |n_x,y| ~ 1e-2: the normal shift drops by > 20x.
  EXPECT_LT(proj_normal, 0.05 * free_out / top) << "normal shift " << proj_normal;
}

TEST(Shifting, ExactLatticeSlabSurfaceShiftIsExactlyTangential) {
  LatticeBody b = test::planar_slab(6, 8);
  const auto bl = test::brute_force_list(b, 3.4);
  const std::size_t na = b.x.size();
  std::vector<Real> c(na, 1), nz(na, 0), nx(na, 0), ny(na, 0), ux(na), uy(na), uz(na);
  std::vector<std::int32_t> surf(na, 0);
  std::vector<Index> nearest(na, -1);
  for (Index i = 0; i < b.n; ++i)
    if (b.z[i] >= -1) surf[i] = 1, c[i] = 0.6, nz[i] = 1;  // the exact outward normal e_z
  kernels::ShiftingStage::In in{b.x.data(), b.y.data(), b.z.data(), b.m.data(), b.kind.data(),
                                c.data(), surf.data(), nx.data(), ny.data(), nz.data(), nearest.data()};
  kernels::shifting_velocity_ref(in, {ux.data(), uy.data(), uz.data()}, bl.view(), params(b));
  for (Index i = 0; i < b.n; ++i)
    if (surf[i]) {
      EXPECT_EQ(uz[i], 0) << "particle " << i;
    }
}

TEST(Shifting, WallGapLeavesWallAdjacentFluidInPlace) {
  // Slab under 3 wall layers, x and y jittered: without wall_gap the fluid next to the wall is
  // shifted, with wall_gap = 1.5 dx the first fluid layer (1 dx from the wall) is not.
  LatticeBody b = test::planar_slab(6, 8, 3);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  for (Index i = 0; i < b.n; ++i)
    if (b.kind[i] == static_cast<std::int32_t>(Kind::fluid)) b.x[i] += Real(jitter(rng)), b.y[i] += Real(jitter(rng));
  const auto bl = test::brute_force_list(b, 3.4);
  const std::size_t na = b.x.size();
  std::vector<Real> ux(na), uy(na), uz(na);
  auto p = params(b);
  const kernels::ShiftingStage::In in{b.x.data(), b.y.data(), b.z.data(), b.m.data(), b.kind.data()};
  double free = 0, gapped = 0, below = 0;
  kernels::shifting_velocity_ref(in, {ux.data(), uy.data(), uz.data()}, bl.view(), p);
  for (Index i = 0; i < b.n; ++i)
    if (b.kind[i] == 0 && b.z[i] == 0) free = std::max(free, std::hypot(double(ux[i]), double(uy[i]), double(uz[i])));
  p.wall_gap = 1.5;
  kernels::shifting_velocity_ref(in, {ux.data(), uy.data(), uz.data()}, bl.view(), p);
  for (Index i = 0; i < b.n; ++i) {
    const double u = std::hypot(double(ux[i]), double(uy[i]), double(uz[i]));
    if (b.kind[i] == 0 && b.z[i] == 0) gapped = std::max(gapped, u);
    if (b.kind[i] == 0 && b.z[i] == -2) below = std::max(below, u);
  }
  EXPECT_GT(free, 1e-3);
  EXPECT_EQ(gapped, 0);
  EXPECT_GT(below, 1e-3) << "fluid 2 dx below the wall is still shifted";
}

}  // namespace
}  // namespace jetsph
