/// @file momentum.hpp
/// Pressure and viscous acceleration of fluid particles (physics.md §5, E26–E27, Adami, Hu & Adams
/// 2012 / Hu & Adams 2006 form):
///   a_i = (1/m_i) Σ_j (V_i² + V_j²) [ −p̃_ij ∇W_ij + μ (v_i − u_j)/r_ij W′(r_ij) ],
///   p̃_ij = (ρ_i p_j + ρ_j p_i)/(ρ_i + ρ_j),  V = m/ρ,
/// with u_j the velocity the viscous term sees: v_j for fluid and buffer, the mirrored wall
/// velocity 2 v_w − ṽ_w of E30 for walls. Body force and surface tension are added by the caller.
/// Only fluid rows are computed; other rows get a = 0.
#pragma once
#include <cstdint>
#include <string_view>

#include "core/pair_list.hpp"
#include "core/real.hpp"
#include "kernels/common/simd.hpp"
#include "kernels/common/smoothing_kernel.hpp"

namespace jetsph::kernels {

struct MomentumStage {
  static constexpr std::string_view name = "momentum";
  // per listed pair: r (8 incl. sqrt), W' (5), V_j² (2), p̃ (6), pressure term (3), viscous (9),
  // accumulate (6) — counted in momentum_ref.cpp
  static constexpr double flops_per_pair = 45;
  static constexpr double bytes_per_pair = 9 * sizeof(Real) + sizeof(Index);  // x,y,z,u,m,ρ,p of j
  struct Params {
    KernelKind kernel = KernelKind::cubic_spike;
    double h = 0;
    double mu = 0;  // dynamic viscosity [Pa s] (D3); one fluid: μ̃_ij = μ (E27)
  };
  struct In {
    const Real *x, *y, *z;     // [m]
    const Real *vx, *vy, *vz;  // [m s^-1] velocity of i
    const Real *ux, *uy, *uz;  // [m s^-1] velocity of j seen by the viscous term (E30)
    const Real *m, *rho, *p;   // [kg], [kg m^-3], [Pa]
    const std::int32_t* kind;  // Kind: only fluid rows are computed
  };
  struct Out {
    Real *ax, *ay, *az;  // [m s^-2], overwritten
  };
  static constexpr double tol = 1e-12;
};

void momentum_ref(const MomentumStage::In& in, const MomentumStage::Out& out, const PairListView& list,
                  const MomentumStage::Params& p);
/// SIMD version (simd.hpp): `arch` one of compiled_archs() this CPU runs; best = the widest.
/// The list's rows must be padded to a multiple of the architecture's lanes (simd_lane does).
void momentum_simd(const MomentumStage::In& in, const MomentumStage::Out& out, const PairListView& list,
                const MomentumStage::Params& p, SimdArch arch = SimdArch::best);
/// Front function: the SIMD version (default) or the reference.
void momentum(const MomentumStage::In& in, const MomentumStage::Out& out, const PairListView& list,
          const MomentumStage::Params& p, Backend backend = Backend::simd);

}  // namespace jetsph::kernels
