/// @file wall_extrapolation.hpp
/// Generalized wall boundary condition (physics.md §6, Adami, Hu & Adams 2012), pass D of §8.
/// For every wall and buffer row w, over its fluid neighbours f with r_wf < R_c:
///   p_w = [Σ_f p_f W_wf + Σ_f ρ_f (b_f − a_w)·r_wf W_wf] / Σ_f W_wf          (E28, a_w = 0)
///   ṽ_w = Σ_f v_f W_wf / Σ_f W_wf                                              (E30)
/// r_wf = r_w − r_f. No fluid neighbour: p_w = 0, ṽ_w = 0, n_fluid = 0. Fluid rows are untouched.
/// The inverse EOS (E29) and the mirrored velocity 2v_w − ṽ_w are applied per particle by the caller.
#pragma once
#include <cstdint>
#include <string_view>

#include "core/body_acceleration.hpp"
#include "core/pair_list.hpp"
#include "core/real.hpp"
#include "kernels/common/simd.hpp"
#include "kernels/common/smoothing_kernel.hpp"

namespace jetsph::kernels {

struct WallExtrapolationStage {
  static constexpr std::string_view name = "wall_extrapolation";
  static constexpr double flops_per_pair = 30;
  static constexpr double bytes_per_pair = 8 * sizeof(Real) + 4 + list_bytes_per_entry;  // x, y, z, v, ρ, p, kind of f + list
  struct Params {
    KernelKind kernel = KernelKind::cubic_spike;
    double h = 0;
    BodyAcceleration body{};  // b_f of the fluid neighbours, from their kind and z [m s^-2]
  };
  struct In {
    const Real *x, *y, *z, *vx, *vy, *vz;
    const Real *rho, *p;
    const std::int32_t* kind;
  };
  struct Out {
    Real* p;                    // p_w [Pa]
    Real *vtx, *vty, *vtz;      // ṽ_w [m s^-1]
    std::int32_t* n_fluid;      // fluid neighbours inside the support (diagnostic, may be null)
  };
  static constexpr double tol = 1e-12;
};

void wall_extrapolation_ref(const WallExtrapolationStage::In& in, const WallExtrapolationStage::Out& out,
                            const PairListView& list, const WallExtrapolationStage::Params& p);
/// SIMD version (simd.hpp): `arch` one of compiled_archs() this CPU runs; best = the widest.
/// The list's rows must be padded to a multiple of the architecture's lanes (simd_lane does).
void wall_extrapolation_simd(const WallExtrapolationStage::In& in, const WallExtrapolationStage::Out& out, const PairListView& list,
                const WallExtrapolationStage::Params& p, SimdArch arch = SimdArch::best);
/// Front function: the SIMD version (default) or the reference.
void wall_extrapolation(const WallExtrapolationStage::In& in, const WallExtrapolationStage::Out& out, const PairListView& list,
          const WallExtrapolationStage::Params& p, Backend backend = Backend::simd);

}  // namespace jetsph::kernels
