#!/usr/bin/env python3
"""Stability: the reference jet (cases/jet/quick.toml, We = 63, v_ref = 5.5 m/s) without vibration
(vibration.amplitude = 0), 150 µs from rest (100 µs inflow ramp; the head ≈ 3 D below the exit).
Without vibration the reservoir only feeds the capillary, so it is cut to 1 D (half the particles)."""
import stability as st

overrides = ["vibration.amplitude=0.0", "run.end_time=1.5e-4", "run.output_interval=5.0e-5"]
XFAIL = {}
st.jet_case("novib", overrides, 5.5, st.SHORT_NOZZLE, xfail=XFAIL, reservoir_short=True)
