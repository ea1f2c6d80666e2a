"""@file test_plot_jet.py
tools/plot_jet.py on a small synthetic output: a snapshot written with h5py (the layout of
io/snapshot: /particles/{position, v, kind, m} and the root attribute time), a breakup.csv and a
summary.json for each of three frequencies. Checks that `run` and `sweep` exit 0 and write the
expected PNG files, each a PNG (signature) of more than 2 kB.
Run by hand: /usr/bin/python3 tests/scripts/test_plot_jet.py
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.environ.get("JETSPH_SOURCE_DIR", os.path.normpath(os.path.join(HERE, "..", "..")))
PLOT = os.path.join(SOURCE, "tools", "plot_jet.py")
PYTHON = os.environ.get("JETSPH_PYTHON", sys.executable)


def synthetic_run(d, f_hz):
    os.makedirs(d)
    dx, D = 15e-6, 150e-6
    # A column with two drops below it, and a ring of wall particles.
    pts, kinds = [], []
    for k in range(-60, 10):
        for i in range(-4, 5):
            for j in range(-4, 5):
                r = math.hypot(i, j) * dx
                z = (k + 0.5) * dx
                in_drop = any(abs(z - zc) < 4 * dx for zc in (-45 * dx, -56 * dx))
                if (r < 5 * dx and k > -30) or (r < 4 * dx and in_drop):
                    pts.append((i * dx, j * dx, z)); kinds.append(0)
                elif r >= 5 * dx and k >= 0:
                    pts.append((i * dx, j * dx, z)); kinds.append(1)
    pos = np.array(pts)
    v = np.zeros_like(pos)
    v[:, 2] = -5.5 * (pos[:, 2] < 0)
    with h5py.File(os.path.join(d, "snap_000000.h5"), "w") as f:
        g = f.create_group("particles")
        g["position"] = pos
        g["v"] = v
        g["kind"] = np.array(kinds, dtype=np.int32)
        g["m"] = np.full(len(pts), 1000 * dx ** 3)
        f.attrs["time"] = 1.0e-3
    t = np.arange(400) * 5e-6
    period = 1 / f_hz if f_hz else 1e-4
    ld = 20 + 2 * np.sin(2 * np.pi * t / period)
    with open(os.path.join(d, "breakup.csv"), "w") as f:
        f.write("t_s,breakup_length_m,breakup_length_over_D,components,drops,satellites,"
                "flying_particles,flying_fragments,nozzle_particles\n")
        for a, b in zip(t, ld):
            f.write(f"{a:.9e},{b * D:.9e},{b:.6f},3,2,0,0,0,1000\n")
    q = math.pi / 4 * D ** 2 * 5.5
    d_th = (6 * q / (math.pi * f_hz)) ** (1 / 3) * 1e6 if f_hz else None
    s = {"schema": "jetsph-summary/1",
         "run": {"wall_s": 10.0, "particle_steps_per_s": 1e6},
         "jet": {"D_m": D, "v_ref_ms": 5.5, "frequency_Hz": f_hz, "We": 63.02, "Oh": 0.0096, "Re": 825},
         "analysis": {"t_exclude_s": 0.5e-3},
         "droplets": {"main_count": 9, "satellite_count": 1, "mean_diameter_um": (d_th or 263) * 0.98,
                      "ci95_um": 4.0},
         "theory": {"diameter_um": d_th, "length_over_D_C0_2p6": 21.24},
         "breakup": {"length_over_D": 20.0, "length_over_D_std": 1.4, "period_s": period,
                     "vibration_period_s": period, "first_time_s": 5.8e-4 + 1e-9 * f_hz}}
    with open(os.path.join(d, "summary.json"), "w") as f:
        json.dump(s, f)


def is_png(path):
    with open(path, "rb") as f:
        head = f.read(8)
    return head == b"\x89PNG\r\n\x1a\n" and os.path.getsize(path) > 2000


def main():
    errors = []
    with tempfile.TemporaryDirectory() as tmp:
        runs = []
        for f_hz in (7000.0, 8400.0, 11000.0):
            d = os.path.join(tmp, f"f{int(f_hz)}")
            synthetic_run(d, f_hz)
            runs.append(d)
        out = os.path.join(tmp, "png")
        cmds = [[PYTHON, PLOT, "run", runs[1], "--out", out],
                [PYTHON, PLOT, "sweep"] + [os.path.join(r, "summary.json") for r in runs] + ["--out", out]]
        for cmd in cmds:
            p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
            if p.returncode != 0:
                errors.append(f"{' '.join(cmd)} exited {p.returncode}\n{p.stdout}\n{p.stderr}")
        for name in ("jet_side_view.png", "breakup_length.png", "fig4_diameter.png", "fig5_breakup_time.png",
                     "fig10_breakup_length.png"):
            path = os.path.join(out, name)
            if not os.path.exists(path):
                errors.append(f"{name} not written")
            elif not is_png(path):
                errors.append(f"{name} is not a non-empty PNG")
    for e in errors:
        print("FAIL:", e)
    print("test_plot_jet:", "FAILED" if errors else "ok")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
