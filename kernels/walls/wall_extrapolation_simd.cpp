/// @file wall_extrapolation_simd.cpp
/// xsimd version of WallExtrapolationStage (E28, E30), compiled once per SIMD architecture
/// (simd_impl.hpp). j-record, 8 Reals: (x, y, z, ρ_f) (v_x, v_y, v_z, p) with ρ_f = ρ for a fluid
/// particle and 0 otherwise (only fluid neighbours enter the sums); b_f is evaluated from z_f in
/// the registers (Params::body, core/body_acceleration.hpp). Only wall and buffer rows are
/// computed; fluid rows are not written (out.p may alias in.p: the records are packed first).
#include "kernels/common/simd_impl.hpp"
#include "kernels/walls/wall_extrapolation.hpp"

namespace jetsph::kernels::JETSPH_SIMD_NS {
namespace {

constexpr int stride = 8;
RecordBuffer records;
RowSchedule rows;

template <KernelKind K>
void run(const WallExtrapolationStage::In& in, const WallExtrapolationStage::Out& out, const PairListView& list,
         const WallExtrapolationStage::Params& p) {
  constexpr auto fluid = static_cast<std::int32_t>(Kind::fluid);
  Real* rec = records.get(list, stride);
  rows.plan(list);
  records.pack_all(rows, [&](Index j, Real* r) {
    r[0] = in.x[j], r[1] = in.y[j], r[2] = in.z[j], r[3] = in.kind[j] == fluid ? in.rho[j] : Real(0);
    r[4] = in.vx[j], r[5] = in.vy[j], r[6] = in.vz[j], r[7] = in.p[j];
  });
  const BKernel<K> ker(p.h);
  const double rc = support_in_h * p.h;
  const B rc2(Real(rc * rc)), zero(Real(0)), one(Real(1));
  // b_f = g, + a_z e_z where z_f >= z_min (BodyAcceleration::at, lane-wise); lanes of non-fluid j
  // carry g too but drop out: their ρ_f is 0 and their W is masked.
  const B bx(Real(p.body.g[0])), by(Real(p.body.g[1])), bz0(Real(p.body.g[2])), z_min(Real(p.body.z_min)),
      a_z(Real(p.body.a_z));
#pragma omp parallel num_threads(rows.threads())
  for (const Index w : RowClaims(rows)) {
    if (in.kind[w] == fluid) continue;
    const B xw(in.x[w]), yw(in.y[w]), zw(in.z[w]);
    B sw = zero, sp = zero, svx = zero, svy = zero, svz = zero, nf = zero;
    for (Index k = list.offsets[w]; k < list.offsets[w + 1]; k += W) {
      const JGroup jg = group(list, rec, stride, w, k);
      B xf, yf, zf, rho, vx, vy, vz, pf;
      load4(jg, 0, xf, yf, zf, rho);
      const B dx = xw - xf, dy = yw - yf, dz = zw - zf;
      const B r2 = dx * dx + dy * dy + dz * dz;
      const BB use = (r2 < rc2) & (rho > zero);
      if (!xsimd::any(use)) continue;  // wall rows deep in the wall see few fluid particles
      load4(jg, 4, vx, vy, vz, pf);
      const B bz = bz0 + xsimd::select(zf >= z_min, a_z, zero);
      const B Wwf = xsimd::select(use, ker.W(r2 * rsqrt_nr(floor_r2(r2))), zero);
      const B b_dot_r = bx * dx + by * dy + bz * dz;  // (b_f − a_w)·r_wf, a_w = 0
      sw += Wwf;
      sp += (pf + rho * b_dot_r) * Wwf;  // E28
      svx += Wwf * vx;                    // E30
      svy += Wwf * vy;
      svz += Wwf * vz;
      nf += xsimd::select(use, one, zero);
    }
    const double s = hsum(sw);
    const double inv = s > 0 ? 1.0 / s : 0.0;
    out.p[w] = Real(double(hsum(sp)) * inv);
    out.vtx[w] = Real(double(hsum(svx)) * inv);
    out.vty[w] = Real(double(hsum(svy)) * inv);
    out.vtz[w] = Real(double(hsum(svz)) * inv);
    if (out.n_fluid) out.n_fluid[w] = int(hsum(nf));
  }
}

}  // namespace

void wall_extrapolation(const WallExtrapolationStage::In& in, const WallExtrapolationStage::Out& out,
                        const PairListView& list, const WallExtrapolationStage::Params& p) {
  require_lanes(list, "wall_extrapolation");
  with_kernel(p.kernel, [&]<KernelKind K>() { run<K>(in, out, list, p); });
}

}  // namespace jetsph::kernels::JETSPH_SIMD_NS
