#!/usr/bin/python3
"""Fig. 3: MAE_rel of each estimator per scene x parameter (bars, log scale), and the gradient-image grid
(primal | reference | naive | reparam | edge) per row, from results/fig3/."""
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import matplotlib.pyplot as plt

from common import read_table, results_dir, save

rows = read_table("fig3")
if rows is not None:
    cases = []
    for r in rows:
        key = (r["scene"], r["param"])
        if key not in cases:
            cases.append(key)
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    mae = {(r["scene"], r["param"], r["estimator"]): float(r["mae_rel"]) for r in rows}

    fig, ax = plt.subplots(figsize=(max(8, 0.6 * len(cases)), 4))
    width = 0.8 / len(estimators)
    for k, est in enumerate(estimators):
        xs = [i + (k - (len(estimators) - 1) / 2) * width for i in range(len(cases))]
        ax.bar(xs, [mae.get((s, p, est), float("nan")) for s, p in cases], width, label=est)
    ax.set_xticks(range(len(cases)))
    ax.set_xticklabels([f"{s.replace('fig3_', '')}\n{p.replace('object.', '')}" for s, p in cases], fontsize=7)
    ax.set_yscale("log")
    ax.axhline(0.05, color="grey", lw=0.8, ls="--")
    ax.set_ylabel("MAE_rel vs fd reference")
    ax.set_title(f"Fig. 3 scenes, equal spp ({rows[0]['spp']}); dashed: 0.05")
    ax.legend()
    save(fig, "fig3_mae.png")

    # The image grid: each cell folder holds primal.png and gradients.png (reference | estimators).
    fig, axes = plt.subplots(len(cases), 2, figsize=(2 + 1.6 * (1 + len(estimators)), 1.4 * len(cases)),
                             gridspec_kw={"width_ratios": [1, 1 + len(estimators)]}, squeeze=False)
    for i, (s, p) in enumerate(cases):
        cell = next(r for r in rows if r["scene"] == s and r["param"] == p)
        folder = os.path.join(results_dir("fig3"), os.path.dirname(cell["images"]))
        for j, name in enumerate(["primal.png", "gradients.png"]):
            ax = axes[i][j]
            ax.imshow(mpimg.imread(os.path.join(folder, name)), interpolation="nearest")
            ax.set_xticks([]), ax.set_yticks([])
        axes[i][0].set_ylabel(f"{s.replace('fig3_', '')}\n{p.replace('object.', '')}", fontsize=7)
    axes[0][0].set_title("primal", fontsize=8)
    axes[0][1].set_title("reference | " + " | ".join(estimators), fontsize=8)
    save(fig, "fig3_grid.png")
