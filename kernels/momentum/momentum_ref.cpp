/// @file momentum_ref.cpp
/// Scalar double-precision reference of MomentumStage (E26–E27). Reads like the equation: one i,
/// one j. Sign check (physics.md §5): p > 0 repels; the viscous term is diffusive since W′ < 0 (D2).
#include <algorithm>
#include <cmath>

#include "kernels/momentum/momentum.hpp"

namespace jetsph::kernels {

void momentum_ref(const MomentumStage::In& in, const MomentumStage::Out& out, const PairListView& list,
                  const MomentumStage::Params& p) {
  with_kernel(p.kernel, [&]<KernelKind K>() {
    const Kernel<K> W(p.h);
    const double rc2 = W.support() * W.support();
    const double W_dx = p.stress > 0 ? W.W(p.dx) : 1.0;  // W(dx) of the artificial stress
#pragma omp parallel for schedule(static, row_chunk)
    for (Index i = 0; i < list.n_rows; ++i) {
      if (in.kind[i] != static_cast<std::int32_t>(Kind::fluid)) {
        out.ax[i] = out.ay[i] = out.az[i] = Real(0);
        continue;
      }
      const double rho_i = in.rho[i], p_i = in.p[i], m_i = in.m[i];
      const double Vi2 = (m_i / rho_i) * (m_i / rho_i);
      double ax = 0, ay = 0, az = 0;
      for (Index k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const Index j = list.neighbour(i, k);
        const double dx = double(in.x[i]) - in.x[j], dy = double(in.y[i]) - in.y[j],
                     dz = double(in.z[i]) - in.z[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rc2 || r2 == 0.0) continue;
        const double r = std::sqrt(r2);
        const double dW = W.dW(r);  // W′(r_ij) <= 0
        const double rho_j = in.rho[j], Vj = in.m[j] / rho_j;
        const double vol = Vi2 + Vj * Vj;                                   // V_i² + V_j²
        const double p_ij = (rho_i * in.p[j] + rho_j * p_i) / (rho_i + rho_j);  // E27
        // Artificial pressure of approaching pairs (α > 0 only, momentum.hpp).
        double q = 0;
        if (p.alpha > 0) {
          const double vr = (double(in.vx[i]) - in.ux[j]) * dx + (double(in.vy[i]) - in.uy[j]) * dy +
                            (double(in.vz[i]) - in.uz[j]) * dz;
          if (vr < 0) q = -p.alpha * p.sound_speed * p.h * 0.5 * (rho_i + rho_j) * vr / (r2 + 0.01 * p.h * p.h);
        }
        // Artificial stress of pairs in tension (ε > 0 only, momentum.hpp).
        if (p.stress > 0) {
          const double f = W.W(r) / W_dx, f2 = f * f;
          q += p.stress * 0.5 * (std::max(-p_i, 0.0) + std::max(-double(in.p[j]), 0.0)) * f2 * f2;
        }
        // −p̃ ∇W_ij with ∇W_ij = W′ e_ij = W′ r_ij / r
        const double fp = -(p_ij + q) * dW / r;
        // μ v_ij / r W′ (E26, D2: plus sign)
        const double fv = p.mu * dW / r;
        ax += vol * (fp * dx + fv * (double(in.vx[i]) - in.ux[j]));
        ay += vol * (fp * dy + fv * (double(in.vy[i]) - in.uy[j]));
        az += vol * (fp * dz + fv * (double(in.vz[i]) - in.uz[j]));
      }
      out.ax[i] = Real(ax / m_i);
      out.ay[i] = Real(ay / m_i);
      out.az[i] = Real(az / m_i);
    }
  });
}

}  // namespace jetsph::kernels
