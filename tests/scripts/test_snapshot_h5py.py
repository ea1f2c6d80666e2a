"""@file test_snapshot_h5py.py
Runs `jetsph run cases/small/dam_break.toml` (shortened with --set run.end_time) and reads what
it wrote with h5py, independently of jetsph's own reader: every DIR/snap_*.h5 has the core
datasets with the right shapes and types, finite values, unique ids and the root attributes;
DIR/series.xmf (parsed with xml.etree) lists every snapshot in time order, and each of its
DataItems names an existing file and dataset whose shape and number type match.

Environment (set by ctest): JETSPH_BINARY (the jetsph executable), JETSPH_SOURCE_DIR.
Run by hand:  JETSPH_BINARY=build/release/jetsph JETSPH_SOURCE_DIR=. /usr/bin/python3 THIS_FILE
Check an existing output directory instead of running:  /usr/bin/python3 THIS_FILE --dir OUT
"""
import argparse
import glob
import os
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

import h5py
import numpy as np

END_TIME = "0.01"  # s: two output intervals of dam_break.toml, so three snapshots
CORE = {  # dataset -> (columns or None for 1-D, numpy kind)
    "position": (3, "f"), "r": (3, "f"), "v": (3, "f"), "m": (None, "f"),
    "rho": (None, "f"), "p": (None, "f"), "kind": (None, "i"), "id": (None, "i"),
}
ROOT_ATTRIBUTES = ("time", "step", "n_particles", "precision", "scene_text", "scene_path",
                   "git_hash", "version")

errors = []


def check(condition, message):
    if not condition:
        errors.append(message)
    return condition


def run_jetsph(out_dir):
    binary = os.environ.get("JETSPH_BINARY")
    source = os.environ.get("JETSPH_SOURCE_DIR")
    if not binary or not source:
        sys.exit("test_snapshot_h5py: set JETSPH_BINARY and JETSPH_SOURCE_DIR (ctest does)")
    scene = os.path.join(source, "cases", "small", "dam_break.toml")
    cmd = [binary, "run", scene, "--out", out_dir, "--quiet", "--set", f"run.end_time={END_TIME}"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=550)
    if proc.returncode != 0:
        sys.exit(f"test_snapshot_h5py: {' '.join(cmd)} exited with {proc.returncode}\n"
                 f"--- stdout\n{proc.stdout}\n--- stderr\n{proc.stderr}")


def check_snapshot(path):
    """Returns (time, step) of one snapshot after checking its datasets and attributes."""
    name = os.path.basename(path)
    with h5py.File(path, "r") as f:
        for key in ROOT_ATTRIBUTES:
            check(key in f.attrs, f"{name}: root attribute '{key}' missing")
        for key in ("precision", "scene_text", "git_hash", "scene_path", "version"):
            if key in f.attrs:
                check(isinstance(f.attrs[key], str), f"{name}: attribute '{key}' is not a str")
        check(len(f.attrs.get("scene_text", "")) > 0, f"{name}: scene_text is empty")
        n = int(f.attrs.get("n_particles", -1))
        real = np.float64 if f.attrs.get("precision") == "double" else np.float32
        check(n > 0, f"{name}: n_particles = {n}")
        if not check("particles" in f, f"{name}: no /particles group"):
            return None
        group = f["particles"]
        for dset, (cols, kind) in CORE.items():
            if not check(dset in group, f"{name}: /particles/{dset} missing"):
                continue
            d = group[dset]
            shape = (n,) if cols is None else (n, cols)
            check(d.shape == shape,
                  f"{name}: /particles/{dset} has shape {d.shape}, expected {shape}")
            check(d.dtype.kind == kind, f"{name}: /particles/{dset} has dtype {d.dtype}")
            if kind == "f":
                check(d.dtype == real,
                      f"{name}: /particles/{dset} is {d.dtype}, precision says {real}")
        for dset, d in group.items():
            if isinstance(d, h5py.Dataset) and d.dtype.kind == "f":
                check(np.isfinite(d[...]).all(), f"{name}: /particles/{dset} has non-finite values")
        if "id" in group and "kind" in group:
            ids = group["id"][...]
            check(group["id"].dtype == np.int64, f"{name}: id is {group['id'].dtype}, not int64")
            check(group["kind"].dtype == np.int32, f"{name}: kind is {group['kind'].dtype}")
            check(np.unique(ids).size == ids.size, f"{name}: particle ids are not unique")
            check(np.isin(group["kind"][...], (0, 1, 2)).all(), f"{name}: kind outside 0, 1, 2")
        if "position" in group and "r" in group:
            check(np.array_equal(group["position"][...], group["r"][...]),
                  f"{name}: /particles/position differs from /particles/r")
        return float(f.attrs.get("time", np.nan)), int(f.attrs.get("step", -1))


