#!/usr/bin/env python3
"""MPI decomposition (label mpi, MPI build only): a static drop, the quick jet (inflow, outlet,
walls, vibration, gravity, the continuity density, whose ρ is state that migrates; again with the
paper's summation density E10 + C_i) and
the periodic Rayleigh–Plateau column run with 1, 2, 3 and 4 ranks (mpirun --oversubscribe, 1
thread each) for a few dozen steps. Checks:
- the same particle set and fields after N steps, matched by id: Real fields within
  RTOL * max|field| (RTOL = 1e-12 in double; the rows are summed in id order and E16 ties go by
  position, so in practice every field is bitwise equal — integers are compared exactly);
- the mass budget closes (|initial + added - removed - now| / initial <= 1e-12) on every layout;
- parallel HDF5: the snapshot written by 3 ranks has the layout of the 1-rank one (datasets, shapes,
  types, attributes, polyvertex 0..N-1), equal datasets after sorting by id, and the same series.xmf.
Jet analysis and checkpoints with several ranks (the quick jet with [analysis], flowing start, no
ramp, c_s 110, 39 steps; settings of tests/scripts/test_restart_analysis.py: every fluid particle
its own drop, so that ≈ 10⁴ drops cross slab cuts and the station; and once with the default link
1.5 dx, where the whole jet, cut into 3 slabs, must stay one component):
- 1 and 3 ranks write the same breakup.csv, droplets.csv and exit_flux.csv (byte for byte), the
  same mass_budget.csv (counts exact, masses within 1e-12: the budget is a sum over ranks) and the
  same summary.json (every analysis section; of "run" the global counts steps, particle_steps,
  particles, n_fluid and t_final);
- the at_end checkpoint of 2 ranks holds the global particle-step count of the summary;
- the checkpoint of step 21 written by 2 ranks (collectively, rows in id order) holds the same
  datasets as the one written by 3 ranks (budget sums within 1e-12, wall time excepted) and, after
  sorting by id, as the 1-rank one;
- that 2-rank checkpoint restarts on 1 and on 3 ranks and reaches the final snapshot of the
  uninterrupted 1-rank run (every dataset compared after sorting by id, within RTOL; in practice
  bitwise) and its analysis files;
- with the default link 1.5 dx (a shorter run) a stop file stops 3 ranks at one step (exit 5, one
  checkpoint), which restarts on 2 ranks to the final snapshot and analysis files of 1 rank, the
  jet staying one component (breakup.csv) although it spans the slabs.
"""
import os
import json
import re
import subprocess
import sys
import tempfile

import h5py
import numpy as np

source = os.environ["JETSPH_SOURCE_DIR"]
binary = os.environ["JETSPH_BINARY"]
mpiexec = os.environ.get("JETSPH_MPIEXEC", "mpirun")
RTOL = 1e-12
CLOSURE = 1e-12
cases = {
    "static_drop": ("cases/validation/static_drop/static_drop.toml", ["run.max_steps=30"]),
    "quick_jet": ("cases/jet/quick.toml", ["run.max_steps=30"]),
    "quick_jet_summation": ("cases/jet/quick.toml", ["run.max_steps=30", 'fluid.density="summation"', "fluid.tension_limit=0.0"]),
    "rayleigh_plateau": ("cases/validation/rayleigh_plateau/rayleigh_plateau.toml", ["run.max_steps=15"]),
}
failures = []


def run(scene, sets, ranks, out, restart=None, want=0):
    if restart:
        cmd = [mpiexec, "--oversubscribe", "-np", str(ranks), binary, "restart", restart, "--out", out, "--quiet"]
    else:
        cmd = [mpiexec, "--oversubscribe", "-np", str(ranks), binary, "run", os.path.join(source, scene), "--out",
               out, "--quiet", "--threads", "1", "--set", "run.output_interval=0.0",
               "--set", "decomposition.rows_by_id=true"]  # 1 rank sums in the order N ranks do
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    if p.returncode == want and want != 0:
        return None
    if p.returncode != want:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {p.returncode}\n{p.stdout}\n{p.stderr}")
    m = re.search(r"mass budget .*\(closure ([-+0-9.e]+)\)", p.stdout)
    if not m:
        sys.exit(f"FAIL: no mass budget line in\n{p.stdout}")
    closure = float(m.group(1))
    if not abs(closure) <= CLOSURE:
        failures.append(f"{scene} ranks {ranks}: mass budget closure {closure}")
    m = re.search(r"ranks +(\d+) x", p.stdout)
    if not m or int(m.group(1)) != ranks:
        failures.append(f"{scene}: the banner does not show {ranks} ranks")
    snaps = sorted(f for f in os.listdir(out) if f.endswith(".h5"))
    return os.path.join(out, snaps[-1])


