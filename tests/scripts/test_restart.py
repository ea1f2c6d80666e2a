#!/usr/bin/env python3
"""Checkpoint / restart (io/checkpoint.hpp): a restarted run is bitwise identical to an
uninterrupted one (one thread), after
  1. a `stop` file in the output directory (exit 5 after one step, the file removed),
  2. SIGTERM (exit 5, checkpoint of the step after the signal),
  3. SIGKILL inside a checkpoint write (test hook JETSPH_TEST_CHECKPOINT_SLEEP): the previous
     checkpoint stays readable and restartable, the partial NAME.tmp is never a checkpoint,
on cases/small/dam_break.toml (30 steps); and
  4. a periodic checkpoint of cases/jet/quick.toml (inflow + outlet + surface tension +
     vibration; flow rate raised so that buffer particles are promoted within the 40 steps) taken
     at a step where inflow re-seeds are pending, restarted into another output directory (the
     quick jet's continuity density: the checkpoint carries ρ and dρ/dt); the same with the
     summation density E10 + C_i;
  5. the checkpoint of the last step (checkpoint.at_end, quick.toml as written: start at rest,
     inflow ramp, c_s = 55 m/s): a restart with no step left writes the final snapshot of the
     uninterrupted run, derived fields of the last force pass (a_s, v_wall, wsum, ...) included;
  6. a restart may not change the physics (input error);
  7. a restart with another Verlet skin is a valid continuation, not a bitwise one (warning); with
     the checkpointed skin it is bitwise and says nothing.
Final snapshots are compared dataset by dataset, bit for bit, and must have the same step."""
import os
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

source = os.environ["JETSPH_SOURCE_DIR"]
binary = os.environ["JETSPH_BINARY"]
dam = os.path.join(source, "cases", "small", "dam_break.toml")
jet = os.path.join(source, "cases", "jet", "quick.toml")
env = dict(os.environ, OMP_NUM_THREADS="1")
failures, checked = [], 0
DAM = ["--set", "run.max_steps=30", "--set", "run.output_interval=0.0"]
# quick.toml starts at rest with a 100 µs inflow ramp: start flowing, no ramp, so re-seeds are pending early.
JET = ["--set", "run.end_time=1.2e-6", "--set", "inflow.flow_rate=5e-7", "--set", "inflow.ramp_time=0.0", "--set", "fluid.sound_speed=110.0",
       "--set", 'geometry.nozzle.start="flowing"']


def fail(msg):
    failures.append(msg)


def run(args, want=0, extra_env=None):
    p = subprocess.run([binary] + args + ["--quiet", "--threads", "1"], capture_output=True, text=True,
                       env=dict(env, **(extra_env or {})), timeout=600)
    if p.returncode != want:
        sys.exit(f"FAIL: jetsph {' '.join(args)} exited {p.returncode}, want {want}\n{p.stdout}\n{p.stderr}")
    return p


def last_snapshot(out):
    snaps = sorted(f for f in os.listdir(out) if f.startswith("snap_") and f.endswith(".h5"))
    return os.path.join(out, snaps[-1])


def same(ref_file, got_file, what):
    global checked
    checked += 1
    with h5py.File(ref_file, "r") as a, h5py.File(got_file, "r") as b:
        if a.attrs["step"] != b.attrs["step"] or a.attrs["time"] != b.attrs["time"]:
            return fail(f"{what}: final step/time {b.attrs['step']}/{b.attrs['time']!r}, "
                        f"uninterrupted {a.attrs['step']}/{a.attrs['time']!r}")
        for name in sorted(a["particles"].keys()):
            x, y = a["particles"][name][:], b["particles"][name][:]
            if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                d = np.max(np.abs(x.astype(float) - y.astype(float))) if x.shape == y.shape else "shape"
                return fail(f"{what}: dataset {name} differs from the uninterrupted run (max |diff| {d})")


def checkpoints(out):
    d = os.path.join(out, "checkpoints")
    return sorted(f for f in os.listdir(d) if f.endswith(".h5")) if os.path.isdir(d) else []


