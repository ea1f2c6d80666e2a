/// @file test_smoothing_kernel.cpp
/// Smoothing kernels of physics.md §2 (E6–E9): normalisation, derivative, support, the cubic spike's
/// values at 0, lattice sums and neighbour count (§2.1), and the lattice correction matrix (E18).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "kernels/common/smoothing_kernel.hpp"

namespace jk = jetsph::kernels;
using jk::KernelKind;

namespace {

constexpr std::array<KernelKind, 3> all_kinds{KernelKind::cubic_spike, KernelKind::quintic,
                                              KernelKind::wendland_c2};

std::string kind_label(const testing::TestParamInfo<KernelKind>& info) {
  return std::string(jk::kernel_name(info.param));
}

/// Composite Simpson of g over [lo, hi] with n (even) intervals.
template <class G>
double simpson(G&& g, double lo, double hi, int n) {
  const double dx = (hi - lo) / n;
  double s = g(lo) + g(hi);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * g(lo + i * dx);
  return s * dx / 3.0;
}

class KernelTest : public testing::TestWithParam<KernelKind> {};

}  // namespace

// 4 pi ∫_0^{3h} W r^2 dr = 1. Simpson on [0,1], [1,2], [2,3] (the quintic's kinks) is exact for
// cubics and has error O(dx^4) on the degree <= 7 pieces: 2e4 intervals give far below 1e-10.
TEST_P(KernelTest, Normalisation) {
  const KernelKind kind = GetParam();
  for (double h : {1.0, 1e-5, 3.7}) {
    const auto g = [&](double r) { return 4.0 * std::numbers::pi * r * r * jk::kernel_w(kind, r, h); };
    double integral = 0.0;
    for (int piece = 0; piece < 3; ++piece) integral += simpson(g, piece * h, (piece + 1) * h, 20000);
    EXPECT_NEAR(integral, 1.0, 1e-10) << "h = " << h;
  }
}

// W'(r) against the central difference (W(r+e) - W(r-e))/(2e), relative 1e-7, away from the kinks
// (q = 1, 2 for the quintic) and from q = 3, where W' -> 0 faster than the O(e^2) error
// (quintic: relative error 2 e^2 / (3 - q)^2, 2e-8 at q = 2.9).
TEST_P(KernelTest, DerivativeMatchesFiniteDifference) {
  const KernelKind kind = GetParam();
  for (double h : {1.0, 2e-5}) {
    const double e = 1e-5 * h;
    for (int i = 1; i < 300; ++i) {
      const double q = 0.01 * i;
      if (std::abs(q - 1.0) < 0.02 || std::abs(q - 2.0) < 0.02 || q > 2.9) continue;
      const double r = q * h;
      const double fd = (jk::kernel_w(kind, r + e, h) - jk::kernel_w(kind, r - e, h)) / (2.0 * e);
      const double dw = jk::kernel_dw(kind, r, h);
      EXPECT_LE(std::abs(dw - fd), 1e-7 * std::abs(dw)) << "q = " << q << " h = " << h;
    }
  }
}

