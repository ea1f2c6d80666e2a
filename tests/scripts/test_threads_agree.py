#!/usr/bin/env python3
"""OpenMP correctness: every pass writes only its own row (full lists, no atomics), so a run with
1 and with 2 threads must give bit-identical particle fields. Runs the default scene for a few
dozen steps both ways and compares the last snapshots field by field, matched by particle id."""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

source = os.environ["JETSPH_SOURCE_DIR"]
binary = os.environ["JETSPH_BINARY"]
scene = os.path.join(source, "cases", "small", "dam_break.toml")
failures, checked = [], 0


def run(threads, out):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    p = subprocess.run([binary, "run", scene, "--out", out, "--quiet", "--threads", str(threads),
                        "--set", "run.max_steps=40", "--set", "run.output_interval=0.0"],
                       capture_output=True, text=True, env=env, timeout=600)
    if p.returncode != 0:
        sys.exit(f"FAIL: jetsph with {threads} threads exited {p.returncode}\n{p.stdout}\n{p.stderr}")
    snaps = sorted(f for f in os.listdir(out) if f.endswith(".h5"))
    return h5py.File(os.path.join(out, snaps[-1]), "r")


with tempfile.TemporaryDirectory() as tmp:
    a, b = run(1, os.path.join(tmp, "t1")), run(2, os.path.join(tmp, "t2"))
    ia, ib = np.argsort(a["particles/id"][:]), np.argsort(b["particles/id"][:])
    checked += 1
    if not np.array_equal(a["particles/id"][:][ia], b["particles/id"][:][ib]):
        failures.append("the two runs hold different particle ids")
    else:
        for name in sorted(a["particles"].keys()):
            if name not in b["particles"]:
                continue
            checked += 1
            x, y = a["particles"][name][:][ia], b["particles"][name][:][ib]
            if not np.array_equal(x, y):
                diff = np.max(np.abs(x.astype(float) - y.astype(float)))
                failures.append(f"{name}: 1 and 2 threads differ (max |diff| = {diff:.3e})")
    if a.attrs["step"] != b.attrs["step"] or a.attrs["step"] != 40:
        failures.append(f"steps {a.attrs['step']} vs {b.attrs['step']} (want 40)")

for f in failures:
    print("FAIL:", f)
print(f"{checked - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
