#!/usr/bin/env python3
"""perf/accuracy_cost/accuracy_cost.py, the parts that decide the study's numbers, on synthetic data
(no simulation): the damped-cosine fit recovers a known (ω, β) from a noisy signal sampled like the
drop runs; the drop-fit acceptance rejects a signal that is not a damped cosine; the Pareto front
keeps exactly the non-dominated runs; the one-factor-at-a-time overrides change one setting only;
the jet measure reads summary.json and rejects runs with too few main drops."""
import json
import math
import os
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np

source = os.environ.get("JETSPH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(source, "perf", "accuracy_cost"))
import accuracy_cost as ac  # noqa: E402

failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)


# 1. Fit: ω = 3.1e4, β = 4.2e3 (theory guesses 10 % / 20 % off), 116 samples every 4 µs, 3 % noise.
rng = np.random.default_rng(1)
t = np.arange(116) * 4e-6
s = np.exp(-4.2e3 * t) * (3e-10 * np.cos(3.1e4 * t) + 1e-10 * np.sin(3.1e4 * t)) - 2e-11
s += 3e-3 * 3e-10 * rng.standard_normal(t.size) * 10
om, be, rms, amp = ac.damped_cosine_fit(t, s, 3.4e4, 5.0e3)
check(abs(om / 3.1e4 - 1) < 5e-3, f"fit omega {om} vs 3.1e4")
check(abs(be / 4.2e3 - 1) < 0.05, f"fit beta {be} vs 4.2e3")
check(abs(amp / math.hypot(3e-10, 1e-10) - 1) < 0.02, f"fit amplitude {amp}")
rec = {"case": "drop", "status": "ok", "fit_rms_over_amp": rms / amp, "periods": t[-1] * om / (2 * math.pi),
       "value": om, "theory": 3.4e4}
check(ac.validity(rec) == "ok", f"a clean damped cosine was rejected: {ac.validity(rec)}")

# 2. Noise only: the acceptance must reject it.
noise = 1e-10 * rng.standard_normal(t.size)
om, be, rms, amp = ac.damped_cosine_fit(t, noise, 3.4e4, 5.0e3)
rec = {"case": "drop", "status": "ok", "fit_rms_over_amp": rms / amp, "periods": t[-1] * om / (2 * math.pi),
       "value": om, "theory": 3.4e4}
check(ac.validity(rec) != "ok", "pure noise was accepted as an oscillation")

# 3. Pareto front on (cost, |error|).
runs = [("a", 1, 10), ("b", 2, 5), ("c", 3, 6), ("d", 4, 1), ("e", 4, 2), ("f", 0.5, -12), ("g", 5, 1)]
recs = [{"setting": n, "cpu_s": c, "err_pct": e, "status": "ok"} for n, c, e in runs]
recs.append({"setting": "x", "cpu_s": 0.1, "err_pct": 0.0, "status": "failed rc=3"})
front = ac.pareto(recs, "cpu_s")
check(front == {"a", "b", "d", "f"}, f"front {sorted(front)} != a, b, d, f")

# 4. One factor at a time: every non-baseline setting differs from the baseline in one override
#    (the time-step factor scales the four time_step factors together; a ladder step may add geometry).
for quick in (True, False):
    for st in ac.settings(quick):
        case = ac.CASES[st.case]
        base = set(ac.overrides(ac.Setting(st.case, "baseline", "baseline", ""), case, 10.0))
        mine = set(ac.overrides(st, case, 10.0))
        diff = {o.split("=")[0] for o in mine ^ base}
        if st.factor in ("baseline", "precision", "repeat"):
            check(not diff, f"{st.case}/{st.name} changes {diff}")
        elif st.factor == "time-step factor":
            check(diff == {f"time_step.{k}" for k in ac.TS_KEYS}, f"{st.case}/{st.name} changes {diff}")
        else:
            check(len(diff) == 1 or st.factor == "resolution", f"{st.case}/{st.name} changes {diff}")
    names = [(s.case, s.name) for s in ac.settings(quick)]
    check(len(names) == len(set(names)), "duplicate setting names")

# 5. Jet: the measure reads the run's summary.json; a run with too few main drops has no error figure.
with tempfile.TemporaryDirectory() as d:
    summ = {"droplets": {"mean_diameter_um": 270.0, "ci95_um": 3.0, "main_count": 9, "satellite_count": 20},
            "theory": {"diameter_um": 280.0}, "breakup": {"length_over_D": 16.5, "period_rel_error_pct": 2.0}}
    (Path(d) / "summary.json").write_text(json.dumps(summ))
    m = ac.measure_jet(Path(d), 1.5e-5)
    check(abs(m["err_pct"] - 100 * (270 / 280 - 1)) < 1e-12, f"jet error {m['err_pct']}")
    rec = {"case": "jet", "status": "ok", **m}
    check(ac.validity(rec) == "ok", f"a 9-drop jet was rejected: {ac.validity(rec)}")
    rec["main_count"] = ac.JET_MIN_DROPS - 1
    check(ac.validity(rec) != "ok", "a jet with too few main drops was accepted")
    summ["droplets"]["mean_diameter_um"] = None
    (Path(d) / "summary.json").write_text(json.dumps(summ))
    try:
        ac.measure_jet(Path(d), 1.5e-5)
        check(False, "a jet without main drops was measured")
    except RuntimeError:
        pass
check({s.name for s in ac.settings(True) if s.case == "jet"} == set(ac.CASES["jet"].only),
      "the jet runs other settings than Case.only")
# 6. The jet's resolution rung moves the lattice-bound values the way quick.toml's own are set:
#    jet_layout at the scene's dx gives the scene's values.
scene = tomllib.loads((Path(source) / "cases" / "jet" / "quick.toml").read_text())
mine = dict(o.split("=", 1) for o in ac.jet_layout(scene["domain"]["spacing"]))
want = {"domain.lo": scene["domain"]["lo"], "domain.hi": scene["domain"]["hi"],
        "inflow.interface_z": scene["inflow"]["interface_z"], "outlet.z_max": scene["outlet"]["z_max"],
        "outlet.layer": scene["outlet"]["layer"]}
for k, v in want.items():
    got = json.loads(mine[k]) if k.startswith("domain") else float(mine[k])
    ok = np.allclose(got, v, rtol=1e-9, atol=0) if isinstance(v, list) else abs(got - v) <= 1e-9 * abs(v)
    check(ok, f"jet_layout({scene['domain']['spacing']}) {k} = {mine[k]}, quick.toml has {v}")

if failures:
    print("\n".join(failures))
    sys.exit(1)
print("accuracy_cost: fit, acceptance, Pareto front, one-factor-at-a-time overrides and the jet measure ok")
