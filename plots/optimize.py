#!/usr/bin/python3
"""Inverse rendering: parameter error, texture error (surface problems) and loss against iteration and against
wall time, one line per estimator, for every problem
under results/optimize/ (visgrad optimize experiments/optimize/NAME.json); written to plots/optimize_NAME.png."""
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
    estimators = [e for e in sorted(os.listdir(folder)) if os.path.exists(os.path.join(folder, e, "iterations.csv"))]
    curves = {}
    for est in estimators:
        with open(os.path.join(folder, est, "iterations.csv"), newline="") as f:
            curves[est] = list(csv.DictReader(f))
    textured = any("texture_error" in (rows[0] if rows else {}) for rows in curves.values())
    panels = [("param_error", "parameter error (1 = start)")] + (
        [("texture_error", "texture error (1 = start)")] if textured else []) + [
        ("loss", "loss (mean squared pixel difference)")]
    # Top row against iterations, bottom row against wall time: estimators differ in cost per step, and the
    # time axis compares them at the same budget.
    fig, axes = plt.subplots(2, len(panels), figsize=(4.5 * len(panels), 6.4), constrained_layout=True,
                             squeeze=False)
    markers = iter("os^Dv<>p*h")
    for k, est in enumerate(estimators):
        rows = curves[est]
        it = [int(r["iteration"]) for r in rows]
        t = [float(r["time_s"]) for r in rows]
        # A marker per estimator, so that one hidden under another's line (a fit that stopped at its start)
        # still shows; the legend says how many iterations each made.
        style = dict(marker=next(markers, "o"), markersize=3, color=f"C{k % 10}",
                     label=f"{est} ({it[-1] if it else 0} iterations)")
        for j, (key, _) in enumerate(panels):
            y = [max(float(r[key]), 1e-4) for r in rows]
            axes[0][j].semilogy(it, y, "-", **style)
            axes[1][j].semilogy(t, y, "-", **style)
    fig.suptitle(name.replace("-quick", ""), fontsize=10)
    for j, (key, title) in enumerate(panels):
        axes[0][j].set_title(title, fontsize=9)
        for i, ax in enumerate(axes[:, j]):
            ax.set_xlabel("iteration" if i == 0 else "time (s)")
            ax.set_ylabel(f"{key.replace('_', ' ')} (log scale)")
            if i == 0:
                ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.grid(True, which="both", alpha=0.3)
            plain_log_ticks(ax, "y")
    fig.legend(*axes[0][0].get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=4,
               fontsize=8)  # below the panels (save() crops to what is drawn)
    save(fig, f"optimize_{name.replace('-quick', '')}.png")

    # A staged problem (Fig. 8 and 9b-like), as the paper's figure shows it: columns target, start and each
    # estimator's result; rows two of the fitted views, the view no residual used (novel_view), and the
    # recovered heights of a heightfield (on the truth's diverging scale).
    import matplotlib.image as mpimg

    start_png = os.path.join(estimators[0], "iteration_0.png") if estimators else ""
    has_novel = os.path.exists(os.path.join(folder, "truth_novel_view.png"))
    has_heights = os.path.exists(os.path.join(folder, "truth_heights.png"))
    if not (has_novel or has_heights) or not os.path.exists(os.path.join(folder, start_png)):
        continue
    target = mpimg.imread(os.path.join(folder, "target.png"))
    side = target.shape[1]
    n_views = target.shape[0] // side
    shown = sorted({0, n_views // 2})

    def view_of(png, k):
        return mpimg.imread(os.path.join(folder, png))[k * side:(k + 1) * side]

    columns = [("target", "target.png", "truth_novel_view.png", "truth_heights.png"),
               ("start", start_png, "start_novel_view.png", None)] + [
        (est, os.path.join(est, "final.png"), os.path.join(est, "final_novel_view.png"),
         os.path.join(est, "heights_final.png")) for est in estimators]
    # (label, which of a column's images, the view to crop from a stacked image or None)
    rows = [(f"view {k + 1} of {n_views}", 1, k) for k in shown]
    if has_novel:
        rows.append(("a new view", 2, None))
    if has_heights:
        rows.append(("heights", 3, None))
    errors = {}
    with open(os.path.join(folder, "summary.csv"), newline="") as f:
        for r in csv.DictReader(f):
            errors[r["estimator"]] = r
    fig, axes = plt.subplots(len(rows), len(columns), figsize=(1.6 * len(columns), 1.75 * len(rows)),
                             squeeze=False)
    for j, column in enumerate(columns):
        for i, (row_label, slot, k) in enumerate(rows):
            ax = axes[i][j]
            ax.set_xticks([]), ax.set_yticks([])
            png = column[slot]
            if png and os.path.exists(os.path.join(folder, png)):
                ax.imshow(view_of(png, k) if k is not None else mpimg.imread(os.path.join(folder, png)),
                          interpolation="nearest")
            else:
                ax.axis("off")  # the flat start's heights, a start never seen from the new view
            if j == 0:
                ax.set_ylabel(row_label, fontsize=7)
        r = errors.get(column[0])
        axes[0][j].set_title(column[0] if r is None else f"{column[0]}\nshape {float(r['param_error_final']):.2f}"
                             + (f", texture {float(r['texture_error_final']):.2f}" if r.get("texture_error_final")
                                else ""), fontsize=7)
    fig.tight_layout()
    save(fig, f"optimize_{name.replace('-quick', '')}_views.png")
