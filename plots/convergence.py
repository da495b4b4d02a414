#!/usr/bin/python3
"""Error against time, log-log, one panel per scene and a line per estimator, from results/convergence/:
the chart to pick an estimator for a time budget (lower left is better)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import plain_log_ticks, read_table, save

rows = read_table("convergence")
if rows is not None:
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    cols = min(3, len(scenes))
    nrows = (len(scenes) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(4.0 * cols, 3.2 * nrows + 0.4), squeeze=False,
                             constrained_layout=True)
    spare = list(axes.flat[len(scenes):])
    for ax in spare:
        ax.axis("off")
    # The sample counts of each line, in the order of its points (by time). When every line has the same
    # ones, and more samples always took longer, they are said once (in the legend) instead of at each point.
    sweeps = set()
    for ax, scene in zip(axes.flat, scenes):
        for k, est in enumerate(estimators):
            pts = sorted((float(r["time_s"]), float(r["mae_rel"]), int(r["spp"])) for r in rows
                         if r["scene"] == scene and r["estimator"] == est and r["mae_rel"])
            if not pts:
                continue
            sweeps.add(tuple(p[2] for p in pts))
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", color=f"C{k % 10}", label=est,
                      markersize=4)
        param = next(r["param"] for r in rows if r["scene"] == scene)
        ax.set_title(f"{scene}, {param}", fontsize=9)
        ax.tick_params(which="both", labelsize=8)
        plain_log_ticks(ax)
        ax.grid(True, which="both", alpha=0.3)
    uniform = len(sweeps) == 1 and list(next(iter(sweeps))) == sorted(next(iter(sweeps)))
    if not uniform:  # Say each line's spp at its points, alternating above and below so neighbours do not meet.
        for ax, scene in zip(axes.flat, scenes):
            for line in ax.get_lines():
                pts = sorted((float(r["time_s"]), float(r["mae_rel"]), int(r["spp"])) for r in rows
                             if r["scene"] == scene and r["estimator"] == line.get_label() and r["mae_rel"])
                for i, (t, e, spp) in enumerate(pts):
                    ax.annotate(str(spp), (t, e), fontsize=6, color=line.get_color(), ha="center",
                                xytext=(0, 5 if i % 2 == 0 else -9), textcoords="offset points")
    fig.supxlabel("time per run (s, log scale)", fontsize=10)
    fig.supylabel("MAE_rel against the fd reference (log scale)", fontsize=10)
    legend = {}  # every estimator once, in the table's order, whichever panels it is in
    for ax in axes.flat[:len(scenes)]:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            legend.setdefault(label, handle)
    labels = [e for e in estimators if e in legend]
    handles = [legend[e] for e in labels]
    title = ("points, left to right:\n" + ", ".join(map(str, next(iter(sweeps)))) + " spp") if uniform else \
        "numbers at the points: spp"
    if spare:  # in the grid's empty cell
        spare[0].legend(handles, labels, loc="center", fontsize=8, title=title, title_fontsize=8)
    else:
        fig.legend(handles, labels, loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8, title=title, title_fontsize=8)
    save(fig, "convergence.png")
