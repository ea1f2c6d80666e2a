/// @file momentum_simd.cpp
/// xsimd version of MomentumStage (E26–E27), compiled once per SIMD architecture (simd_impl.hpp).
/// j-record, 8 Reals (x, y, z, V²) (u_x, u_y, u_z, ρ) and p in the side block (72 B per particle
/// in double instead of a third, three-quarters empty 4-group), with V_j² = (m_j/ρ_j)² formed once
/// per particle instead of once per pair. The dummy (and any
/// particle with ρ <= 0) gets V² = 0, ρ = 1, p = 0 so that masked lanes stay finite.
/// Same contract as momentum_ref: pairs with r >= R_c or r = 0 are skipped, non-fluid rows get 0.
#include "kernels/common/simd_impl.hpp"
#include "kernels/momentum/momentum.hpp"

namespace jetsph::kernels::JETSPH_SIMD_NS {
namespace {

constexpr int stride = 8;
RecordBuffer records;
RowSchedule rows;

template <KernelKind K>
void run(const MomentumStage::In& in, const MomentumStage::Out& out, const PairListView& list,
         const MomentumStage::Params& p) {
  Real* rec = records.get(list, stride, 1);
  const Real* side = records.side();
  rows.plan(list);
  records.pack_all(rows, [&](Index j, Real* r, Real* s) {
    const bool ok = in.rho[j] > 0;
    const Real V = ok ? in.m[j] / in.rho[j] : Real(0);
    r[0] = in.x[j], r[1] = in.y[j], r[2] = in.z[j], r[3] = V * V;
    r[4] = in.ux[j], r[5] = in.uy[j], r[6] = in.uz[j], r[7] = ok ? in.rho[j] : Real(1);
    s[0] = ok ? in.p[j] : Real(0);
  });
  const BKernel<K> ker(p.h);
  const double rc = support_in_h * p.h;
  const B rc2(Real(rc * rc)), zero(Real(0)), mu(Real(p.mu));
  const bool av = p.alpha > 0;
  const B av_coef(Real(-0.5 * p.alpha * p.sound_speed * p.h)), av_eps(Real(0.01 * p.h * p.h));
  const bool as = p.stress > 0;
  const Kernel<K> W_scalar(p.h);
  const B as_coef(Real(0.5 * p.stress)), inv_W_dx(Real(as ? 1.0 / W_scalar.W(p.dx) : 1.0));
#pragma omp parallel num_threads(rows.threads())
  for (const Index i : RowClaims(rows)) {
    if (in.kind[i] != static_cast<std::int32_t>(Kind::fluid)) {
      out.ax[i] = out.ay[i] = out.az[i] = Real(0);
      continue;
    }
    const Real Vi = in.m[i] / in.rho[i];
    const B xi(in.x[i]), yi(in.y[i]), zi(in.z[i]), vxi(in.vx[i]), vyi(in.vy[i]), vzi(in.vz[i]);
    const B rho_i(in.rho[i]), p_i(in.p[i]), Vi2(Vi * Vi);
    B ax = zero, ay = zero, az = zero;
    for (Index k = list.offsets[i]; k < list.offsets[i + 1]; k += W) {
      const JGroup jg = group(list, rec, stride, i, k);
      B xj, yj, zj, Vj2, uxj, uyj, uzj, rho_j;
      load4(jg, 0, xj, yj, zj, Vj2);
      load4(jg, 4, uxj, uyj, uzj, rho_j);
      const B p_j = load1(group(list, side, 1, i, k), 0);
      const B dx = xi - xj, dy = yi - yj, dz = zi - zj;
      const B r2 = dx * dx + dy * dy + dz * dz;
      const BB inside = (r2 < rc2) & (r2 > zero);
      const B rinv = rsqrt_nr(floor_r2(r2));
      // W′(r)/r <= 0, and 0 outside R_c and for coincident pairs. The mask must sit here, not on a
      // factor applied later: at r = 0, W′(0)·rsqrt(floor) overflows float, and inf·0 = NaN.
      const B dWr = xsimd::select(inside, ker.dW(r2 * rinv) * rinv, zero);
      const B p_ij = (rho_i * p_j + rho_j * p_i) / (rho_i + rho_j);  // E27
      const B vol = Vi2 + Vj2;                                       // V_i² + V_j²
      B fp = -p_ij * dWr;                                            // −p̃ ∇W_ij = fp r_ij
      if (av) {  // artificial pressure q_ij of approaching pairs (momentum.hpp)
        const B vr = (vxi - uxj) * dx + (vyi - uyj) * dy + (vzi - uzj) * dz;
        const B q = av_coef * (rho_i + rho_j) * vr / (r2 + av_eps);
        fp -= xsimd::select(vr < zero, q, zero) * dWr;
      }
      if (as) {  // artificial stress of pairs in tension (momentum.hpp)
        const B f = ker.W(r2 * rinv) * inv_W_dx, f2 = f * f;
        const B pneg = xsimd::max(-p_i, zero) + xsimd::max(-p_j, zero);
        fp -= as_coef * pneg * (f2 * f2) * dWr;
      }
      const B fv = mu * dWr;                                         // μ W′/r (E26, D2)
      ax += vol * (fp * dx + fv * (vxi - uxj));
      ay += vol * (fp * dy + fv * (vyi - uyj));
      az += vol * (fp * dz + fv * (vzi - uzj));
    }
    const Real inv_m = Real(1) / in.m[i];
    out.ax[i] = hsum(ax) * inv_m;
    out.ay[i] = hsum(ay) * inv_m;
    out.az[i] = hsum(az) * inv_m;
  }
}

}  // namespace

void momentum(const MomentumStage::In& in, const MomentumStage::Out& out, const PairListView& list,
              const MomentumStage::Params& p) {
  require_lanes(list, "momentum");
  with_kernel(p.kernel, [&]<KernelKind K>() { run<K>(in, out, list, p); });
}

}  // namespace jetsph::kernels::JETSPH_SIMD_NS
