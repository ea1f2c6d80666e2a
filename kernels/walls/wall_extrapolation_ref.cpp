/// @file wall_extrapolation_ref.cpp
/// Scalar double-precision reference of WallExtrapolationStage (E28, E30).
#include <cmath>

#include "kernels/walls/wall_extrapolation.hpp"

namespace jetsph::kernels {

void wall_extrapolation_ref(const WallExtrapolationStage::In& in, const WallExtrapolationStage::Out& out,
                            const PairListView& list, const WallExtrapolationStage::Params& p) {
  constexpr auto fluid = static_cast<std::int32_t>(Kind::fluid);
  with_kernel(p.kernel, [&]<KernelKind K>() {
    const Kernel<K> W(p.h);
    const double rc2 = W.support() * W.support();
#pragma omp parallel for schedule(static, row_chunk)
    for (Index w = 0; w < list.n_rows; ++w) {
      if (in.kind[w] == fluid) continue;
      double sw = 0, sp = 0, svx = 0, svy = 0, svz = 0;
      int nf = 0;
      for (Index k = list.offsets[w]; k < list.offsets[w + 1]; ++k) {
        const Index f = list.neighbour(w, k);
        if (in.kind[f] != fluid) continue;
        const double dx = double(in.x[w]) - in.x[f], dy = double(in.y[w]) - in.y[f],
                     dz = double(in.z[w]) - in.z[f];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 >= rc2) continue;
        const double Wwf = W.W(std::sqrt(r2));
        // (b_f − a_w)·r_wf with a_w = 0 (fixed walls; the buffer moves uniformly)
        Real bx, by, bz;
        p.body.at(true, in.z[f], bx, by, bz);
        const double b_dot_r = double(bx) * dx + double(by) * dy + double(bz) * dz;
        sw += Wwf;
        sp += (double(in.p[f]) + double(in.rho[f]) * b_dot_r) * Wwf;
        svx += Wwf * in.vx[f];
        svy += Wwf * in.vy[f];
        svz += Wwf * in.vz[f];
        ++nf;
      }
      const double inv = sw > 0 ? 1.0 / sw : 0.0;
      out.p[w] = Real(sp * inv);
      out.vtx[w] = Real(svx * inv);
      out.vty[w] = Real(svy * inv);
      out.vtz[w] = Real(svz * inv);
      if (out.n_fluid) out.n_fluid[w] = nf;
    }
  });
}

}  // namespace jetsph::kernels
