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
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for k, (label, est) in enumerate([("control variates on", "reparam"), ("off", "reparam-no-cv")]):
        ax.bar([i + (k - 0.5) * 0.38 for i in range(len(scenes))], [std.get((s, est), 0) for s in scenes], 0.38,
               label=label)
    for i, s in enumerate(scenes):
        on, off = std.get((s, "reparam")), std.get((s, "reparam-no-cv"))
        if on and off:
            ax.text(i, max(on, off) * 1.03, f"{off / on:.2f}×", ha="center", fontsize=8)
    ax.set_xticks(range(len(scenes)))
    ax.set_xticklabels(scenes, fontsize=8)
    ax.set_ylabel("std_rel across runs")
    ax.set_title(f"reparam, {rows[0]['spp']} pairs per pixel, {rows[0]['runs']} runs; label: off / on")
    ax.legend()
    save(fig, "fig6_cv.png")