def by_id(path):
    with h5py.File(path, "r") as f:
        g = f["particles"]
        order = np.argsort(g["id"][...], kind="stable")
        return {k: g[k][...][order] for k in g if k != "position"}, float(f.attrs["time"])


def compare(tag, ref, other):
    """Every dataset of two snapshots, matched by id."""
    a, ta = by_id(ref)
    b, tb = by_id(other)
    if not np.array_equal(a["id"], b["id"]):
        failures.append(f"{tag}: different particle sets ({len(a['id'])} vs {len(b['id'])})")
        return
    if ta != tb:
        failures.append(f"{tag}: time {ta!r} vs {tb!r}")
    worst = 0.0
    for k in sorted(set(a) | set(b)):
        if k not in a or k not in b:
            failures.append(f"{tag}: dataset {k} only in one file")
            continue
        x, y = a[k], b[k]
        if np.issubdtype(x.dtype, np.integer):
            if not np.array_equal(x, y):
                failures.append(f"{tag}: {k} differs in {int(np.count_nonzero(x != y))} entries")
            continue
        scale = float(np.max(np.abs(x))) if x.size else 0.0
        rel = float(np.max(np.abs(x - y))) / (scale + 1e-300) if x.size else 0.0
        worst = max(worst, rel)
        if not rel <= RTOL:
            failures.append(f"{tag}: {k} differs by {rel:.3e} of max|{k}|")
    print(f"{tag}: {len(a['id'])} particles, worst relative field difference {worst:.3e}")


def layout(path):
    def describe(f):
        items = {}
        f.visititems(lambda name, obj: items.__setitem__(
            name, (obj.shape, str(obj.dtype)) if isinstance(obj, h5py.Dataset) else "group"))
        return items
    with h5py.File(path, "r") as f:
        attrs = {k: f.attrs[k] for k in ("time", "step", "n_particles", "precision")}
        poly = f["xdmf/polyvertex"][...]
        return describe(f), attrs, poly


with tempfile.TemporaryDirectory() as tmp:
    for name, (scene, sets) in cases.items():
        ref = run(scene, sets, 1, os.path.join(tmp, f"{name}_1"))
        for ranks in (2, 3, 4):
            out = os.path.join(tmp, f"{name}_{ranks}")
            compare(f"{name} {ranks} ranks vs 1", ref, run(scene, sets, ranks, out))
    # Parallel HDF5: 3 ranks' collective file against the serial one.
    one, three = os.path.join(tmp, "static_drop_1"), os.path.join(tmp, "static_drop_3")
    for snap in sorted(f for f in os.listdir(one) if f.endswith(".h5")):
        l1, l3 = layout(os.path.join(one, snap)), layout(os.path.join(three, snap))
        if l1[0] != l3[0]:
            failures.append(f"{snap}: datasets/shapes/types differ between 1 and 3 ranks")
        if {k: str(v) for k, v in l1[1].items()} != {k: str(v) for k, v in l3[1].items()}:
            failures.append(f"{snap}: attributes {l1[1]} vs {l3[1]}")
        if not np.array_equal(l3[2], np.arange(len(l3[2]))):
            failures.append(f"{snap}: polyvertex of the 3-rank file is not 0..N-1")
        compare(f"{snap} written by 3 ranks vs 1", os.path.join(one, snap), os.path.join(three, snap))
    with open(os.path.join(one, "series.xmf")) as f1, open(os.path.join(three, "series.xmf")) as f3:
        if f1.read() != f3.read():
            failures.append("series.xmf differs between 1 and 3 ranks")


# ---- jet analysis and checkpoints with several ranks -------------------------------------------------
JET = "cases/jet/quick.toml"
JET_SET = ["run.end_time=1.2e-6", "inflow.flow_rate=5e-7", "inflow.ramp_time=0.0", "fluid.sound_speed=110.0",
           'geometry.nozzle.start="flowing"', "checkpoint.every_steps=21", "checkpoint.keep=2",
           "checkpoint.at_end=true",
           "analysis.sample_interval=1e-7", "analysis.t_exclude=2e-7", 'analysis.station="fixed"',
           "analysis.station_z=1.55e-4", "analysis.z_exit=1.7e-4"]
