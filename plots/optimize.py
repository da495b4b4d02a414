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
from matplotlib.ticker import MaxNLocator

from common import RESULTS, plain_log_ticks, save

quick = "--quick" in sys.argv
root = os.path.join(RESULTS, "optimize")
problems = sorted(d for d in os.listdir(root) if d.endswith("-quick") == quick) if os.path.isdir(root) else []
if not problems:
    print(f"{root}: no optimize results; run 'visgrad optimize experiments/optimize/NAME.json'", file=sys.stderr)
for name in problems:
    folder = os.path.join(root, name)
    fig, (ax_err, ax_loss) = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    markers = iter("os^Dv<>p*h")
    estimators = [e for e in sorted(os.listdir(folder)) if os.path.exists(os.path.join(folder, e, "iterations.csv"))]
    for k, est in enumerate(estimators):
        path = os.path.join(folder, est, "iterations.csv")
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        it = [int(r["iteration"]) for r in rows]
        # A marker per estimator, so that one hidden under another's line (a fit that stopped at its start)
        # still shows; the legend says how many iterations each made.
        style = dict(marker=next(markers, "o"), markersize=4, color=f"C{k % 10}",
                     label=f"{est} ({it[-1] if it else 0} iterations)")
        ax_err.semilogy(it, [max(float(r["param_error"]), 1e-4) for r in rows], "-", **style)
        ax_loss.semilogy(it, [float(r["loss"]) for r in rows], "-", **style)
    fig.suptitle(name.replace("-quick", ""), fontsize=10)
    ax_err.set_title("parameter error (1 = start)", fontsize=9)
    ax_err.set_ylabel("parameter error (log scale)")
    ax_loss.set_title("loss (mean squared pixel difference)", fontsize=9)
    ax_loss.set_ylabel("loss (log scale)")
    for ax in (ax_err, ax_loss):
        ax.set_xlabel("iteration")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(True, which="both", alpha=0.3)
        plain_log_ticks(ax, "y")
    fig.legend(*ax_err.get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=4,
               fontsize=8)  # below the panels (save() crops to what is drawn)
    save(fig, f"optimize_{name.replace('-quick', '')}.png")
    fig.savefig(os.path.join(folder, "curves.png"), dpi=110, bbox_inches="tight")  # beside the CSVs it charts

    # A multi-view problem with a novel view (Fig. 8-like): the target's views and each estimator's final
    # scene from them, one column each, and below, the truth and each final scene from the view no residual
    # used.
    if os.path.exists(os.path.join(folder, "truth_novel_view.png")):
        import matplotlib.image as mpimg

        columns = [("target", "target.png", "truth_novel_view.png")] + [
            (est, os.path.join(est, "final.png"), os.path.join(est, "final_novel_view.png")) for est in estimators]
        views = mpimg.imread(os.path.join(folder, "target.png"))
        ratio = views.shape[0] / views.shape[1]
        fig, axes = plt.subplots(2, len(columns), figsize=(1.6 * len(columns), 1.6 * (ratio + 1.2)),
                                 gridspec_kw={"height_ratios": [ratio, 1]}, squeeze=False)
        errors = {}
        with open(os.path.join(folder, "summary.csv"), newline="") as f:
            for r in csv.DictReader(f):
                errors[r["estimator"]] = r
        for j, (label, views_png, novel_png) in enumerate(columns):
            for i, png in enumerate((views_png, novel_png)):
                ax = axes[i][j]
                ax.imshow(mpimg.imread(os.path.join(folder, png)), interpolation="nearest")
                ax.set_xticks([]), ax.set_yticks([])
            r = errors.get(label)
            axes[0][j].set_title(label if r is None else f"{label}\nshape {float(r['param_error_final']):.2f}"
                                 + (f", texture {float(r['texture_error_final']):.2f}" if r.get("texture_error_final")
                                    else ""), fontsize=7)
        axes[0][0].set_ylabel("the fitted views", fontsize=7)
        axes[1][0].set_ylabel("a new view", fontsize=7)
        fig.tight_layout()
        save(fig, f"optimize_{name.replace('-quick', '')}_views.png")
