/// @file smoothing_kernel.cpp
#include "kernels/common/smoothing_kernel.hpp"

#include <cmath>

namespace jetsph::kernels {

double kernel_w(KernelKind kind, double r, double h) {
  return with_kernel(kind, [&]<KernelKind K>() { return Kernel<K>(h).W(r); });
}
double kernel_dw(KernelKind kind, double r, double h) {
  return with_kernel(kind, [&]<KernelKind K>() { return Kernel<K>(h).dW(r); });
}

double lattice_sum(KernelKind kind, double dx, double h) {
  const double rc = support_in_h * h;
  const int n = static_cast<int>(std::ceil(rc / dx));
  double s = 0;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const double r = dx * std::sqrt(double(i * i + j * j + k * k));
        if (r < rc) s += kernel_w(kind, r, h);
      }
  return s * dx * dx * dx;
}

int lattice_count(double dx, double h) {
  const double rc = support_in_h * h;
  const int n = static_cast<int>(std::ceil(rc / dx));
  int c = 0;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) c += dx * std::sqrt(double(i * i + j * j + k * k)) < rc;
  return c;
}

}  // namespace jetsph::kernels
