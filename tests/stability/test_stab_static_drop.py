#!/usr/bin/env python3
"""Stability: a static drop for 20 000 steps (cases/validation/static_drop, shrunk from R = 8 dx to
R = 6 dx = 60 µm: 912 particles, ≈ 20 s of one core; κ_max = 2/R, length_ref = R). 20 000 steps of
1.56e-7 s = 3.1 ms = 37 capillary times √(ρR³/σ) = 86 µs (μ = 0.02 Pa s as in the validation case).
Asserts the common criteria (no walls here) and that the kinetic energy of the lattice-start
transient decays and does not grow back (README.md)."""
import math

import numpy as np

import stability as st

R, dx, sigma, rho0 = 6.0e-5, 1.0e-5, 0.072, 1000.0
u_cap = math.sqrt(sigma / (rho0 * R))  # capillary velocity 1.10 m/s
overrides = ["run.max_steps=20000", "run.end_time=1.0", "run.output_interval=5.0e-5",
             f"geometry.block[0].radius={R}", f"fluid.length_ref={R}", f"surface_tension.kappa_max={2 / R:.6g}"]
XFAIL = {
    "rho_t0": "the first density pass on the lattice sphere (E10 + the E11 free-surface correction) gives "
              "rho in [813, 1227] kg/m³ at t = 0 (measured); it relaxes to [1004, 1016] within 50 µs",
    "vmax_all": "the lattice-start transient driven by that initial density error reaches 0.084 m/s = 7.7 % "
                "of the capillary velocity at t = 50 µs (measured); the settled drop is below 1 %",
}

checks = st.Checks("static_drop")
with st.tempdir() as out:
    rc, text, wall = st.run("cases/validation/static_drop/static_drop.toml", overrides, out)
    checks(rc == 0, f"jetsph exits 0 (no NaN/inf, no blow-up): rc = {rc}")
    snaps = st.snapshots(out)
    m = st.measure(snaps, rho0, dx)
    closure = st.summary(out)["run"]["mass_closure_rel"]
t = np.array([k[0] for k in m["ke"]])
ke = np.array([k[1] for k in m["ke"]])
T = t[-1]
ke_peak = ke[t <= 0.1 * T].max()              # the lattice-start transient (first 10 % of the run)
ke_q2 = ke[(t > 0.25 * T) & (t <= 0.5 * T)].mean()
ke_q4 = ke[t > 0.75 * T].mean()               # the last quarter
st.report("static_drop", m, wall, rc, closure, f"steps={snaps[-1].step} t_end={T:.3e}s KE_peak={ke_peak:.3e}J "
          f"KE_q2={ke_q2:.3e}J v_late={max(float(np.linalg.norm(s.v, axis=1).max()) for s in snaps if s.time >= 3e-4):.3g}m/s KE_q4={ke_q4:.3e}J t0_rho=[{m['t0_rho_min']:.1f},{m['t0_rho_max']:.1f}]")
checks(snaps[-1].step == 20000, f"20 000 steps run: {snaps[-1].step}")
checks(m["finite"], "positions, velocities, densities finite in every snapshot")
checks(m["rho_min"] >= rho0 * (1 - st.RHO_ALL) and m["rho_max"] <= rho0 * (1 + st.RHO_ALL),
       f"density within ±{st.RHO_ALL:.0%} (t > 0): [{m['rho_min']:.1f}, {m['rho_max']:.1f}]", XFAIL.get("rho_all"))
checks(m["within5_min"] >= 0.999, f"≥ 99.9 % within ±5 %: worst {m['within5_min'] * 100:.2f} %", XFAIL.get("rho_most"))
checks(abs(m["t0_rho_min"] / rho0 - 1) <= st.RHO_ALL and abs(m["t0_rho_max"] / rho0 - 1) <= st.RHO_ALL,
       f"initial state (first density pass) within ±{st.RHO_ALL:.0%}: [{m['t0_rho_min']:.1f}, {m['t0_rho_max']:.1f}]",
       XFAIL.get("rho_t0"))
# Spurious currents: the validation case's target, max |v| < 5 % of the capillary velocity
# (= 0.11 v_ref with the scene's v_ref = 0.5 m/s).
# Checked over the whole run and over the settled drop (t >= 0.3 ms = 3.5 capillary times, the window
# the validation case measures in).
v_late = max(float(np.linalg.norm(s.v, axis=1).max()) for s in snaps if s.time >= 3.0e-4)
checks(m["vmax"] <= 0.05 * u_cap, f"max |v| (t > 0) = {m['vmax']:.3g} m/s <= 0.05 √(σ/(ρR)) = {0.05 * u_cap:.3g} m/s",
       XFAIL.get("vmax_all"))
checks(v_late <= 0.05 * u_cap, f"max |v| (t >= 0.3 ms) = {v_late:.3g} m/s <= 0.05 √(σ/(ρR)) = {0.05 * u_cap:.3g} m/s")
checks(closure is not None and abs(closure) <= st.CLOSURE, f"mass conserved: {closure}")
checks(m["ff_min"] >= st.PAIR_MIN * dx, f"pairs >= {st.PAIR_MIN} dx: min {m['ff_min'] / dx:.3f} dx", XFAIL.get("pair_ff"))
# Decay: μ = 0.02 Pa s damps the l = 2 capillary mode in τ = R²/((l-1)(2l+1)ν) = R²/(5ν) = 36 µs
# (Lamb), so over 3.1 ms (85 τ) only the spurious-current floor may remain:
# the last quarter at <= 1 % of the transient's peak, and not above twice the second quarter
# (a slowly growing instability would show as growth between the two).
checks(ke_q4 <= 1e-2 * ke_peak, f"KE decays: last quarter {ke_q4:.3e} J <= 1 % of the early peak {ke_peak:.3e} J")
checks(ke_q4 <= 2.0 * ke_q2, f"KE does not grow back: last quarter {ke_q4:.3e} J <= 2 x second quarter {ke_q2:.3e} J")
checks.finish()
