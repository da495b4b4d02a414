#!/usr/bin/python3
"""Fig. 10: geometric complexity, from results/fig10/. Left: MAE_rel against the scene's edge count at equal
spp; middle: time per run against edge count; right: MAE_rel at equal time — each estimator's error at the
other's time, read off the straight log-log line through its measured sample counts (an interpolation,
shown only where that time lies within its measured range)."""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.ticker import NullLocator

from common import plain_log_ticks, read_table, save


def at_time(points, t):
    """log-log interpolation of error at time t between the measured sample counts; None outside their time
    range (extrapolating a cost dominated by set-up, such as edge extraction, means nothing)."""
    points = sorted(points)
    for (t0, e0), (t1, e1) in zip(points, points[1:]):
        if t0 <= t <= t1 and t1 > t0:
            s = (math.log(t) - math.log(t0)) / (math.log(t1) - math.log(t0))
            return math.exp(math.log(e0) + s * (math.log(e1) - math.log(e0)))
    return None


rows = read_table("fig10")
if rows is not None:
    rows = [r for r in rows if r["mae_rel"]]
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    top_spp = max(int(r["spp"]) for r in rows)
    edges = {r["scene"]: int(r["edges"]) for r in rows}
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4), sharex=True, constrained_layout=True)
    for k, est in enumerate(estimators):
        mine = [r for r in rows if r["estimator"] == est]
        top = sorted((edges[r["scene"]], float(r["mae_rel"]), float(r["time_s"]), r["scene"]) for r in mine
                     if int(r["spp"]) == top_spp)
        axes[0].loglog([p[0] for p in top], [p[1] for p in top], "o", color=f"C{k}", label=est)
        axes[1].loglog([p[0] for p in top], [p[2] for p in top], "o", color=f"C{k}", label=est)
        # Equal time: at the other estimators' time for the same scene and top spp.
        eq = []
        for s in scenes:
            others = [float(r["time_s"]) for r in rows
                      if r["scene"] == s and r["estimator"] != est and int(r["spp"]) == top_spp]
            mypts = [(float(r["time_s"]), float(r["mae_rel"])) for r in mine if r["scene"] == s]
            value = at_time(mypts, sum(others) / len(others)) if others and mypts else None
            if value is not None:
                eq.append((edges[s], value))
        axes[2].loglog([p[0] for p in eq], [p[1] for p in eq], "o", color=f"C{k}", label=est)
    # The scenes' names on a top axis at their edge counts, one label for the scenes that share a count.
    names = {}
    for s in scenes:
        names.setdefault(edges[s], []).append(s.replace("fig10_", ""))
    for ax in axes:
        top_axis = ax.secondary_xaxis("top")
        top_axis.set_xticks(sorted(names), ["\n".join(names[e]) for e in sorted(names)], fontsize=7)
        top_axis.xaxis.set_minor_locator(NullLocator())
        top_axis.tick_params(length=2, pad=1)
    axes[0].set_title(f"equal spp ({top_spp})", fontsize=9)
    axes[0].set_ylabel("MAE_rel (log scale)")
    axes[1].set_title(f"time per run at {top_spp} spp", fontsize=9)
    axes[1].set_ylabel("seconds (log scale)")
    axes[2].set_title("equal time: at the others' mean time\n(interpolated, only within my measured range)",
                      fontsize=9)
    axes[2].set_ylabel("MAE_rel (log scale)")
    for ax in axes:
        ax.set_xlabel("edges in the scene (log scale)")
        ax.grid(True, which="both", alpha=0.3)
        plain_log_ticks(ax, "y")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 0.0),
               ncol=len(estimators), fontsize=8)  # below the panels (save() crops to what is drawn)
    save(fig, "fig10_complexity.png")