DROPS = ["analysis.link_factor=0.9", "analysis.n_min=1"]  # every fluid particle its own drop
EXACT_CSV = ["breakup.csv", "droplets.csv", "exit_flux.csv"]
CKPT = "ckpt_000000021.h5"


def read(path):
    with open(path, "rb") as f:
        return f.read()


def compare_analysis(tag, ref, out):
    for name in EXACT_CSV:
        a, b = read(os.path.join(ref, name)), read(os.path.join(out, name))
        if a != b:
            la, lb = a.decode().splitlines(), b.decode().splitlines()
            k = next((i for i, (x, y) in enumerate(zip(la, lb)) if x != y), min(len(la), len(lb)))
            failures.append(f"{tag}: {name} differs ({len(lb)} vs {len(la)} lines), first at line {k + 1}: "
                            f"{lb[k] if k < len(lb) else '<none>'} vs {la[k] if k < len(la) else '<none>'}")
    # mass_budget.csv: t, n_fluid, fluid_mass, initial, added, removed, n_added, n_removed, closure.
    ra = [line.split(",") for line in read(os.path.join(ref, "mass_budget.csv")).decode().splitlines()[1:]]
    rb = [line.split(",") for line in read(os.path.join(out, "mass_budget.csv")).decode().splitlines()[1:]]
    if len(ra) != len(rb):
        failures.append(f"{tag}: mass_budget.csv has {len(rb)} rows vs {len(ra)}")
    for x, y in zip(ra, rb):
        if [x[k] for k in (0, 1, 6, 7)] != [y[k] for k in (0, 1, 6, 7)] or any(
                abs(float(x[k]) - float(y[k])) > 1e-12 * abs(float(x[3])) for k in (2, 3, 4, 5)):
            failures.append(f"{tag}: mass_budget.csv row {y} vs {x}")
            break
    sa = json.load(open(os.path.join(ref, "summary.json")))
    sb = json.load(open(os.path.join(out, "summary.json")))
    # Every analysis section exactly; of "run" the global counts (wall times and round-off sums not).
    for section in sa:
        if section == "schema":
            continue
        keys = ("steps", "particle_steps", "particles", "n_fluid", "t_final") if section == "run" else sa[section]
        diff = {k: (sb.get(section, {}).get(k), sa[section].get(k)) for k in keys
                if sb.get(section, {}).get(k) != sa[section].get(k)}
        if diff:
            failures.append(f"{tag}: summary.json {section} differs (got, want): {diff}")
    return sa


def checkpoint_by_id(path):
    """Every dataset of a checkpoint (particles sorted by id) and the root attributes."""
    out = {}
    with h5py.File(path, "r") as f:
        order = np.argsort(f["particles/id"][...], kind="stable")
        f.visititems(lambda name, obj: out.__setitem__(
            name, obj[...][order] if name.startswith("particles/") else obj[...])
            if isinstance(obj, h5py.Dataset) else None)
        return out, {k: f.attrs[k] for k in f.attrs}


def compare_checkpoints(tag, ref, other):
    a, aa = checkpoint_by_id(ref)
    b, ab = checkpoint_by_id(other)
    if sorted(a) != sorted(b):
        failures.append(f"{tag}: datasets {sorted(set(a) ^ set(b))} in one checkpoint only")
        return
    for k in a:
        if k == "components/run_stats/wall_s":
            continue
        x, y = a[k], b[k]
        if x.shape != y.shape or x.dtype != y.dtype:
            failures.append(f"{tag}: {k} shape/type {y.shape} {y.dtype} vs {x.shape} {x.dtype}")
        elif k == "effects/inflow/pending_seeds":  # one rank keeps its order, several sort the rows
            if not np.array_equal(np.unique(x.reshape(-1, 5), axis=0), np.unique(y.reshape(-1, 5), axis=0)):
                failures.append(f"{tag}: {k} differs")
        elif (k.startswith("state/budget_") or k == "components/jet_monitor/budget_values") and \
                np.issubdtype(x.dtype, np.floating):  # sums over ranks
            if not np.all(np.abs(x - y) <= 1e-12 * np.abs(x)):
                failures.append(f"{tag}: {k} = {y} vs {x}")
        elif x.tobytes() != y.tobytes():
            failures.append(f"{tag}: {k} differs")
    for k in ("time", "step", "scene_text", "scene_overrides", "precision", "format_version"):
        if str(aa.get(k)) != str(ab.get(k)):
            failures.append(f"{tag}: attribute {k} differs")


