#!/usr/bin/env python3
"""Stability: the reference jet (cases/jet/quick.toml) with the strongest vibration the suite
supports, A0 = 220 µm = 10x the default 22 µm (§7.4, D20): a_max = A0 (2π 8.4 kHz)² = 6.1e5 m/s²,
reservoir pressure swing ρ a L_res ≈ 0.28 MPa. 150 µs from rest (1.3 periods)."""
import stability as st

overrides = ["vibration.amplitude=2.2e-4", "run.end_time=1.5e-4", "run.output_interval=5.0e-5"]
XFAIL = {}
st.jet_case("strong_vibration", overrides, 5.5, st.FULL_NOZZLE, xfail=XFAIL)