def check_data_item(out_dir, grid_name, item, expect_rows):
    """A DataItem "file.h5:/path": the file and dataset exist, shape and number type match."""
    ref = (item.text or "").strip()
    if not check(item.get("Format") == "HDF" and ":" in ref,
                 f"{grid_name}: DataItem '{ref}' is not HDF"):
        return
    file_name, dset = ref.split(":", 1)
    path = os.path.join(out_dir, file_name)
    if not check(os.path.isfile(path), f"{grid_name}: '{file_name}' does not exist"):
        return
    dims = tuple(int(x) for x in item.get("Dimensions", "").split())
    check(dims and dims[0] == expect_rows,
          f"{grid_name}: {ref}: Dimensions {dims}, expected {expect_rows} rows")
    with h5py.File(path, "r") as f:
        if not check(dset in f, f"{grid_name}: dataset '{dset}' not in {file_name}"):
            return
        d = f[dset]
        check(d.shape == dims, f"{grid_name}: {ref}: shape {d.shape}, Dimensions say {dims}")
        number_type = {"f": "Float", "i": "Int", "u": "UInt"}.get(d.dtype.kind)
        check(item.get("NumberType") == number_type,
              f"{grid_name}: {ref}: NumberType {item.get('NumberType')}, dataset is {d.dtype}")
        check(item.get("Precision") == str(d.dtype.itemsize),
              f"{grid_name}: {ref}: Precision {item.get('Precision')}, dataset is {d.dtype}")


def check_series(out_dir, snapshots):
    xmf = os.path.join(out_dir, "series.xmf")
    if not check(os.path.isfile(xmf), "series.xmf missing"):
        return
    root = ET.parse(xmf).getroot()
    check(root.tag == "Xdmf" and root.get("Version", "").startswith(("2", "3")),
          f"series.xmf: root <{root.tag} Version={root.get('Version')}>")
    collection = root.find("Domain/Grid")
    if not check(collection is not None and collection.get("GridType") == "Collection"
                 and collection.get("CollectionType") == "Temporal",
                 "series.xmf: no temporal collection Domain/Grid"):
        return
    grids = collection.findall("Grid")
    check(len(grids) == len(snapshots),
          f"series.xmf: {len(grids)} grids for {len(snapshots)} snapshot files")
    times = []
    for grid, (snap_path, (time, _step)) in zip(grids, snapshots.items()):
        name = grid.get("Name", "?")
        t = grid.find("Time")
        if check(t is not None, f"{name}: no <Time>"):
            times.append(float(t.get("Value")))
            check(abs(times[-1] - time) <= 1e-12 * max(1.0, abs(time)),
                  f"{name}: Time {times[-1]} but {os.path.basename(snap_path)} says {time}")
        topo = grid.find("Topology")
        if not check(topo is not None and topo.get("TopologyType") == "Polyvertex",
                     f"{name}: no Polyvertex topology"):
            continue
        n = int(topo.get("NumberOfElements", "-1"))
        with h5py.File(snap_path, "r") as f:
            check(n == int(f.attrs["n_particles"]), f"{name}: NumberOfElements {n} != n_particles")
        items = grid.findall("Topology/DataItem") + grid.findall("Geometry/DataItem")
        geometry = grid.find("Geometry")
        check(geometry is not None and geometry.get("GeometryType") == "XYZ",
              f"{name}: no XYZ geometry")
        check(any((i.text or "").strip().endswith(":/particles/position")
                  for i in grid.findall("Geometry/DataItem")),
              f"{name}: geometry does not refer to /particles/position")
        for attr in grid.findall("Attribute"):
            items += attr.findall("DataItem")
            cols = {"Scalar": 1, "Vector": 3, "Tensor6": 6}.get(attr.get("AttributeType"))
            dims = attr.find("DataItem").get("Dimensions", "").split()
            check(cols is not None and (len(dims) == 1 if cols == 1 else dims[1:] == [str(cols)]),
                  f"{name}: attribute {attr.get('Name')} {attr.get('AttributeType')} "
                  f"has Dimensions {dims}")
        for item in items:
            check_data_item(out_dir, name, item, n)
    check(all(a < b for a, b in zip(times, times[1:])),
          f"series.xmf: times not increasing: {times}")


def check_output(out_dir):
    """Checks every snapshot and the series in out_dir; returns the number of snapshots."""
    files = sorted(glob.glob(os.path.join(out_dir, "snap_*.h5")))
    check(len(files) >= 2, f"expected at least 2 snapshots in {out_dir}, found {len(files)}")
    check(not glob.glob(os.path.join(out_dir, "*.tmp")), "temporary files left behind")
    snapshots = {p: check_snapshot(p) for p in files}
    if all(v is not None for v in snapshots.values()):
        times = [t for t, _ in snapshots.values()]
        steps = [s for _, s in snapshots.values()]
        check(all(a < b for a, b in zip(times, times[1:])),
              f"snapshot times not increasing: {times}")
        check(all(a <= b for a, b in zip(steps, steps[1:])), f"snapshot steps decreasing: {steps}")
        check_series(out_dir, snapshots)
    return len(files)


def main():
    ap = argparse.ArgumentParser(description="jetsph snapshots read back with h5py")
    ap.add_argument("--dir", help="check this output directory instead of running jetsph")
    args = ap.parse_args()
    if args.dir:
        n_files = check_output(args.dir)
    else:
        with tempfile.TemporaryDirectory(prefix="jetsph_h5py_") as out_dir:
            run_jetsph(out_dir)
            n_files = check_output(out_dir)
    if errors:
        print(f"test_snapshot_h5py: {len(errors)} failure(s):", file=sys.stderr)
        for e in errors:
            print(f"  {e}", file=sys.stderr)
        return 1
    print(f"test_snapshot_h5py: {n_files} snapshots and series.xmf ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