with tempfile.TemporaryDirectory() as tmp:
    d = {n: os.path.join(tmp, f"jet_{n}") for n in (1, 2, 3)}
    for n in (1, 2, 3):
        run(JET, JET_SET + DROPS, n, d[n])
    summary = compare_analysis("jet analysis 3 ranks vs 1", d[1], d[3])
    compare_analysis("jet analysis 2 ranks vs 1", d[1], d[2])
    if not summary["droplets"]["measured_count"] > 20:
        failures.append(f"coverage: only {summary['droplets']['measured_count']} drops measured")
    last_snapshot = os.path.join(d[1], sorted(f for f in os.listdir(d[1]) if f.startswith("snap_"))[-1])
    compare("jet with analysis 3 ranks vs 1", last_snapshot, os.path.join(d[3], os.path.basename(last_snapshot)))
    ck = {n: os.path.join(d[n], "checkpoints", CKPT) for n in (1, 2, 3)}
    with h5py.File(ck[2], "r") as f:
        ids = f["particles/id"][...]
        if f["particles"].attrs["order"] != "id" or not np.all(np.diff(ids) > 0):
            failures.append("the 2-rank checkpoint's rows are not in ascending id")
        if int(f.attrs["ranks"]) != 2:
            failures.append("the 2-rank checkpoint does not say ranks = 2")
    end = os.path.join(d[2], "checkpoints", sorted(os.listdir(os.path.join(d[2], "checkpoints")))[-1])
    with h5py.File(end, "r") as f:  # written after the summary's sums: still the global count
        got = float(f["components/run_stats/particle_steps"][0])
        if got != summary["run"]["particle_steps"] or end.endswith(CKPT):
            failures.append(f"at_end checkpoint {os.path.basename(end)} of 2 ranks: particle_steps {got}, "
                            f"1 rank's summary {summary['run']['particle_steps']}")
    compare_checkpoints("checkpoint 3 ranks vs 2", ck[2], ck[3])
    compare_checkpoints("checkpoint 1 rank vs 2 (sorted by id)", ck[2], ck[1])
    for n in (1, 3):
        out = os.path.join(tmp, f"restart_2_on_{n}")
        run(None, [], n, out, restart=ck[2])
        compare(f"2-rank checkpoint restarted on {n} rank(s) vs uninterrupted 1 rank", last_snapshot,
                os.path.join(out, os.path.basename(last_snapshot)))
        compare_analysis(f"analysis of the 2-rank checkpoint restarted on {n} rank(s)", d[1], out)
    # Default link 1.5 dx (a shorter run): the jet, cut into 3 slabs, must stay one component. A stop
    # file stops all 3 ranks at the first step; 2 ranks finish the run, which must equal 1 rank's.
    link_set = [x for x in JET_SET if not x.startswith(("run.end_time", "checkpoint.every_steps"))] + [
        "run.end_time=0.6e-6", "checkpoint.every_steps=0"]
    link_1 = os.path.join(tmp, "link_1")
    run(JET, link_set, 1, link_1)
    out = os.path.join(tmp, "stop")
    os.makedirs(out)
    open(os.path.join(out, "stop"), "w").close()
    run(JET, link_set, 3, out, want=5)
    cks = sorted(os.listdir(os.path.join(out, "checkpoints")))
    if cks != ["ckpt_000000001.h5"] or os.path.exists(os.path.join(out, "stop")):
        failures.append(f"stop file on 3 ranks: checkpoints {cks} (want step 1 only), stop file removed: "
                        f"{not os.path.exists(os.path.join(out, 'stop'))}")
    else:
        run(None, [], 2, out, restart=os.path.join(out, "checkpoints", cks[0]))
        snap = sorted(f for f in os.listdir(link_1) if f.startswith("snap_"))[-1]
        compare("link 1.5 dx: stopped on 3 ranks, restarted on 2 vs 1 rank", os.path.join(link_1, snap),
                os.path.join(out, snap))
        compare_analysis("link 1.5 dx: analysis stopped on 3 ranks, restarted on 2 vs 1 rank", link_1, out)
        rows = [line.split(",") for line in read(os.path.join(out, "breakup.csv")).decode().splitlines()[1:]]
        if len(rows) < 5 or any(int(r[3]) != 1 for r in rows):
            failures.append(f"link 1.5 dx on 3/2 ranks: components {[r[3] for r in rows]}, want 1 (the jet)")

if failures:
    print("FAIL:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("OK: 1, 2, 3 and 4 ranks agree; jet analysis and checkpoints agree on any rank layout")
