/// @file density_sum.hpp
/// Kernel sum of the summation density (physics.md §3, E10): wsum_i = Σ_j W_ij, self included,
/// over every neighbour kind (fluid, wall, buffer). The density itself, ρ_i = C_i m_i wsum_i, is
/// formed per particle by the density stage once C_i is known. Non-fluid rows get wsum = 0.
#pragma once
#include <cstdint>
#include <string_view>

#include "core/pair_list.hpp"
#include "core/real.hpp"
#include "kernels/common/simd.hpp"
#include "kernels/common/smoothing_kernel.hpp"

namespace jetsph::kernels {

struct DensitySumStage {
  static constexpr std::string_view name = "density_sum";
  // per listed pair: 3 sub, 3 mul + 2 add (r²), compare, sqrt, mul (q), sub, max, 3 mul (t³σ), add
  static constexpr double flops_per_pair = 15;
  static constexpr double bytes_per_pair = 3 * sizeof(Real) + list_bytes_per_entry;  // x, y, z of j + list
  struct Params {
    KernelKind kernel = KernelKind::cubic_spike;
    double h = 0;
  };
  struct In {
    const Real *x, *y, *z;
    const std::int32_t* kind;  // only fluid rows are summed (walls and buffer take ρ from E29)
  };
  struct Out {
    Real* wsum;  // [m^-3]
  };
  static constexpr double tol = 1e-12;
};

void density_sum_ref(const DensitySumStage::In& in, const DensitySumStage::Out& out,
                     const PairListView& list, const DensitySumStage::Params& p);
/// SIMD version (simd.hpp): `arch` one of compiled_archs() this CPU runs; best = the widest.
/// The list's rows must be padded to a multiple of the architecture's lanes (simd_lane does).
void density_sum_simd(const DensitySumStage::In& in, const DensitySumStage::Out& out, const PairListView& list,
                const DensitySumStage::Params& p, SimdArch arch = SimdArch::best);
/// Front function: the SIMD version (default) or the reference.
void density_sum(const DensitySumStage::In& in, const DensitySumStage::Out& out, const PairListView& list,
          const DensitySumStage::Params& p, Backend backend = Backend::simd);

}  // namespace jetsph::kernels
