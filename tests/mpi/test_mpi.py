#!/usr/bin/env python3
"""MPI decomposition (label mpi, MPI build only): a static drop, the quick jet (inflow, outlet,
walls, vibration, gravity) and the periodic Rayleigh–Plateau column run with 1, 2, 3 and 4 ranks
(mpirun --oversubscribe, 1 thread each) for a few dozen steps. Checks:
- the same particle set and fields after N steps, matched by id: Real fields within
  RTOL * max|field| (RTOL = 1e-12 in double; the rows are summed in id order and E16 ties go by
  position, so in practice every field is bitwise equal — integers are compared exactly);
- the mass budget closes (|initial + added - removed - now| / initial <= 1e-12) on every layout;
- parallel HDF5: the snapshot written by 3 ranks has the layout of the 1-rank one (datasets, shapes,
  types, attributes, polyvertex 0..N-1), equal datasets after sorting by id, and the same series.xmf.
"""
import os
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
    "rayleigh_plateau": ("cases/validation/rayleigh_plateau/rayleigh_plateau.toml", ["run.max_steps=15"]),
}
failures = []


def run(scene, sets, ranks, out):
    cmd = [mpiexec, "--oversubscribe", "-np", str(ranks), binary, "run", os.path.join(source, scene), "--out", out,
           "--quiet", "--threads", "1", "--set", "run.output_interval=0.0",
           "--set", "decomposition.rows_by_id=true"]  # 1 rank sums in the order N ranks do
    for s in sets:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="PASSIVE")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=300)
    if p.returncode != 0:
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

if failures:
    print("FAIL:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("OK: 1, 2, 3 and 4 ranks agree")
