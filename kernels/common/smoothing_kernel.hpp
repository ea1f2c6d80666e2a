/// @file smoothing_kernel.hpp
/// Smoothing kernels of physics.md §2, all with support R_c = 3h:
///   cubic spike (E6, E7; default), quintic spline (E8), Wendland C2 with support 3h (E9).
/// Written as templates on the kernel kind so pair loops inline them; `Real` or a SIMD batch type
/// both work as T (only +, -, *, and select-free polynomial algebra on clamped arguments).
#pragma once
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

namespace jetsph::kernels {

enum class KernelKind { cubic_spike, quintic, wendland_c2 };

constexpr std::string_view kernel_name(KernelKind k) {
  return k == KernelKind::cubic_spike ? "cubic_spike"
                                      : (k == KernelKind::quintic ? "quintic" : "wendland_c2");
}

/// Support radius in units of h, the same for every kernel here.
inline constexpr double support_in_h = 3.0;

namespace detail {
/// (x)_+ = max(x, 0). Unqualified `max` after `using std::max` so that a SIMD batch type finds its
/// own overload by ADL (xsimd::max); std::max on a batch does not compile (its operator< returns a
/// batch_bool, not bool).
template <class T>
inline T positive_part(T x) {
  using std::max;
  return max(x, T(0));
}
}  // namespace detail

/// Dimensionless kernel w(q) = W(r, h) h^3 and its derivative w'(q) = W'(r, h) h^4, q = r/h.
/// Valid for any q >= 0 (zero for q >= 3).
template <KernelKind K>
struct KernelShape;

template <>
struct KernelShape<KernelKind::cubic_spike> {
  static constexpr double sigma = 5.0 / (243.0 * std::numbers::pi);  // E6: 6.5496e-3
  template <class T>
  static T w(T q) {
    const T t = detail::positive_part(T(3) - q);
    return T(sigma) * t * t * t;
  }
  template <class T>
  static T dw(T q) {
    const T t = detail::positive_part(T(3) - q);
    return T(-3.0 * sigma) * t * t;
  }
};

template <>
struct KernelShape<KernelKind::quintic> {
  static constexpr double sigma = 1.0 / (120.0 * std::numbers::pi);  // E8
  template <class T>
  static T w(T q) {
    const T a = detail::positive_part(T(3) - q);
    const T b = detail::positive_part(T(2) - q);
    const T c = detail::positive_part(T(1) - q);
    const T a2 = a * a, b2 = b * b, c2 = c * c;
    return T(sigma) * (a2 * a2 * a - T(6) * b2 * b2 * b + T(15) * c2 * c2 * c);
  }
  template <class T>
  static T dw(T q) {
    const T a = detail::positive_part(T(3) - q);
    const T b = detail::positive_part(T(2) - q);
    const T c = detail::positive_part(T(1) - q);
    const T a2 = a * a, b2 = b * b, c2 = c * c;
    return T(-5.0 * sigma) * (a2 * a2 - T(6) * b2 * b2 + T(15) * c2 * c2);
  }
};

template <>
struct KernelShape<KernelKind::wendland_c2> {
  static constexpr double sigma = 7.0 / (18.0 * std::numbers::pi);  // E9
  template <class T>
  static T w(T q) {
    // (3 - q)/3 rather than 1 - q/3: 3 - q is exact, so W(3h) = 0 exactly even where the compiler
    // contracts 1 - q*(1/3) into an FMA (which leaves 5.6e-17 at q = 3 with -march=native).
    const T t = detail::positive_part((T(3) - q) * T(1.0 / 3.0));
    const T t2 = t * t;
    return T(sigma) * t2 * t2 * (T(1) + T(4.0 / 3.0) * q);
  }
  template <class T>
  static T dw(T q) {
    // d/dq [(1 - q/3)^4 (1 + 4q/3)] = -(20/9) q (1 - q/3)^3
    const T t = detail::positive_part((T(3) - q) * T(1.0 / 3.0));
    return T(-20.0 / 9.0 * sigma) * q * t * t * t;
  }
};

/// Kernel of one kind with a fixed h: W(r), W'(r) = dW/dr (<= 0). ∇_i W_ij = W'(r_ij) e_ij.
template <KernelKind K, class T = double>
struct Kernel {
  T h, inv_h, w_scale, dw_scale;  // w_scale = 1/h^3, dw_scale = 1/h^4
  explicit Kernel(double h_)
      : h(T(h_)), inv_h(T(1.0 / h_)), w_scale(T(1.0 / (h_ * h_ * h_))), dw_scale(T(1.0 / (h_ * h_ * h_ * h_))) {}
  T support() const { return T(support_in_h) * h; }
  T W(T r) const { return w_scale * KernelShape<K>::w(r * inv_h); }
  T dW(T r) const { return dw_scale * KernelShape<K>::dw(r * inv_h); }
};

/// Run-time kernel choice dispatched once per pass: `with_kernel(kind, [&]<KernelKind K>() {...})`.
template <class F>
decltype(auto) with_kernel(KernelKind kind, F&& f) {
  switch (kind) {
    case KernelKind::quintic: return f.template operator()<KernelKind::quintic>();
    case KernelKind::wendland_c2: return f.template operator()<KernelKind::wendland_c2>();
    case KernelKind::cubic_spike: break;
  }
  return f.template operator()<KernelKind::cubic_spike>();
}

/// Scalar value and derivative with the kind chosen at run time (set-up code, tests, analysis).
double kernel_w(KernelKind kind, double r, double h);
double kernel_dw(KernelKind kind, double r, double h);

/// Lattice sum S~ = dx^3 sum_j W(|r_j|, h) over the infinite cubic lattice of spacing dx, self
/// included (physics.md §2.1: 1.047449 for the cubic spike at h = dx). The particle mass is
/// m = rho0 dx^3 / S~ so the bulk lattice sits exactly at rho0.
double lattice_sum(KernelKind kind, double dx, double h);

/// Number of sites of that lattice inside the support r < 3h, self included (93 at h = dx: the 92 lattice neighbours of §10 and self).
int lattice_count(double dx, double h);

}  // namespace jetsph::kernels