with tempfile.TemporaryDirectory() as tmp:
    ref = os.path.join(tmp, "ref")
    run(["run", dam, "--out", ref] + DAM)
    ref_final = last_snapshot(ref)

    # 1. stop file present from the start: one step, checkpoint, exit 5, file removed.
    out = os.path.join(tmp, "stopfile")
    os.makedirs(out)
    open(os.path.join(out, "stop"), "w").close()
    run(["run", dam, "--out", out] + DAM, want=5)
    checked += 1
    if os.path.exists(os.path.join(out, "stop")) or checkpoints(out) != ["ckpt_000000001.h5"]:
        fail(f"stop file: want ckpt_000000001.h5 and the stop file removed, got {checkpoints(out)}")
    else:
        run(["restart", os.path.join(out, "checkpoints", "ckpt_000000001.h5")])
        same(ref_final, last_snapshot(out), "stop file + restart")

    # 2. SIGTERM while the step-5 checkpoint is being written (hook: 3 s inside the write): the run
    # finishes it, does step 6, writes the step-6 checkpoint and exits 5.
    out = os.path.join(tmp, "sigterm")
    hook = dict(env, JETSPH_TEST_CHECKPOINT_SLEEP="1:3")
    p = subprocess.Popen([binary, "run", dam, "--out", out, "--quiet", "--threads", "1",
                          "--set", "checkpoint.every_steps=5"] + DAM, env=hook,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    tmpfile = os.path.join(out, "checkpoints", "ckpt_000000005.h5.tmp")
    deadline = time.time() + 120
    while not os.path.exists(tmpfile) and p.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    p.send_signal(signal.SIGTERM)
    so, se = p.communicate(timeout=300)
    checked += 1
    if p.returncode != 5 or checkpoints(out)[-1:] != ["ckpt_000000006.h5"]:
        fail(f"SIGTERM: exit {p.returncode} (want 5), checkpoints {checkpoints(out)} (want ..., step 6)\n{se}")
    else:
        run(["restart", os.path.join(out, "checkpoints", "ckpt_000000006.h5")])
        same(ref_final, last_snapshot(out), "SIGTERM + restart")

    # 3. SIGKILL inside the second checkpoint write (step 10): step 5's stays intact.
    out = os.path.join(tmp, "sigkill")
    hook = dict(env, JETSPH_TEST_CHECKPOINT_SLEEP="2:60")
    p = subprocess.Popen([binary, "run", dam, "--out", out, "--quiet", "--threads", "1",
                          "--set", "checkpoint.every_steps=5"] + DAM, env=hook,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    tmpfile = os.path.join(out, "checkpoints", "ckpt_000000010.h5.tmp")
    deadline = time.time() + 120
    while not os.path.exists(tmpfile) and p.poll() is None and time.time() < deadline:
        time.sleep(0.02)
    time.sleep(0.2)  # well inside the 60 s sleep: particles written, file still open
    p.kill()
    p.wait()
    checked += 1
    good = os.path.join(out, "checkpoints", "ckpt_000000005.h5")
    if p.returncode != -signal.SIGKILL or checkpoints(out) != ["ckpt_000000005.h5"] or not os.path.exists(tmpfile):
        fail(f"SIGKILL: exit {p.returncode}, checkpoints {checkpoints(out)}, tmp present {os.path.exists(tmpfile)}")
    else:
        with h5py.File(good, "r") as f:  # readable, complete
            checked += 1
            if f.attrs["step"] != 5 or "state" not in f or f["particles/r_x"].shape[0] != f["particles"].attrs["n_local"]:
                fail("SIGKILL: the previous checkpoint is incomplete")
        run(["restart", good])
        same(ref_final, last_snapshot(out), "SIGKILL during a write + restart from the previous one")
        checked += 1
        if os.path.exists(tmpfile):
            fail("restart left the partial checkpoint NAME.tmp in place")

    # 4. jet: inflow re-seeds pending at step 21 (promotions since the last rebuild), outlet,
    # surface tension, vibration phase; restart into another directory; keep = 1. quick.toml's
    # continuity density, whose ρ is state (the checkpoint carries ρ and dρ/dt of the last pass);
    # again with the summation density (no dρ/dt).
    summation = ["--set", 'fluid.density="summation"', "--set", "fluid.tension_limit=0.0"]
    for tag, extra in (("jet", []), ("jet, summation density", summation)):
        ref = os.path.join(tmp, "jet_ref" + str(len(extra)))
        run(["run", jet, "--out", ref, "--set", "checkpoint.every_steps=21", "--set", "checkpoint.keep=1"] + JET + extra)
        checked += 1
        ck = os.path.join(ref, "checkpoints", "ckpt_000000021.h5")
        if checkpoints(ref) != ["ckpt_000000021.h5"]:
            fail(f"{tag}: keep = 1 should leave ckpt_000000021.h5 only, got {checkpoints(ref)}")
            continue
        with h5py.File(ck, "r") as f:
            pending = f["effects/inflow/pending_seeds"].shape[0] // 5
            checked += 1
            if pending == 0:
                fail(f"{tag}: no inflow re-seed pending at step 21: the test no longer covers that state")
            checked += 1
            if ("drho" in f["particles"]) != (not extra):
                fail(f"{tag}: drho in the checkpoint: {'drho' in f['particles']}, expected {not extra}")
        out = os.path.join(tmp, "jet_restart" + str(len(extra)))
        run(["restart", ck, "--out", out])
        same(last_snapshot(ref), last_snapshot(out), f"{tag} (inflow, outlet, surface tension) restart")

    # 5. checkpoint at the end, restart with nothing left to do.
    ref = os.path.join(tmp, "jet_end")
    run(["run", jet, "--out", ref, "--set", "run.end_time=6.0e-7", "--set", "checkpoint.at_end=true"])
    checked += 1
    if not checkpoints(ref):
        fail("jet at_end: no checkpoint written at the end")
    else:
        out = os.path.join(tmp, "jet_end_restart")
        run(["restart", os.path.join(ref, "checkpoints", checkpoints(ref)[-1]), "--out", out])
        same(last_snapshot(ref), last_snapshot(out), "restart from the checkpoint of the last step")

    # 6. a restart may not change the physics.
    p = run(["restart", ck, "--out", os.path.join(tmp, "bad"), "--set", "fluid.mu=2e-3"], want=2)
    checked += 1
    if "may change only" not in p.stderr:
        fail(f"restart --set fluid.mu: want an input error naming the allowed keys, got {p.stderr}")

    # 7. a restart may change the Verlet skin (perf/locality/skin_sweep.py): the run goes on with the
    # new list radius, says it is not a bitwise continuation, and stays at round-off distance from
    # the uninterrupted run over these few steps.
    ref = os.path.join(tmp, "jet_ref0")  # case 4's continuity jet and its step-21 checkpoint
    ck = os.path.join(ref, "checkpoints", "ckpt_000000021.h5")
    # The checkpointed run's own skin (quick.toml: the default 0.3 dx) is no change: no warning,
    # and the continuation stays bitwise.
    out = os.path.join(tmp, "skin_same")
    p = run(["restart", ck, "--out", out, "--set", "domain.verlet_skin=0.3"])
    checked += 1
    if "not bitwise identical" in p.stderr:
        fail(f"restart --set domain.verlet_skin=0.3 (the checkpointed skin): unexpected warning {p.stderr!r}")
    same(last_snapshot(ref), last_snapshot(out), "restart with the checkpointed Verlet skin")
    out = os.path.join(tmp, "skin")
    p = run(["restart", ck, "--out", out, "--set", "domain.verlet_skin=0.15"])
    checked += 1
    if "not bitwise identical" not in p.stderr or "skin = 2.25e-06 m" not in p.stdout:
        fail(f"restart --set domain.verlet_skin=0.15: want the not-bitwise warning and skin = 0.15 dx in the "
             f"header, got {p.stderr!r}, {p.stdout[:400]!r}")
    checked += 1
    with h5py.File(os.path.join(ref, "checkpoints", "ckpt_000000021.h5"), "r") as c:
        id_max = int(c["particles/id"][:].max())  # ids given after the checkpoint follow the storage order
    with h5py.File(last_snapshot(ref), "r") as a, h5py.File(last_snapshot(out), "r") as b:
        def old_positions(f):
            ids = f["particles/id"][:]
            keep = ids <= id_max
            return ids[keep][np.argsort(ids[keep])], f["particles/r"][:][keep][np.argsort(ids[keep])]
        (ia, ra), (ib, rb) = old_positions(a), old_positions(b)
        if a.attrs["step"] != b.attrs["step"] or not np.array_equal(ia, ib):
            fail(f"skin restart: step {b.attrs['step']} / {len(ib)} particles of the checkpoint, "
                 f"want {a.attrs['step']} / {len(ia)}")
        # Measured 2.8e-12 m after 25 steps in double: round-off, grown through the discrete choices of
        # the step (E19's flag with hysteresis, the tension cap); a wrong list would move particles by
        # ~dx. In float a coordinate's own rounding is ~1e-10 m (5.8e-11 m measured): 64 ulps of the
        # largest |r| there (≈ 5e-4 dx), still far below a wrong list's dx.
        elif (d := np.max(np.abs(ra.astype(float) - rb.astype(float)))) > (
                1e-6 * 1.5e-5 if a.attrs["precision"] == "double"
                else 64 * np.finfo(np.float32).eps * float(np.max(np.abs(ra)))):
            fail(f"skin restart: positions differ by {d:.3g} m from the uninterrupted run")

for f in failures:
    print("FAIL:", f)
print(f"{checked - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