TEST_P(KernelTest, CompactSupport) {
  const KernelKind kind = GetParam();
  // h a power of two: r/h = 3 exactly, so W and W' vanish exactly at the support radius.
  for (double h : {1.0, 0.5, 0x1p-17}) {
    EXPECT_EQ(jk::kernel_w(kind, 3.0 * h, h), 0.0);
    EXPECT_EQ(jk::kernel_dw(kind, 3.0 * h, h), 0.0);
  }
  // Other h: 3h * (1/h) may round to 3 - 4e-16; W(3h) is then below 1e-40 W(0) h^3-scaled.
  for (double h : {1e-5, 3.7}) {
    const double w0 = std::abs(jk::kernel_w(kind, 0.0, h)), dw_scale = w0 / h;
    EXPECT_LE(std::abs(jk::kernel_w(kind, 3.0 * h, h)), 1e-40 * w0);
    EXPECT_LE(std::abs(jk::kernel_dw(kind, 3.0 * h, h)), 1e-28 * dw_scale);
  }
  for (double h : {1.0, 1e-5}) {
    for (double q : {3.0 + 1e-12, 3.001, 3.5, 4.0, 10.0, 1e6}) {
      EXPECT_EQ(jk::kernel_w(kind, q * h, h), 0.0) << "q = " << q;
      EXPECT_EQ(jk::kernel_dw(kind, q * h, h), 0.0) << "q = " << q;
    }
    // Positive and non-increasing inside the support (W' <= 0, physics.md §0).
    for (int i = 0; i < 300; ++i) {
      const double r = 0.01 * i * h;
      EXPECT_GT(jk::kernel_w(kind, r, h), 0.0);
      EXPECT_LE(jk::kernel_dw(kind, r, h), 0.0);
    }
  }
}

// h independence of the dimensionless lattice sum (the mass m = rho0 dx^3 / S~ uses it, §2.1).
TEST_P(KernelTest, LatticeSumIndependentOfH) {
  const KernelKind kind = GetParam();
  const double s1 = jk::lattice_sum(kind, 1.0, 1.0);
  const double s2 = jk::lattice_sum(kind, 1e-5, 1e-5);
  EXPECT_NEAR(s2, s1, 1e-12 * s1);
}

// The template path (Kernel<K>) and the run-time path agree (to rounding: FMA contraction may differ
// between the two inlining contexts under -march=native; 3 - r/h near the support edge then carries a
// relative error of a few 1e-14).
TEST_P(KernelTest, TemplateAndRuntimeAgree) {
  const KernelKind kind = GetParam();
  jk::with_kernel(kind, [&]<KernelKind K>() {
    const jk::Kernel<K> kern(1e-5);
    EXPECT_DOUBLE_EQ(kern.support(), 3e-5);
    for (int i = 0; i < 40; ++i) {
      const double r = 0.08e-5 * i;
      const double w = jk::kernel_w(kind, r, 1e-5), dw = jk::kernel_dw(kind, r, 1e-5);
      EXPECT_NEAR(kern.W(r), w, 1e-12 * std::abs(w));
      EXPECT_NEAR(kern.dW(r), dw, 1e-12 * std::abs(dw));
    }
    return 0;
  });
}

INSTANTIATE_TEST_SUITE_P(AllKernels, KernelTest, testing::ValuesIn(all_kinds), kind_label);

// E7: the spike, W(0) h^3 = 0.17684 and W'(0) h^4 = -0.17684 (= 27 sigma3 = 5/(9 pi)).
TEST(CubicSpike, ValuesAtZero) {
  for (double h : {1.0, 1e-5}) {
    const double h3 = h * h * h, h4 = h3 * h;
    EXPECT_NEAR(jk::kernel_w(KernelKind::cubic_spike, 0.0, h) * h3, 0.17684, 1e-5);
    EXPECT_NEAR(jk::kernel_dw(KernelKind::cubic_spike, 0.0, h) * h4, -0.17684, 1e-5);
    EXPECT_NEAR(jk::kernel_w(KernelKind::cubic_spike, 0.0, h) * h3, 5.0 / (9.0 * std::numbers::pi),
                1e-15);
  }
}

// §2.2: neither alternative has a spike.
TEST(Alternatives, NoSpike) {
  EXPECT_EQ(jk::kernel_dw(KernelKind::quintic, 0.0, 1.0), 0.0);
  EXPECT_EQ(jk::kernel_dw(KernelKind::wendland_c2, 0.0, 1.0), 0.0);
  EXPECT_NEAR(jk::kernel_dw(KernelKind::quintic, 0.0, 1e-5), 0.0, 1e-30);
  EXPECT_NEAR(jk::kernel_dw(KernelKind::wendland_c2, 0.0, 1e-5), 0.0, 1e-30);
}

