#!/usr/bin/env python3
"""Verlet skin sweep of the whole step: runs `jetsph run SCENE --set domain.verlet_skin=S` for a
fixed number of steps, interleaving the skins within each repetition (so that the load of a shared
machine spreads over all of them), and prints the medians of particle-steps/s (the run's own
figure: steps x particles / wall of the stepping loop), the neighbour-stage share and the steps per
rebuild, as a markdown table, with each skin's ratio to the default 0.3 dx.
A case that is a checkpoint (CKPT.h5:STEPS) is continued with `jetsph restart CKPT --set
domain.verlet_skin=S` for STEPS steps instead: a developed state (the quick jet at 1.2 ms, say),
not the start-up, whose lists and rebuild interval are not those of the run that matters.
Usage: skin_sweep.py BUILD_DIR --threads 2 --reps 3 [--skins 0.1,0.2,0.3,0.4,0.5]
       [--case cases/dambreak/dambreak.toml:20] [--case out/checkpoints/ckpt_000021206.h5:600]"""
import argparse, os, re, statistics, subprocess, tempfile

import h5py

ap = argparse.ArgumentParser()
ap.add_argument("build")
ap.add_argument("--threads", type=int, default=2)
ap.add_argument("--reps", type=int, default=3)
ap.add_argument("--skins", default="0.1,0.2,0.3,0.4,0.5")
ap.add_argument("--case", action="append", default=None, help="SCENE:STEPS")
a = ap.parse_args()
cases = a.case or ["cases/dambreak/dambreak.toml:20", "cases/jet/quick.toml:40"]
skins = [float(s) for s in a.skins.split(",")]
binary = os.path.join(a.build, "jetsph")


def checkpoint_step(path):
    with h5py.File(path, "r") as f:
        return int(f.attrs["step"])


def run(scene, steps, skin):
    with tempfile.TemporaryDirectory() as out:
        env = dict(os.environ, OMP_NUM_THREADS=str(a.threads))
        common = ["--out", out, "--quiet", "--threads", str(a.threads), "--set", f"domain.verlet_skin={skin}",
                  "--set", "run.end_time=1.0"]
        if scene.endswith(".h5"):
            cmd = [binary, "restart", scene, *common, "--set", f"run.max_steps={checkpoint_step(scene) + steps}",
                   "--set", "checkpoint.at_end=false", "--set", "checkpoint.every_steps=0",
                   "--set", "checkpoint.every_wall_s=0"]
        else:
            cmd = [binary, "run", scene, *common, "--set", f"run.max_steps={steps}", "--set", "output.snapshots=false"]
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, check=True)
    rate = float(re.search(r"^stages \((\d+) steps, [\d.]+ s wall, ([\d.e+]+) particle-steps/s\)", p.stdout, re.M).group(2))
    m = re.search(r"^neighbours\s+([\d.]+)\s+([\d.]+)%\s+(\d+)", p.stdout, re.M)
    return rate, float(m.group(2)), int(m.group(3))


for case in cases:
    scene, steps = case.rsplit(":", 1)
    res = {s: [] for s in skins}
    for _ in range(a.reps):
        for s in skins:
            res[s].append(run(scene, int(steps), s))
    base = statistics.median(r[0] for r in res[0.3]) if 0.3 in res else None
    print(f"\n{scene}, {steps} steps, {a.threads} thread(s), medians of {a.reps} (skins interleaved)")
    print("| skin [dx] | particle-steps/s | vs 0.3 dx | neighbours share | list builds | steps per build |")
    print("|---|---|---|---|---|---|")
    for s in skins:
        rate = statistics.median(r[0] for r in res[s])
        share = statistics.median(r[1] for r in res[s])
        builds = statistics.median(r[2] for r in res[s])
        print(f"| {s:g} | {rate:.3g} | {rate / base:.2f} | {share:.1f} % | {builds:.0f} | {int(steps) / max(builds - 1, 1):.1f} |"
              if base else f"| {s:g} | {rate:.3g} | - | {share:.1f} % | {builds:.0f} | - |")
