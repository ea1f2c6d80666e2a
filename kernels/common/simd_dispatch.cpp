/// @file simd_dispatch.cpp
/// Run-time choice of the SIMD architecture (simd.hpp) and the per-stage `_simd` and front
/// functions. Compiled with the project's base flags; the per-architecture objects are only
/// called after xsimd::available_architectures() confirmed the CPU runs them.
#include "kernels/common/simd.hpp"

#include <stdexcept>
#include <string>

#include <xsimd/config/xsimd_cpuid.hpp>

#include "kernels/density/continuity.hpp"
#include "kernels/density/density_sum.hpp"
#include "kernels/momentum/momentum.hpp"
#include "kernels/surface/surface.hpp"
#include "kernels/walls/wall_extrapolation.hpp"

// Stages with a SIMD version: X(function name, stage struct).
#define JETSPH_SIMD_STAGES(X) \
  X(density_sum, DensitySumStage) \
  X(continuity, ContinuityStage) \
  X(momentum, MomentumStage) \
  X(wall_extrapolation, WallExtrapolationStage) \
  X(colour_matrix, ColourMatrixStage) \
  X(colour_gradient, ColourGradientStage) \
  X(curvature, CurvatureStage) \
  X(curvature_extension, CurvatureExtensionStage)

namespace jetsph::kernels {

#define JETSPH_DECLARE_STAGE(fn, S) \
  void fn(const S::In&, const S::Out&, const PairListView&, const S::Params&);
#if defined(JETSPH_SIMD_HAVE_SSE4_2)
namespace simd_sse4_2 { JETSPH_SIMD_STAGES(JETSPH_DECLARE_STAGE) void release_records(); }
#endif
#if defined(JETSPH_SIMD_HAVE_AVX2)
namespace simd_avx2 { JETSPH_SIMD_STAGES(JETSPH_DECLARE_STAGE) void release_records(); }
#endif
#if defined(JETSPH_SIMD_HAVE_AVX512BW)
namespace simd_avx512bw { JETSPH_SIMD_STAGES(JETSPH_DECLARE_STAGE) void release_records(); }
#endif

std::string_view arch_name(SimdArch a) {
  switch (a) {
    case SimdArch::scalar: return "scalar";
    case SimdArch::sse4_2: return "sse4_2";
    case SimdArch::avx2: return "avx2";
    case SimdArch::avx512bw: return "avx512bw";
    case SimdArch::best: break;
  }
  return "best";
}

std::vector<SimdArch> compiled_archs() {
  std::vector<SimdArch> a{SimdArch::scalar};
#if defined(JETSPH_SIMD_HAVE_SSE4_2)
  a.push_back(SimdArch::sse4_2);
#endif
#if defined(JETSPH_SIMD_HAVE_AVX2)
  a.push_back(SimdArch::avx2);
#endif
#if defined(JETSPH_SIMD_HAVE_AVX512BW)
  a.push_back(SimdArch::avx512bw);
#endif
  return a;
}

bool arch_available(SimdArch a) {
  const auto cpu = xsimd::available_architectures();
  bool compiled = false;
  for (SimdArch c : compiled_archs()) compiled = compiled || c == a;
  if (!compiled) return false;
  switch (a) {
    case SimdArch::scalar: return true;
    case SimdArch::sse4_2: return cpu.sse4_2;
    case SimdArch::avx2: return cpu.fma3_avx2;
    case SimdArch::avx512bw: return cpu.avx512bw;
    case SimdArch::best: break;
  }
  return false;
}

std::vector<SimdArch> available_archs() {
  std::vector<SimdArch> out;
  for (SimdArch a : compiled_archs())
    if (arch_available(a)) out.push_back(a);
  return out;
}

SimdArch best_arch() {
  static const SimdArch best = available_archs().back();
  return best;
}

void release_records() {
  // Only the architectures this CPU runs: code compiled for a wider ISA may use its registers
  // even here. The others never allocated.
  for (SimdArch a : available_archs()) switch (a) {
#if defined(JETSPH_SIMD_HAVE_SSE4_2)
      case SimdArch::sse4_2: simd_sse4_2::release_records(); break;
#endif
#if defined(JETSPH_SIMD_HAVE_AVX2)
      case SimdArch::avx2: simd_avx2::release_records(); break;
#endif
#if defined(JETSPH_SIMD_HAVE_AVX512BW)
      case SimdArch::avx512bw: simd_avx512bw::release_records(); break;
#endif
      default: break;
    }
}

int arch_lanes(SimdArch a) {
  if (a == SimdArch::best) a = best_arch();
  const int bytes = a == SimdArch::avx512bw ? 64 : a == SimdArch::avx2 ? 32 : a == SimdArch::sse4_2 ? 16 : 0;
  return bytes ? bytes / int(sizeof(Real)) : 1;
}

namespace {
[[noreturn]] void unavailable(std::string_view stage, SimdArch a) {
  throw std::invalid_argument(std::string(stage) + ": SIMD architecture " + std::string(arch_name(a)) +
                              " is not compiled in or not supported by this CPU");
}
}  // namespace

#if defined(JETSPH_SIMD_HAVE_SSE4_2)
#define JETSPH_CASE_SSE4_2(fn) case SimdArch::sse4_2: return simd_sse4_2::fn(in, out, list, p);
#else
#define JETSPH_CASE_SSE4_2(fn)
#endif
#if defined(JETSPH_SIMD_HAVE_AVX2)
#define JETSPH_CASE_AVX2(fn) case SimdArch::avx2: return simd_avx2::fn(in, out, list, p);
#else
#define JETSPH_CASE_AVX2(fn)
#endif
#if defined(JETSPH_SIMD_HAVE_AVX512BW)
#define JETSPH_CASE_AVX512BW(fn) case SimdArch::avx512bw: return simd_avx512bw::fn(in, out, list, p);
#else
#define JETSPH_CASE_AVX512BW(fn)
#endif

#define JETSPH_DEFINE_STAGE(fn, S)                                                                 \
  void fn##_simd(const S::In& in, const S::Out& out, const PairListView& list, const S::Params& p, \
                 SimdArch arch) {                                                                  \
    if (arch == SimdArch::best) arch = best_arch();                                                \
    if (!arch_available(arch)) unavailable(S::name, arch);                                         \
    switch (arch) {                                                                                \
      JETSPH_CASE_SSE4_2(fn)                                                                       \
      JETSPH_CASE_AVX2(fn)                                                                         \
      JETSPH_CASE_AVX512BW(fn)                                                                     \
      default: break;                                                                              \
    }                                                                                              \
    return fn##_ref(in, out, list, p); /* scalar fallback */                                      \
  }                                                                                                \
  void fn(const S::In& in, const S::Out& out, const PairListView& list, const S::Params& p,        \
          Backend backend) {                                                                       \
    if (backend == Backend::ref) return fn##_ref(in, out, list, p);                                \
    return fn##_simd(in, out, list, p, SimdArch::best);                                            \
  }
JETSPH_SIMD_STAGES(JETSPH_DEFINE_STAGE)

void surface_force(const SurfaceForceStage::In& in, const SurfaceForceStage::Out& out, const PairListView& list,
                   const SurfaceForceStage::Params& p, Backend) {
  surface_force_ref(in, out, list, p);
}

}  // namespace jetsph::kernels
