#!/usr/bin/python3
"""Fig. 6: std_rel across runs of reparam with and without the path-pair control variates, per scene, and
the reduction factor, from results/fig6/."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import read_table, save

rows = read_table("fig6")
if rows is not None:
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    std = {(r["scene"], r["estimator"]): float(r["std_rel"]) for r in rows if r["std_rel"]}
    fig, ax = plt.subplots(figsize=(6, 3.5), constrained_layout=True)
    for k, (label, est) in enumerate([("control variates on", "reparam"), ("off", "reparam-no-cv")]):
        ax.bar([i + (k - 0.5) * 0.38 for i in range(len(scenes))], [std.get((s, est), 0) for s in scenes], 0.38,
               label=label)
    for i, s in enumerate(scenes):
        on, off = std.get((s, "reparam")), std.get((s, "reparam-no-cv"))
        if on and off:
            ax.annotate(f"{off / on:.2f}×", (i, max(on, off)), xytext=(0, 2), textcoords="offset points",
                        ha="center", va="bottom", fontsize=8)
    ax.set_ylim(0, ax.get_ylim()[1] * 1.08)  # room for the ratio above the tallest bar, inside the frame
    ax.set_xticks(range(len(scenes)))
    ax.set_xticklabels(scenes, fontsize=8)
    ax.set_ylabel("std_rel across runs")
    ax.set_title(f"reparam, {rows[0]['spp']} pairs per pixel, {rows[0]['runs']} runs; label: off / on", fontsize=10)
    ax.legend(fontsize=9)
    save(fig, "fig6_cv.png")
