/// @file continuity_simd.cpp
/// xsimd version of ContinuityStage (E1 with density diffusion), compiled once per SIMD
/// architecture (simd_impl.hpp). j-record, 12 Reals (96 B in double): (x, y, z, V) (v_x, v_y, v_z, ρ)
/// (d, 0, 0, 0), V_j = m_j/ρ_j formed once per particle, d = 1 where j takes part in the diffusion
/// (fluid, buffer) and 0 for walls. The dummy (and any particle with ρ <= 0) gets V = 0, ρ = 1,
/// d = 0 so that masked lanes stay finite. Same contract as continuity_ref: pairs with r >= R_c or
/// r = 0 are skipped, non-fluid rows get 0.
#include "kernels/common/simd_impl.hpp"
#include "kernels/density/continuity.hpp"
#include "kernels/density/continuity_pair.hpp"

namespace jetsph::kernels::JETSPH_SIMD_NS {
namespace {

constexpr int stride = 12;
RecordBuffer records;
RowSchedule rows;

template <KernelKind K>
void run(const ContinuityStage::In& in, const ContinuityStage::Out& out, const PairListView& list,
         const ContinuityStage::Params& p) {
  Real* rec = records.get(list, stride);
  constexpr auto wall = static_cast<std::int32_t>(Kind::wall);
  rows.plan(list);
  records.pack_all(rows, [&](Index j, Real* r) {
    const bool ok = in.rho[j] > 0;
    r[0] = in.x[j], r[1] = in.y[j], r[2] = in.z[j], r[3] = ok ? in.m[j] / in.rho[j] : Real(0);
    r[4] = in.vx[j], r[5] = in.vy[j], r[6] = in.vz[j], r[7] = ok ? in.rho[j] : Real(1);
    r[8] = ok && in.kind[j] != wall ? Real(1) : Real(0), r[9] = 0, r[10] = 0, r[11] = 0;
  });
  const BKernel<K> ker(p.h);
  const double rc = support_in_h * p.h;
  const B rc2(Real(rc * rc)), zero(Real(0)), eta2(Real(ContinuityStage::eta2_in_h2 * p.h * p.h));
  const Real D = Real(2 * p.diffusion * p.h * p.sound_speed);
#pragma omp parallel num_threads(rows.threads())
  for (const Index i : RowClaims(rows)) {
    if (in.kind[i] != static_cast<std::int32_t>(Kind::fluid)) {
      out.drho[i] = Real(0);
      continue;
    }
    const B xi(in.x[i]), yi(in.y[i]), zi(in.z[i]), vxi(in.vx[i]), vyi(in.vy[i]), vzi(in.vz[i]);
    const B rho_i(in.rho[i]);
    B div = zero, diff = zero;
    for (Index k = list.offsets[i]; k < list.offsets[i + 1]; k += W) {
      const JGroup jg = group(list, rec, stride, i, k);
      B xj, yj, zj, Vj, vxj, vyj, vzj, rho_j;
      load4(jg, 0, xj, yj, zj, Vj);
      load4(jg, 4, vxj, vyj, vzj, rho_j);
      const B d_j = load1(jg, 8);
      const B dx = xi - xj, dy = yi - yj, dz = zi - zj;
      const B r2 = dx * dx + dy * dy + dz * dz;
      const BB inside = (r2 < rc2) & (r2 > zero);
      const B rinv = rsqrt_nr(floor_r2(r2));
      const B g = xsimd::select(inside, ker.dW(r2 * rinv) * rinv, zero);  // ∇W_ij = g r_ij (mask: momentum_simd)
      continuity_pair(div, diff, g, Vj, d_j, dx, dy, dz, r2, vxi - vxj, vyi - vyj, vzi - vzj, rho_j - rho_i, eta2);
    }
    out.drho[i] = continuity_rate(in.rho[i], div, diff, D);
  }
}

}  // namespace

void continuity(const ContinuityStage::In& in, const ContinuityStage::Out& out, const PairListView& list,
                const ContinuityStage::Params& p) {
  require_lanes(list, "continuity");
  with_kernel(p.kernel, [&]<KernelKind K>() { run<K>(in, out, list, p); });
}

}  // namespace jetsph::kernels::JETSPH_SIMD_NS
