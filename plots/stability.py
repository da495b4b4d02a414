#!/usr/bin/python3
"""Where methods fail: MAE_rel per stability case and estimator (bias part hatched), refusals marked,
from results/stability/."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.patches import Patch

from common import read_table, save

rows = read_table("stability")
if rows is not None:
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    width = 0.8 / len(estimators)
    fig, ax = plt.subplots(figsize=(max(9, 0.8 * len(scenes)), 3.8), constrained_layout=True)
    labelled = set()
    for k, est in enumerate(estimators):
        color = f"C{k}"
        for i, s in enumerate(scenes):
            r = next((r for r in rows if r["scene"] == s and r["estimator"] == est), None)
            if r is None:
                continue
            x = i + (k - (len(estimators) - 1) / 2) * width
            if r.get("refused"):
                ax.text(x, 0.005, "refused", rotation=90, ha="center", va="bottom", fontsize=7, color=color)
                continue
            ax.bar(x, float(r["mae_rel"]), width, color=color, label=est if est not in labelled else None)
            labelled.add(est)
            ax.bar(x, float(r["bias_rel"]), width, color="none", edgecolor="black", hatch="//", linewidth=0)
    ax.set_xticks(range(len(scenes)))
    ax.set_xticklabels([s.replace("stab_", "") for s in scenes], fontsize=8, rotation=20, ha="right",
                       rotation_mode="anchor")
    ax.set_ylabel("MAE_rel (hatched: bias_rel)")
    ax.set_title(f"stability cases, {rows[0]['spp']} spp, {rows[0]['runs']} runs", fontsize=9)
    handles, labels = ax.get_legend_handles_labels()
    handles.append(Patch(facecolor="none", edgecolor="black", hatch="//", linewidth=0))
    labels.append("bias_rel part")
    ax.legend(handles, labels, fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))  # beside the bars
    save(fig, "stability.png")
