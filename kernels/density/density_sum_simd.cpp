/// @file density_sum_simd.cpp
/// xsimd version of DensitySumStage (E10), compiled once per SIMD architecture (simd_impl.hpp).
/// j-record: (x, y, z, 0), 4 Reals. Same contract as density_sum_ref: self term W(0) included,
/// pairs with r >= R_c skipped (select), non-fluid rows get 0.
#include "kernels/common/simd_impl.hpp"
#include "kernels/density/density_sum.hpp"

namespace jetsph::kernels::JETSPH_SIMD_NS {
namespace {

constexpr int stride = 4;
RecordBuffer records;
RowSchedule rows;

template <KernelKind K>
void run(const DensitySumStage::In& in, const DensitySumStage::Out& out, const PairListView& list,
         const DensitySumStage::Params& p) {
  Real* rec = records.get(list, stride);
  rows.plan(list);
  records.pack_all(rows, [&](Index j, Real* r) {
    r[0] = in.x[j], r[1] = in.y[j], r[2] = in.z[j], r[3] = 0;
  });
  const BKernel<K> ker(p.h);
  const double rc = support_in_h * p.h;
  const B rc2(Real(rc * rc));
  const Real self = ker.W(B(Real(0))).get(0);
#pragma omp parallel num_threads(rows.threads())
  for (const Index i : RowClaims(rows)) {
    if (in.kind[i] != static_cast<std::int32_t>(Kind::fluid)) {
      out.wsum[i] = Real(0);
      continue;
    }
    const B xi(in.x[i]), yi(in.y[i]), zi(in.z[i]);
    B sum(Real(0));
    for (Index k = list.offsets[i]; k < list.offsets[i + 1]; k += W) {
      const JGroup jg = group(list, rec, stride, i, k);
      B xj, yj, zj, pad;
      load4(jg, 0, xj, yj, zj, pad);
      const B dx = xi - xj, dy = yi - yj, dz = zi - zj;
      const B r2 = dx * dx + dy * dy + dz * dz;
      const B r = r2 * rsqrt_nr(floor_r2(r2));  // r = 0 exactly for coincident particles
      sum += xsimd::select(r2 < rc2, ker.W(r), B(Real(0)));
    }
    out.wsum[i] = Real(self + hsum(sum));
  }
}

}  // namespace

void density_sum(const DensitySumStage::In& in, const DensitySumStage::Out& out, const PairListView& list,
                 const DensitySumStage::Params& p) {
  require_lanes(list, "density_sum");
  with_kernel(p.kernel, [&]<KernelKind K>() { run<K>(in, out, list, p); });
}

}  // namespace jetsph::kernels::JETSPH_SIMD_NS
