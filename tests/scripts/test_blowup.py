#!/usr/bin/env python3
"""Blow-up diagnosis (Simulation::check_state, the dt-collapse test): a scene made to blow up
(cases/small/dam_break.toml at dx = 1 mm with g = 10^4 m/s^2 and c_s = 2 m/s: the column is
crushed, a fluid density passes 1.5 rho0 within ~15 steps) must stop with exit 3 and a report
naming the check, the stage, the particle (id, kind, position, velocity, density), its
neighbours, time and step; write blowup_<step>.h5 (snapshot layout, every field) and
blowup_report.txt; and leave the last good checkpoint in place (and restartable: it blows up
again at the same step). The same scene with run.dt_collapse = 0.9 stops on the time-step check.

The density floor holds only where the support is filled: a fragment of 8 particles (a cube of
2 x 2 x 2 sites, the Tait EOS's uncapped tension pulling it together from 0.41 rho0 to 0.57 rho0 in 1 ms)
reaches a bulk-like kernel sum (> S~/(2 dx^3)) while far below a 0.3 bound; it is spray, not a
blow-up, and the run must go on (the quick jet at 7 kHz stopped on such a clump before the support
was counted in particles). The floor itself still fires on a filled support (the dam break with a
0.1 % bound stops at step 0)."""
import os
import re
import subprocess
import sys
import tempfile

import h5py
import numpy as np

source = os.environ["JETSPH_SOURCE_DIR"]
binary = os.environ["JETSPH_BINARY"]
scene = os.path.join(source, "cases", "small", "dam_break.toml")
env = dict(os.environ, OMP_NUM_THREADS="1")
BAD = ["--set", "domain.spacing=1.0e-3", "--set", "gravity.g=[0.0, 0.0, -1.0e4]", "--set", "fluid.sound_speed=2.0",
       "--set", "run.max_steps=1000", "--set", "run.output_interval=0.0", "--quiet", "--threads", "1"]
failures, checked = [], 0


def check(cond, msg):
    global checked
    checked += 1
    if not cond:
        failures.append(msg)


