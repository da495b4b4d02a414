#!/usr/bin/python3
"""Error against time, log-log, one panel per scene and a line per estimator, from results/convergence/:
the chart to pick an estimator for a time budget (lower left is better)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import read_table, save

rows = read_table("convergence")
if rows is not None:
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    cols = min(3, len(scenes))
    nrows = (len(scenes) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.6 * nrows), squeeze=False)
    for ax in axes.flat[len(scenes):]:
        ax.set_visible(False)
    for ax, scene in zip(axes.flat, scenes):
        for est in estimators:
            pts = sorted((float(r["time_s"]), float(r["mae_rel"]), int(r["spp"])) for r in rows
                         if r["scene"] == scene and r["estimator"] == est and r["mae_rel"])
            if not pts:
                continue
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=est, markersize=4)
            ax.annotate(f"{pts[-1][2]} spp", (pts[-1][0], pts[-1][1]), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
        param = next(r["param"] for r in rows if r["scene"] == scene)
        ax.set_title(f"{scene}, {param}", fontsize=9)
        ax.set_xlabel("time per run (s)")
        ax.set_ylabel("MAE_rel against the fd reference")
        ax.grid(True, which="both", alpha=0.3)
    axes[0][0].legend(fontsize=8)
    save(fig, "convergence.png")
