#!/usr/bin/python3
"""Roofline of the jetsph pair stages.

Joins Google Benchmark JSON (jetsph_bench --benchmark_out=bench.json --benchmark_out_format=json,
repetitions allowed: medians are used) with the machine ceilings (jetsph_ceilings JSON) and plots
every BM_<stage>/<fixture>/<ref|simd> point (arithmetic intensity = flops_per_pair/bytes_per_pair,
GFLOP/s) under the compute roof (FMA peak of the precision and thread count) and the bandwidth
roof (triad GB/s x AI). Prints each point's fraction of its bound min(peak, AI x bandwidth).

  /usr/bin/python3 perf/roofline.py bench.json perf/ceilings/ceilings.json -o perf/roofline.png
"""
import argparse
import json
import statistics
import sys


def load_points(bench):
    runs = {}
    for b in bench["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        name = b.get("run_name", b["name"])
        if "GFLOP/s" not in b or "AI" not in b:
            continue
        runs.setdefault(name, []).append(b)
    pts = []
    for name, rs in sorted(runs.items()):
        pts.append({
            "name": name,
            "ai": rs[0]["AI"],
            "gflops": statistics.median(r["GFLOP/s"] for r in rs),
            "ns_pair": statistics.median(r["ns/pair"] for r in rs),
            "n": len(rs),
        })
    return pts


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bench")
    ap.add_argument("ceilings")
    ap.add_argument("-o", "--out", default="roofline.png")
    ap.add_argument("--threads", help="ceiling thread count (default: the benchmark's omp_threads)")
    a = ap.parse_args()
    bench = json.load(open(a.bench))
    ceil = json.load(open(a.ceilings))
    ctx = bench.get("context", {})
    threads = a.threads or ctx.get("omp_threads", "1")
    real = ctx.get("jetsph_real", "double")
    fma = ceil["fma_gflops_" + real]
    peak = fma.get(str(threads), max(fma.values()))
    bw = ceil["triad_gbs"].get(str(threads), max(ceil["triad_gbs"].values()))
    pts = load_points(bench)
    if not pts:
        sys.exit("no stage benchmarks with GFLOP/s and AI counters in " + a.bench)
    print(f"ceilings ({threads} thread(s), {real}): peak {peak:.1f} GFLOP/s, triad {bw:.1f} GB/s, "
          f"ridge {peak / bw:.2f} flop/B")
    print(f"{'benchmark':44s} {'AI':>6s} {'GFLOP/s':>9s} {'ns/pair':>8s} {'bound':>8s} {'fraction':>8s}")
    for p in pts:
        bound = min(peak, p["ai"] * bw)
        p["fraction"] = p["gflops"] / bound
        p["bound"] = "compute" if peak <= p["ai"] * bw else "memory"
        print(f"{p['name']:44s} {p['ai']:6.3f} {p['gflops']:9.2f} {p['ns_pair']:8.3f} {p['bound']:>8s} "
              f"{p['fraction']:8.1%}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    fig, ax = plt.subplots(figsize=(9, 6))
    x = np.logspace(-2, 2, 200)
    ax.loglog(x, np.minimum(peak, x * bw), "k-", lw=2, label=f"roof: {peak:.0f} GFLOP/s, {bw:.0f} GB/s")
    for other, val in fma.items():
        if str(other) != str(threads):
            ax.axhline(val, color="gray", ls=":", lw=1, label=f"FMA peak {other} thread(s)")
    colours = {"ref": "tab:blue", "simd": "tab:red"}
    for p in pts:
        kind = p["name"].rsplit("/", 1)[-1]
        ax.plot(p["ai"], p["gflops"], "o" if "/jet/" in p["name"] else "s", color=colours.get(kind, "k"))
        ax.annotate(f"{p['name'].replace('BM_', '')} ({p['fraction']:.0%})", (p["ai"], p["gflops"]),
                    fontsize=6, xytext=(4, 2), textcoords="offset points")
    ax.set_xlabel("arithmetic intensity [flop / byte] (stage flops_per_pair / bytes_per_pair)")
    ax.set_ylabel("GFLOP/s")
    ax.set_title(f"jetsph stages, {real}, {threads} thread(s): o jet, s lattice; blue ref, red simd")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(a.out, dpi=130)
    print("wrote", a.out)


if __name__ == "__main__":
    main()
