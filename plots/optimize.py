#!/usr/bin/python3
"""Inverse rendering: parameter error and loss against iteration, one line per estimator, for every problem
under results/optimize/ (visgrad optimize experiments/optimize/NAME.json); written to plots/optimize_NAME.png
and to results/optimize/NAME/curves.png."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import RESULTS, save

quick = "--quick" in sys.argv
root = os.path.join(RESULTS, "optimize")
problems = sorted(d for d in os.listdir(root) if d.endswith("-quick") == quick) if os.path.isdir(root) else []
if not problems:
    print(f"{root}: no optimize results; run 'visgrad optimize experiments/optimize/NAME.json'", file=sys.stderr)
for name in problems:
    folder = os.path.join(root, name)
    fig, (ax_err, ax_loss) = plt.subplots(1, 2, figsize=(9, 3.4))
    for est in sorted(os.listdir(folder)):
        path = os.path.join(folder, est, "iterations.csv")
        if not os.path.exists(path):
            continue
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        it = [int(r["iteration"]) for r in rows]
        ax_err.semilogy(it, [max(float(r["param_error"]), 1e-4) for r in rows], "o-", markersize=3, label=est)
        ax_loss.semilogy(it, [float(r["loss"]) for r in rows], "o-", markersize=3, label=est)
    ax_err.set_title(f"{name}: parameter error (1 = start)", fontsize=9)
    ax_loss.set_title("loss (mean squared pixel difference)", fontsize=9)
    for ax in (ax_err, ax_loss):
        ax.set_xlabel("iteration")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    save(fig, f"optimize_{name.replace('-quick', '')}.png")
    fig.savefig(os.path.join(folder, "curves.png"), dpi=110, bbox_inches="tight")  # beside the CSVs it charts