def run(args):
    return subprocess.run([binary] + args, capture_output=True, text=True, env=env, timeout=300)


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "bad")
    p = run(["run", scene, "--out", out, "--set", "checkpoint.every_steps=5"] + BAD)
    check(p.returncode == 3, f"exit {p.returncode}, want 3 (RunError)\n{p.stderr}")
    m = re.search(r"blow-up at step (\d+) t = (\S+) s", p.stderr)
    check(m is not None, f"no 'blow-up at step N t = T s' in the report:\n{p.stderr}")
    for needle in ["density above rho0", "detected after the force pass", "particle id", "(fluid)", "position",
                   "velocity", "density", "neighbours in the list", "nearest: id", "diagnostic snapshot",
                   "last good checkpoint"]:
        check(needle in p.stderr, f"report lacks '{needle}':\n{p.stderr}")
    if m:
        step = int(m.group(1))
        diag = os.path.join(out, f"blowup_{step:09d}.h5")
        report = os.path.join(out, "blowup_report.txt")
        check(os.path.exists(diag), f"no diagnostic snapshot {diag}: {os.listdir(out)}")
        check(os.path.exists(report), "no blowup_report.txt")
        if os.path.exists(report):
            text = open(report).read()
            rows = re.findall(r"^\s+(\d+)\s+(fluid|wall|buffer)\s+(\S+)", text, re.M)
            check(len(rows) > 10, f"the report's neighbour table has {len(rows)} rows")
            d = [float(r[2]) for r in rows]
            check(d == sorted(d), "neighbours not sorted by distance")
        pid = int(re.search(r"particle id (\d+)", p.stderr).group(1))
        if os.path.exists(diag):
            with h5py.File(diag, "r") as f, h5py.File(os.path.join(out, "snap_000000.h5"), "r") as s0:
                check(f.attrs["step"] == step, f"diagnostic snapshot step {f.attrs['step']}, report {step}")
                check(set(s0["particles"].keys()) <= set(f["particles"].keys()),
                      "diagnostic snapshot lacks datasets of a snapshot")
                ids = f["particles/id"][:]
                k = np.nonzero(ids == pid)[0]
                check(len(k) == 1 and f["particles/rho"][k[0]] > 1500.0,
                      "the reported particle is not in the diagnostic snapshot with rho > 1.5 rho0")
        ckdir = os.path.join(out, "checkpoints")
        cks = sorted(os.listdir(ckdir)) if os.path.isdir(ckdir) else []
        want = f"ckpt_{(step // 5) * 5:09d}.h5"
        check(cks and cks[-1] == want, f"last good checkpoint {want} expected, have {cks}")
        if cks:
            r = run(["restart", os.path.join(ckdir, cks[-1]), "--quiet"])
            m2 = re.search(r"blow-up at step (\d+)", r.stderr)
            check(r.returncode == 3 and m2 and int(m2.group(1)) == step,
                  f"restart from the last good checkpoint: exit {r.returncode}, want the same blow-up at step {step}")

    out = os.path.join(tmp, "dt")
    p = run(["run", scene, "--out", out, "--set", "run.dt_collapse=0.9"] + BAD)
    check(p.returncode == 3 and "time-step collapse" in p.stderr and "detected after the time-step computation" in p.stderr,
          f"dt collapse: exit {p.returncode}\n{p.stderr}")

    # The floor does fire where the support is filled: with a 0.1 % bound the dam break's first
    # force pass has particles under the free surface (89 listed neighbours, rho ~ 940 kg/m^3) below
    # it; a filled-support test that never held would let them (and a stretched bulk) through.
    out = os.path.join(tmp, "floor")
    p = run(["run", scene, "--out", out, "--set", "run.density_bound=0.001", "--set", "run.max_steps=5",
             "--set", "run.output_interval=0.0", "--quiet", "--threads", "1"])
    check(p.returncode == 3 and "with a filled support" in p.stderr and "at step 0 " in p.stderr,
          f"density floor on a filled support: exit {p.returncode}, want 3 at step 0\n{p.stderr}")

    out = os.path.join(tmp, "fragment")
    frag = os.path.join(tmp, "fragment.toml")
    with open(frag, "w") as f:
        f.write("""[run]
end_time = 1.0e-3
output_interval = 0.0
density_bound = 0.3
[domain]
spacing = 1.0e-3
lo = [-5.0e-3, -5.0e-3, -5.0e-3]
hi = [5.0e-3, 5.0e-3, 5.0e-3]
[fluid]
v_ref = 0.1
length_ref = 1.0e-3
[[geometry.block]]
kind = "fluid"
shape = "sphere"
center = [0.0, 0.0, 0.0]
radius = 1.01e-3
""")
    p = run(["run", frag, "--out", out, "--quiet", "--threads", "1"])
    check(p.returncode == 0, f"8-particle fragment: exit {p.returncode}, want 0\n{p.stderr}")
    snaps = sorted(s for s in os.listdir(out) if s.startswith("snap_")) if os.path.isdir(out) else []
    if snaps:
        with h5py.File(os.path.join(out, snaps[-1]), "r") as f:
            rho, wsum = f["particles/rho"][:], f["particles/wsum"][:]
        half_bulk = 0.5 * 1.047449 / 1.0e-9  # S~ of the cubic spike at h = dx over 2 dx^3
        check(len(rho) == 8 and rho.max() < 700.0 and wsum.min() > half_bulk,
              f"fragment at the end: {len(rho)} particles, rho {rho}, kernel sum {wsum} (want rho < 700, "
              f"sum > {half_bulk:.4g}: a filled support by the kernel sum)")
    else:
        check(False, f"8-particle fragment wrote no snapshot: {os.listdir(out) if os.path.isdir(out) else out}")

for f in failures:
    print("FAIL:", f)
print(f"{checked - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