// §2.1, §2.2 lattice sums at h = dx, to the printed digits (half a unit of the last digit).
TEST(LatticeSum, PrintedValues) {
  EXPECT_NEAR(jk::lattice_sum(KernelKind::cubic_spike, 1.0, 1.0), 1.047449, 5e-7);
  EXPECT_NEAR(jk::lattice_sum(KernelKind::quintic, 1.0, 1.0), 0.99998, 5e-6);
  EXPECT_NEAR(jk::lattice_sum(KernelKind::wendland_c2, 1.0, 1.0), 1.00314, 5e-6);
  // Self term of the cubic spike (§2.1): 0.17684.
  EXPECT_NEAR(jk::lattice_sum(KernelKind::cubic_spike, 10.0, 1.0), 0.17684 * 1000.0, 1e-2);
}

// Sites inside r < 3h: 1 + 6 + 12 + 8 + 6 + 24 + 24 + 12 (|n|^2 = 0 ... 8) at h = dx, §10's 92
// neighbours and self; only self when dx > 3h; the volume of the support, 4/3 pi (3h/dx)^3, as h grows.
TEST(LatticeCount, SitesInsideTheSupport) {
  EXPECT_EQ(jk::lattice_count(1.0, 1.0), 93);
  EXPECT_EQ(jk::lattice_count(1.5e-5, 1.5e-5), 93);
  EXPECT_EQ(jk::lattice_count(4.0, 1.0), 1);
  EXPECT_NEAR(jk::lattice_count(1.0, 2.0) / (4.0 / 3.0 * std::numbers::pi * 216.0), 1.0, 0.03);
}

// §2.1: 92 neighbours with r < 3h on the cubic lattice at h = dx (self excluded); all of them,
// and no lattice site beyond, carry weight.
TEST(LatticeSum, NeighbourCount) {
  int inside = 0, weighted = 0;
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j)
      for (int k = -4; k <= 4; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double r = std::sqrt(double(i * i + j * j + k * k));
        if (r < 3.0) ++inside;
        if (jk::kernel_w(KernelKind::cubic_spike, r, 1.0) > 0.0) ++weighted;
      }
  EXPECT_EQ(inside, 92);
  EXPECT_EQ(weighted, 92);
}

// E18 on the bulk lattice: L = sum_{j != i} V ∇W_ij ⊗ (r_j - r_i) = 0.9447 I for the cubic spike,
// with V = V0 = dx^3 / S~ (physics.md §4, nominal volume m/rho0 with m = rho0 dx^3 / S~).
TEST(LatticeSum, CorrectionMatrixCubicSpike) {
  for (double dx : {1.0, 1e-5}) {
    const double h = dx;
    const double V = dx * dx * dx / jk::lattice_sum(KernelKind::cubic_spike, dx, h);
    double L[3][3] = {};
    for (int i = -3; i <= 3; ++i)
      for (int j = -3; j <= 3; ++j)
        for (int k = -3; k <= 3; ++k) {
          if (i == 0 && j == 0 && k == 0) continue;
          // particle i at the origin, neighbour j at rj; r_ij = r_i - r_j = -rj
          const double rj[3] = {i * dx, j * dx, k * dx};
          const double r = std::sqrt(rj[0] * rj[0] + rj[1] * rj[1] + rj[2] * rj[2]);
          const double dw = jk::kernel_dw(KernelKind::cubic_spike, r, h);
          for (int a = 0; a < 3; ++a) {
            const double grad_a = dw * (-rj[a]) / r;  // ∇_i W_ij = W'(r) e_ij
            for (int b = 0; b < 3; ++b) L[a][b] += V * grad_a * rj[b];
          }
        }
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        EXPECT_NEAR(L[a][b], a == b ? 0.9447 : 0.0, 1e-4) << a << b << " dx = " << dx;
  }
}
