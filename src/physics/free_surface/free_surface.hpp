/// @file free_surface.hpp
/// Free-surface geometry and the geometric density correction (physics.md §3.3, §4; passes A–C
/// and step 6 of §8): colour and Bonet–Lok matrix (E17–E18), surface flag (E19), colour gradient,
/// delta function and normal (E20–E22), nearest surface particle (E16), band curvature and its
/// extension (E23–E24), and C_i = 1/(1 − R_i) (E11–E15) written into `corr`.
/// On with a [free_surface] table, and always with [surface_tension] (which reads n̂, δ, κ^F).
#pragma once
#include "kernels/density/density_correction.hpp"
#include "kernels/surface/surface.hpp"
#include "physics/effect.hpp"

namespace jetsph::physics {

class FreeSurface final : public Effect {
 public:
  struct Params {
    kernels::ColourMatrixStage::Params colour;
    kernels::ColourGradientStage::Params gradient;
    kernels::CurvatureStage::Params curvature;
    kernels::CurvatureExtensionStage::Params extension;
    kernels::DensityCorrectionParams correction;
    bool density_correction = true;  // C_i of E11 (else C_i = 1)
    bool curvature_needed = true;    // passes C: surface tension on, or curvature in C_i (D8)
    bool use_curvature_in_correction = true;  // false: planar C_i (k = 0)
    bool cap_correction = false;     // §3.3 safeguard: C_i Σ W_ij <= S~/dx³
  };
  explicit FreeSurface(const Params& p) : p_(p) {}
  static std::unique_ptr<Effect> from_scene(scene::Scene& scene, const Model& model);

  std::string_view name() const override { return "free_surface"; }
  void before_density(StepContext& ctx) override;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

}  // namespace jetsph::physics
