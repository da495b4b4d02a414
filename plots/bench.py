#!/usr/bin/python3
"""Benchmarks, from results/bench/ (bench/README in the main README): rays per second of raw Embree and of
every estimator on the benchmark scenes, 1 and 2 threads."""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import RESULTS, plain_log_ticks, save

path = os.path.join(RESULTS, "bench", "bench.json")
if not os.path.exists(path):
    print(f"{path}: not found; run build/visgrad_bench --benchmark_out={path} --benchmark_out_format=json",
          file=sys.stderr)
else:
    with open(path) as f:
        # Only what traces rays (not the edge hierarchy's or the BVH build's timings).
        runs = [b for b in json.load(f)["benchmarks"]
                if b.get("run_type", "iteration") == "iteration" and "rays_per_s" in b]
    names = list(dict.fromkeys(b["name"].rsplit("/", 2)[0] for b in runs))
    rate = {(b["name"].rsplit("/", 2)[0], b["name"].split("/")[2]): b.get("rays_per_s", 0) for b in runs}
    fig, ax = plt.subplots(figsize=(8, 0.28 * len(names) + 1), constrained_layout=True)
    for k, threads in enumerate(["1", "2"]):
        ax.barh([i + 0.2 * (2 * k - 1) for i in range(len(names))],
                [rate.get((n, threads), 0) / 1e6 for n in names], 0.4, label=f"{threads} thread(s)")
    ax.set_yticks(range(len(names)))
    labels = {"render/": "", "raw/": "embree: ", "tracing/": "tracing only: ",
              "replay/": "embree on a render's rays: "}
    ax.set_yticklabels([next((new + n[len(old):] for old, new in labels.items() if n.startswith(old)), n)
                        for n in names], fontsize=7)
    ax.set_xscale("log")
    lowest = min((v / 1e6 for v in rate.values() if v > 0), default=1)
    ax.set_xlim(left=10 ** math.floor(math.log10(lowest)))  # a labelled power of ten left of the shortest bar
    ax.set_xlabel("million rays per second (log scale)")
    plain_log_ticks(ax, "x")
    ax.set_ylim(len(names) - 0.5, -0.5)  # top to bottom, no empty rows above and below the bars
    ax.legend(fontsize=8, loc="lower right")
    save(fig, "bench_rays.png")
