#!/usr/bin/env python3
"""Parallel efficiency vs cores from scaling.py CSVs: plot_efficiency.py OUT.png A.csv [B.csv ...].
One line per (CSV, threads per rank); the ideal is 1."""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

out, files = sys.argv[1], sys.argv[2:]
fig, ax = plt.subplots(figsize=(6, 4))
for path in files:
    rows = list(csv.DictReader(open(path)))
    for t in sorted({int(r["threads"]) for r in rows}):
        sel = sorted((r for r in rows if int(r["threads"]) == t), key=lambda r: int(r["cores"]))
        ax.plot([int(r["cores"]) for r in sel], [float(r["efficiency"]) for r in sel], "o-",
                label=f"{path} ({sel[0]['mode']}, {t} thread/rank)")
ax.axhline(1.0, color="grey", lw=0.8)
ax.set_xscale("log", base=2)
ax.set_xlabel("cores (ranks x threads)")
ax.set_ylabel("parallel efficiency")
ax.set_ylim(0, 1.2)
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(out, dpi=120)
print(out)
