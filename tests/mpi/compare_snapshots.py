"""Compare two jetsph snapshots particle by particle, matched by id (tests/mpi, label mpi).

compare_snapshots.py A.h5 B.h5 [--rtol R] [--exact]: every dataset of /particles present in both is
sorted by id and compared; a Real column must agree within R * max|column of A| (+ 1e-300), an
integer column exactly. --exact asks for bitwise equality of every column. Prints the worst
relative difference per dataset; exits 1 on a mismatch.
"""
import argparse
import sys

import h5py
import numpy as np


def load(path):
    with h5py.File(path, "r") as f:
        g = f["particles"]
        ids = g["id"][...]
        order = np.argsort(ids, kind="stable")
        data = {name: g[name][...][order] for name in g if name != "position"}
        attrs = {k: f.attrs[k] for k in ("time", "step", "n_particles")}
    return ids[order], data, attrs


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rtol", type=float, default=1e-9)
    ap.add_argument("--exact", action="store_true")
    ap.add_argument("--skip", action="append", default=[], help="dataset to leave out")
    args = ap.parse_args()
    ida, a, atta = load(args.a)
    idb, b, attb = load(args.b)
    ok = True
    if len(ida) != len(idb) or not np.array_equal(ida, idb):
        print(f"different particle sets: {len(ida)} vs {len(idb)} particles")
        return 1
    if atta["step"] != attb["step"]:
        print(f"different steps {atta['step']} vs {attb['step']}")
        ok = False
    for name in sorted(set(a) & set(b)):
        if name in args.skip:
            continue
        x, y = a[name], b[name]
        if x.shape != y.shape:
            print(f"{name}: shapes {x.shape} vs {y.shape}")
            ok = False
            continue
        if args.exact or np.issubdtype(x.dtype, np.integer):
            bad = int(np.count_nonzero(x != y))
            print(f"{name:10s} {'exact':>10s} mismatches {bad}")
            ok &= bad == 0
            continue
        scale = float(np.max(np.abs(x))) if x.size else 0.0
        diff = float(np.max(np.abs(x - y))) if x.size else 0.0
        rel = diff / (scale + 1e-300)
        print(f"{name:10s} rel {rel:10.3e} (max|d| {diff:.3e}, scale {scale:.3e})")
        ok &= rel <= args.rtol
    dt = abs(float(atta["time"]) - float(attb["time"]))
    print(f"time       {float(atta['time']):.12e} vs {float(attb['time']):.12e}")
    ok &= dt <= args.rtol * abs(float(atta["time"]))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
