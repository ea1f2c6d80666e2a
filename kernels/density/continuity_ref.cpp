/// @file continuity_ref.cpp
/// Scalar double-precision reference of ContinuityStage (E1 with density diffusion). One i, one j.
/// Sign check: approaching pairs, (v_i − v_j)·(r_i − r_j) < 0, and W′ < 0 give dρ_i/dt > 0
/// (compression); the diffusion moves ρ_i towards ρ_j.
#include <cmath>

#include "kernels/density/continuity.hpp"

namespace jetsph::kernels {

void continuity_ref(const ContinuityStage::In& in, const ContinuityStage::Out& out, const PairListView& list,
                    const ContinuityStage::Params& p) {
  with_kernel(p.kernel, [&]<KernelKind K>() {
    const Kernel<K> W(p.h);
    const double rc2 = W.support() * W.support();
    const double D = p.diffusion * p.h * p.sound_speed;
    const double eta2 = ContinuityStage::eta2_in_h2 * p.h * p.h;
    constexpr auto wall = static_cast<std::int32_t>(Kind::wall);
#pragma omp parallel for schedule(static, row_chunk)
    for (Index i = 0; i < list.n_rows; ++i) {
      if (in.kind[i] != static_cast<std::int32_t>(Kind::fluid)) {
        out.drho[i] = Real(0);
        continue;
      }
      const double rho_i = in.rho[i];
      double div = 0, diff = 0;
      for (Index k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const Index j = list.neighbour(i, k);
        const double dx = double(in.x[i]) - in.x[j], dy = double(in.y[i]) - in.y[j],
                     dz = double(in.z[i]) - in.z[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rc2 || r2 == 0.0) continue;
        const double r = std::sqrt(r2);
        const double g = W.dW(r) / r;  // ∇W_ij = g r_ij
        const double Vj = in.m[j] / in.rho[j];
        const double vr = (double(in.vx[i]) - in.vx[j]) * dx + (double(in.vy[i]) - in.vy[j]) * dy +
                          (double(in.vz[i]) - in.vz[j]) * dz;
        div += Vj * vr * g;
        // ψ_ij·∇W_ij = 2 (ρ_j − ρ_i) (r_j − r_i)·r_ij g / (r² + η²) = −2 (ρ_j − ρ_i) g r²/(r² + η²)
        if (in.kind[j] != wall) diff -= Vj * 2.0 * (double(in.rho[j]) - rho_i) * g * r2 / (r2 + eta2);
      }
      out.drho[i] = Real(rho_i * div + D * diff);
    }
  });
}

}  // namespace jetsph::kernels
