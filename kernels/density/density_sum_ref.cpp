/// @file density_sum_ref.cpp
/// Scalar double-precision reference of DensitySumStage (E10).
#include <cmath>

#include "kernels/density/density_sum.hpp"

namespace jetsph::kernels {

void density_sum_ref(const DensitySumStage::In& in, const DensitySumStage::Out& out,
                     const PairListView& list, const DensitySumStage::Params& p) {
  with_kernel(p.kernel, [&]<KernelKind K>() {
    const Kernel<K> W(p.h);
    const double rc2 = W.support() * W.support();
    const double self = W.W(0.0);
#pragma omp parallel for schedule(static, row_chunk)
    for (Index i = 0; i < list.n_rows; ++i) {
      if (in.kind[i] != static_cast<std::int32_t>(Kind::fluid)) {
        out.wsum[i] = Real(0);
        continue;
      }
      double sum = self;  // E10: self included
      for (Index k = list.offsets[i]; k < list.offsets[i + 1]; ++k) {
        const Index j = list.neighbour(i, k);
        const double dx = double(in.x[i]) - in.x[j], dy = double(in.y[i]) - in.y[j],
                     dz = double(in.z[i]) - in.z[j];
        const double r2 = dx * dx + dy * dy + dz * dz;
        if (r2 < rc2) sum += W.W(std::sqrt(r2));
      }
      out.wsum[i] = Real(sum);
    }
  });
}

}  // namespace jetsph::kernels
