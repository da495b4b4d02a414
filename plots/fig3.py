#!/usr/bin/python3
"""Fig. 3: MAE_rel of each estimator per scene x parameter (bars, log scale), and the gradient-image grid
(primal | reference | naive | reparam | edge) per row, from results/fig3/."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt

from common import plain_log_ticks, read_table, results_dir, save

rows = read_table("fig3")
if rows is not None:
    cases = []
    for r in rows:
        key = (r["scene"], r["param"])
        if key not in cases:
            cases.append(key)
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    mae = {(r["scene"], r["param"], r["estimator"]): float(r["mae_rel"]) for r in rows}

    fig, ax = plt.subplots(figsize=(max(8, 0.8 * len(cases)), 4), constrained_layout=True)
    width = 0.8 / len(estimators)
    for k, est in enumerate(estimators):
        xs = [i + (k - (len(estimators) - 1) / 2) * width for i in range(len(cases))]
        ax.bar(xs, [mae.get((s, p, est), float("nan")) for s, p in cases], width, label=est)
    ax.set_xticks(range(len(cases)))
    ax.set_xticklabels([f"{s.replace('fig3_', '')}\n{p.replace('object.', '')}" for s, p in cases], fontsize=7)
    ax.set_xlim(-0.5, len(cases) - 0.5)
    ax.set_yscale("log")
    plain_log_ticks(ax, "y")
    ax.axhline(0.05, color="grey", lw=0.8, ls="--", label="0.05")
    ax.set_ylabel("MAE_rel vs fd reference (log scale)")
    ax.set_title(f"Fig. 3 scenes, equal spp ({rows[0]['spp']})")
    # Beside the bars, not over them.
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    save(fig, "fig3_mae.png")

    # The image grid: each cell folder holds primal.png and gradients.png (reference | estimators), one row of
    # images per case, the columns as wide as the images are (no gaps between them).
    folders = []
    for s, p in cases:
        cell = next(r for r in rows if r["scene"] == s and r["param"] == p)
        folders.append(os.path.join(results_dir("fig3"), os.path.dirname(cell["images"])))
    images = [[mpimg.imread(os.path.join(folder, name)) for name in ["primal.png", "gradients.png"]]
              for folder in folders]
    ratios = [images[0][j].shape[1] / images[0][j].shape[0] for j in range(2)]
    # Sizes in inches: each image row_h tall, the margins hold the row labels (left) and the titles (top).
    row_h, hspace, wspace, left, right, top_m, bottom = 1.1, 0.08, 0.05, 0.45, 0.05, 0.3, 0.05
    width = left + right + row_h * sum(ratios) * (1 + wspace / 2)
    height = top_m + bottom + row_h * (len(cases) + (len(cases) - 1) * hspace)
    fig, axes = plt.subplots(len(cases), 2, figsize=(width, height), squeeze=False,
                             gridspec_kw={"width_ratios": ratios, "wspace": wspace, "hspace": hspace})
    fig.subplots_adjust(left=left / width, right=1 - right / width, top=1 - top_m / height, bottom=bottom / height)
    for i, (s, p) in enumerate(cases):
        for j in range(2):
            ax = axes[i][j]
            ax.imshow(images[i][j], interpolation="nearest")
            ax.set_xticks([]), ax.set_yticks([])
        axes[i][0].set_ylabel(f"{s.replace('fig3_', '')}\n{p.replace('object.', '')}", fontsize=7)
    axes[0][0].set_title("primal", fontsize=8)
    # Each gradient image's name above it: gradients.png is the reference and the estimators side by side.
    names = ["reference"] + estimators
    w = images[0][1].shape[1]
    top = axes[0][1]
    top.xaxis.tick_top()
    top.set_xticks([(k + 0.5) * w / len(names) - 0.5 for k in range(len(names))], names, fontsize=8)
    top.tick_params(length=0)
    save(fig, "fig3_grid.png")
