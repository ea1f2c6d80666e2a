/// @file vibration.hpp
/// Sinusoidal vibration of the reservoir (physics.md E5, paper eq. 16): a_v(t) = A0 (2πF)² sin(2πF t)
/// along the flow direction e_f = (0, 0, −1), on fluid particles inside the reservoir only
/// (z >= region_z_min; walls are fixed, buffer particles are prescribed). Table [vibration].
#pragma once
#include "physics/effect.hpp"

namespace jetsph::physics {

class Vibration final : public Effect {
 public:
  struct Params {
    double amplitude = 2.2e-5;   // A0 [m] (D20, §7.4)
    double frequency = 8400.0;   // F [Hz]
    double region_z_min = 0.0;   // reservoir: fluid with z >= this [m]
    double phase = 0.0;          // [rad] added to 2πF t
  };
  explicit Vibration(const Params& p) : p_(p) {}
  static std::unique_ptr<Effect> from_scene(scene::Scene& scene, const Model& model);

  std::string_view name() const override { return "vibration"; }
  double max_body_acceleration() const override;
  void add_body_acceleration(BodyAcceleration& b, double t) const override;
  /// a_v(t) of E5 [m s^-2].
  double acceleration(double t) const;
  const Params& params() const { return p_; }

 private:
  Params p_;
};

}  // namespace jetsph::physics
