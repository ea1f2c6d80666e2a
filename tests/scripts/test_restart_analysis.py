#!/usr/bin/env python3
"""Checkpoint / restart of the on-the-fly jet analysis (analysis/jet_monitor.hpp, RunStats in
analysis/summary.hpp): a restarted run of cases/jet/quick.toml with its [analysis] table writes the
same breakup.csv, droplets.csv, exit_flux.csv and mass_budget.csv (byte for byte), the same
summary.json (wall-time fields excepted; steps and particle-steps accumulate over the segments) and a
bitwise identical final snapshot as an uninterrupted run (one thread), when
  A. restarted from a periodic checkpoint (step 21) into ANOTHER output directory (the monitor
     rewrites its files there from the checkpointed state);
  B. restarted from that checkpoint into a copy of the complete output directory (the situation of
     a run killed after its checkpoint: the files already hold rows past it, which must not be
     duplicated);
  C. stopped by SIGTERM (exit 5, checkpoint of step 22) and restarted in the same directory.
Analysis settings that exercise the tracker within the 39 steps: link_factor 0.9 < 1 makes every
fluid particle its own component and n_min = 1 each of them a drop (≈ 10⁴ tracked drops), a fixed
station and the exit plane 2.5 µm below a lattice layer of the capillary, so that particles cross
both before and after the checkpoint (measurements and exit flux on both sides), t_exclude = 0.2 µs
(the tracker starts before the checkpoint), a census every 0.1 µs."""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py

source = os.environ["JETSPH_SOURCE_DIR"]
binary = os.environ["JETSPH_BINARY"]
jet = os.path.join(source, "cases", "jet", "quick.toml")
env = dict(os.environ, OMP_NUM_THREADS="1")
SET = ["run.end_time=1.2e-6", "inflow.flow_rate=5e-7", "inflow.ramp_time=0.0", "fluid.sound_speed=110.0", 'geometry.nozzle.start="flowing"',
       "checkpoint.every_steps=21",
       "analysis.sample_interval=1e-7", "analysis.t_exclude=2e-7", "analysis.link_factor=0.9",
       "analysis.n_min=1", 'analysis.station="fixed"', "analysis.station_z=1.55e-4", "analysis.z_exit=1.7e-4"]
ARGS = [a for s in SET for a in ("--set", s)]
CSV = ["breakup.csv", "droplets.csv", "exit_flux.csv", "mass_budget.csv"]
WALL = {"wall_s", "particle_steps_per_s"}
failures, checked = [], 0


def fail(msg):
    failures.append(msg)


def run(args, want=0):
    p = subprocess.run([binary] + args + ["--quiet", "--threads", "1"], capture_output=True, text=True, env=env,
                       timeout=300)
    if p.returncode != want:
        sys.exit(f"FAIL: jetsph {' '.join(args)} exited {p.returncode}, want {want}\n{p.stdout}\n{p.stderr}")
    return p


def read(path):
    with open(path, "rb") as f:
        return f.read()


def last_snapshot(out):
    return os.path.join(out, sorted(f for f in os.listdir(out) if f.startswith("snap_") and f.endswith(".h5"))[-1])


def compare(ref, out, what):
    """Every analysis file, the summary (wall fields excepted) and the final snapshot of out vs ref."""
    global checked
    for name in CSV:
        checked += 1
        a, b = read(os.path.join(ref, name)), read(os.path.join(out, name))
        if a != b:
            la, lb = a.decode().splitlines(), b.decode().splitlines()
            k = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
            fail(f"{what}: {name} differs ({len(lb)} lines, uninterrupted {len(la)}), first at line {k + 1}:\n"
                 f"  got  {lb[k] if k < len(lb) else '<none>'}\n  want {la[k] if k < len(la) else '<none>'}")
    sa = json.load(open(os.path.join(ref, "summary.json")))
    sb = json.load(open(os.path.join(out, "summary.json")))
    for section in sa:
        if section == "schema":
            continue
        for key, value in sa[section].items():
            checked += 1
            if key not in WALL and sb.get(section, {}).get(key) != value:
                fail(f"{what}: summary {section}.{key} = {sb.get(section, {}).get(key)!r}, uninterrupted {value!r}")
    checked += 1
    with h5py.File(last_snapshot(ref), "r") as a, h5py.File(last_snapshot(out), "r") as b:
        if a.attrs["step"] != b.attrs["step"] or a.attrs["time"] != b.attrs["time"]:
            return fail(f"{what}: final step {b.attrs['step']}, uninterrupted {a.attrs['step']}")
        for name in sorted(a["particles"].keys()):
            if a["particles"][name][:].tobytes() != b["particles"][name][:].tobytes():
                return fail(f"{what}: final snapshot dataset {name} differs from the uninterrupted run")
    return sb


