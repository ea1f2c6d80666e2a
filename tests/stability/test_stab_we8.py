#!/usr/bin/env python3
"""Stability: the viscous, slow end of the paper's range, We = 8.3, Oh = 0.65 (D = 150 µm, ρ = 1000,
σ = 0.072: v_ref = 1.996 m/s, μ = 0.0675 Pa s; README.md). cases/jet/quick.toml with every speed
scaled by 1.996/5.5 (geometry.nozzle.v_ref, inflow.flow_rate = π R² v_ref, fluid.v_ref = 2 v_ref,
ramp 100 µs · 5.5/1.996, F = 8.4 kHz · 1.996/5.5) and c_s = 22 m/s: 5 v_max = 20 m/s, raised to
E4's surface-tension term √(σ/(h ρ0 δ)) = 21.9 m/s (κ_max = 1/h), which dominates at this speed.
End time 150 µs · 5.5/1.996 = 413 µs (the reference start-up in convective units)."""
import stability as st

s = 1.996 / 5.5
overrides = [
    "geometry.nozzle.v_ref=1.996", "fluid.v_ref=3.992", "fluid.sound_speed=22.0", "fluid.mu=0.0675",
    f"inflow.flow_rate={9.7193e-8 * s:.6g}", f"inflow.ramp_time={1.0e-4 / s:.6g}",
    f"vibration.frequency={8400.0 * s:.6g}",
    f"run.end_time={1.5e-4 / s:.6g}", f"run.output_interval={0.5e-4 / s:.6g}",
]
XFAIL = {}
st.jet_case("We8", overrides, 1.996, st.FULL_NOZZLE, xfail=XFAIL)
