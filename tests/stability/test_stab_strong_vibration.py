#!/usr/bin/env python3
"""Stability: the reference jet (cases/jet/quick.toml) with the strongest vibration the suite
supports, A0 = 110 µm = 5x the §7.4 default 22 µm (2.5x the quick case's 44 µm; D20):
a_max = A0 (2π 8.4 kHz)² = 3.1e5 m/s², reservoir pressure swing ρ a L_res ≈ 0.14 MPa. 150 µs from rest
(1.3 periods). At 10x (220 µm) the swing is 9 % of ρ0 c_s² and the density leaves ±10 % (README.md)."""
import stability as st

overrides = ["vibration.amplitude=1.1e-4", "run.end_time=1.5e-4", "run.output_interval=5.0e-5"]
XFAIL = {
    "pair_ff": "fluid particles pair up at the exit and in the young jet (and in the capillary): measured min 0.020 dx; in the no-vibration run 2021 of 6696 fluid particles have a neighbour closer than 0.5 dx at 150 µs, pairs of consecutive ids down to 1e-4 dx (README.md)",
    "in_wall": "fluid particles enter the staircase of the lattice-built wall surface: r up to 1.193 R in the bore (< R + dx: the past-the-first-layer check passes) and fluid emitted by the inflow at r = 1.001 R_res at the buffer interface (README.md)",
    "pair_fw": "fluid particles come within 0.34 dx of wall particles (measured; README.md)",
    "rho_all": "measured at 10 A0 (220 µm): ρ in [892, 1096] kg/m³ at 50 µs; not yet measured at 5 A0 (README.md)",
    "rho_most": "same cause: 98.7 % of the fluid within ±5 % at 50 µs (measured)",
}
st.jet_case("strong_vibration", overrides, 5.5, st.FULL_NOZZLE, xfail=XFAIL)