with tempfile.TemporaryDirectory() as tmp:
    ref = os.path.join(tmp, "ref")
    run(["run", jet, "--out", ref, "--set", "checkpoint.keep=1"] + ARGS)
    ck = os.path.join(ref, "checkpoints", "ckpt_000000021.h5")
    summary = json.load(open(os.path.join(ref, "summary.json")))
    # The test covers what it says: drops measured before and after the checkpoint, flux on both sides.
    with h5py.File(ck, "r") as f:
        g = f["components/jet_monitor"]
        t_ck = f.attrs["time"]
        n_tracks = g["tracker_track_serial"].shape[0] if g["has_tracker"][0] else 0
        n_meas = g["tracker_measurement_ints"].shape[0] // 4 if g["has_tracker"][0] else 0
        vol_ck = g["flux_volume"][-1]
        wall_ck = f["components/run_stats/wall_s"][0]
    checked += 1
    if not (n_tracks > 1000 and 0 < n_meas < summary["droplets"]["measured_count"]):
        fail(f"coverage: {n_tracks} tracks, {n_meas} drops measured at the checkpoint, "
             f"{summary['droplets']['measured_count']} at the end: want > 1000 and some on either side")
    flux = [line.split(",") for line in read(os.path.join(ref, "exit_flux.csv")).decode().splitlines()[1:]]
    checked += 1
    if not (0 < vol_ck < float(flux[-1][1])):
        fail(f"coverage: exit-flux volume {vol_ck} at the checkpoint, {flux[-1][1]} at the end")

    # A. another output directory.
    out = os.path.join(tmp, "other")
    run(["restart", ck, "--out", out])
    sb = compare(ref, out, "restart into another directory")
    checked += 1
    if sb and not sb["run"]["wall_s"] > wall_ck:
        fail(f"run.wall_s {sb['run']['wall_s']} of the restarted run does not include the {wall_ck} s "
             "before the checkpoint")

    # B. a copy of the complete directory: rows past the checkpoint already there.
    out = os.path.join(tmp, "copy")
    shutil.copytree(ref, out)
    run(["restart", os.path.join(out, "checkpoints", "ckpt_000000021.h5"), "--out", out])
    compare(ref, out, "restart into a directory with rows past the checkpoint")

    # C. SIGTERM during the step-21 checkpoint write (test hook, 3 s): checkpoint of step 22, exit 5;
    # restart in the same directory (the checkpoint's out_dir).
    out = os.path.join(tmp, "sigterm")
    p = subprocess.Popen([binary, "run", jet, "--out", out, "--quiet", "--threads", "1"] + ARGS,
                         env=dict(env, JETSPH_TEST_CHECKPOINT_SLEEP="1:3"),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    tmpfile = os.path.join(out, "checkpoints", "ckpt_000000021.h5.tmp")
    deadline = time.time() + 120
    while not os.path.exists(tmpfile) and p.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    p.send_signal(signal.SIGTERM)
    so, se = p.communicate(timeout=300)
    ck22 = os.path.join(out, "checkpoints", "ckpt_000000022.h5")
    checked += 1
    if p.returncode != 5 or not os.path.exists(ck22):
        fail(f"SIGTERM: exit {p.returncode} (want 5), step-22 checkpoint present: {os.path.exists(ck22)}\n{se}")
    else:
        run(["restart", ck22])
        compare(ref, out, "SIGTERM + restart in the same directory")

print(f"{checked} checks")
if failures:
    print("FAIL:\n" + "\n".join(failures))
    sys.exit(1)
print("OK")
