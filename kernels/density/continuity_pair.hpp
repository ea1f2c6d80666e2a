/// @file continuity_pair.hpp
/// The continuity density's pair terms on one register of pairs, shared by continuity_simd.cpp and
/// the fused pass A (surface_simd.cpp), so that the two give the same dρ/dt bit for bit. Included
/// only by *_simd.cpp files after kernels/common/simd_impl.hpp (the architecture's B type).
#pragma once

namespace jetsph::kernels::JETSPH_SIMD_NS {

/// E1 with δ-SPH diffusion (continuity_ref): with g = W′/r (0 on masked lanes), V_j, d_j (1 where j
/// takes part in the diffusion), r_ij = (dx, dy, dz), v_i − v_j and ρ_j − ρ_i, adds V_j ∇W_ij · v_ij
/// to `div` and −d_j V_j (ρ_j − ρ_i) r² /(r² + η²) g to `diff` (ψ_ij·∇W_ij / 2).
inline void continuity_pair(B& div, B& diff, B g, B Vj, B d_j, B dx, B dy, B dz, B r2, B dvx, B dvy, B dvz,
                            B drho_ji, B eta2) {
  const B Vg = Vj * g;
  div += Vg * (dvx * dx + dvy * dy + dvz * dz);
  diff -= d_j * Vg * drho_ji * r2 / (r2 + eta2);
}

/// dρ_i/dt from the row's accumulators: ρ_i Σ V_j ∇W·v_ij + 2 δ h c_s Σ ψ·∇W / 2 (D = 2 δ h c_s).
inline Real continuity_rate(Real rho_i, B div, B diff, Real D) { return Real(rho_i * hsum(div) + D * hsum(diff)); }

}  // namespace jetsph::kernels::JETSPH_SIMD_NS
