/// @file shifting_ref.cpp
/// Scalar double-precision reference of ShiftingStage (δ+-SPH shifting, Sun et al. 2017; see
/// shifting.hpp for the equations and the free-surface projection).
#include <cmath>

#include "kernels/shifting/shifting.hpp"

namespace jetsph::kernels {

void shifting_velocity_ref(const ShiftingStage::In& in, const ShiftingStage::Out& out,
                           const PairListView& list, const ShiftingStage::Params& p) {
  with_kernel(p.kernel, [&]<KernelKind K>() {
    const Kernel<K> W(p.h);
    const double rc2 = W.support() * W.support();
    const double inv_wdx = 1.0 / W.W(p.dx);
    const double inv_rho0 = 1.0 / p.rho0;
    const bool surface = in.colour != nullptr;
    const double gap2 = p.wall_gap * p.wall_gap;
    const auto wall = static_cast<std::int32_t>(Kind::wall);
#pragma omp parallel for schedule(static, row_chunk)
    for (Index i = 0; i < list.n_rows; ++i) {
      out.ux[i] = out.uy[i] = out.uz[i] = Real(0);
      if (in.kind[i] != static_cast<std::int32_t>(Kind::fluid)) continue;
      double sx = 0, sy = 0, sz = 0;  // S_i
      bool at_wall = false;
      for (Index k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const Index j = list.neighbour(i, k);
        const double dx = double(in.x[i]) - in.x[j], dy = double(in.y[i]) - in.y[j],
                     dz = double(in.z[i]) - in.z[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (!(r2 < rc2) || r2 == 0) continue;  // r = 0: no direction (∇W of a coincident pair)
        if (in.kind[j] == wall && r2 < gap2) at_wall = true;
        const double r = std::sqrt(r2);
        double ratio = W.W(r) * inv_wdx, rn = 1;
        for (int e = 0; e < p.n; ++e) rn *= ratio;
        const double f = (1 + p.R * rn) * W.dW(r) / r * double(in.m[j]) * inv_rho0;  // ∇_i W_ij = W' e_ij
        sx += f * dx, sy += f * dy, sz += f * dz;
      }
      if (at_wall) continue;
      double ux = -p.prefactor * sx, uy = -p.prefactor * sy, uz = -p.prefactor * sz;
      if (surface && (in.surf[i] != 0 || double(in.colour[i]) < p.c_band || (p.vicinity && in.nearest[i] >= 0))) {
        // Near the surface: tangential part only, (I − n̂ n̂) u (Sun 2017 §3.2).
        Index s = i;
        double nx = in.n_hat_x[s], ny = in.n_hat_y[s], nz = in.n_hat_z[s];
        if (nx * nx + ny * ny + nz * nz < 0.25 && in.nearest[i] >= 0) {
          s = in.nearest[i];
          nx = in.n_hat_x[s], ny = in.n_hat_y[s], nz = in.n_hat_z[s];
        }
        const double nn = nx * nx + ny * ny + nz * nz;
        if (nn < 0.25) continue;  // no normal: no shift
        const double un = (ux * nx + uy * ny + uz * nz) / nn;
        ux -= un * nx, uy -= un * ny, uz -= un * nz;
      }
      out.ux[i] = Real(ux), out.uy[i] = Real(uy), out.uz[i] = Real(uz);
    }
  });
}

}  // namespace jetsph::kernels
