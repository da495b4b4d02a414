#!/usr/bin/python3
"""Fig. 11: bias. Per scene and estimator, the error of the mean of the runs (bias_rel) beside the noise
floor that mean still carries (std_rel / sqrt(runs)), from results/fig11/. A bias bar well above its noise
floor is bias; one at the floor is noise."""
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import read_table, save

rows = read_table("fig11")
if rows is not None:
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    estimators = list(dict.fromkeys(r["estimator"] for r in rows))
    width = 0.8 / len(estimators)
    fig, ax = plt.subplots(figsize=(6.5, 3.6))
    for k, est in enumerate(estimators):
        xs, bias, floor = [], [], []
        for i, s in enumerate(scenes):
            r = next((r for r in rows if r["scene"] == s and r["estimator"] == est and r["bias_rel"]), None)
            if r is None:
                continue
            xs.append(i + (k - (len(estimators) - 1) / 2) * width)
            bias.append(float(r["bias_rel"]))
            floor.append(float(r["std_rel"]) / math.sqrt(int(r["runs"])) if r["std_rel"] else 0)
        bars = ax.bar(xs, bias, width, label=f"{est}: bias_rel")
        ax.scatter(xs, floor, marker="_", s=300, color="black", zorder=3,
                   label="noise floor std_rel/√runs" if k == 0 else None)
    ax.set_xticks(range(len(scenes)))
    ax.set_xticklabels(scenes, fontsize=8)
    ax.set_ylabel("MAE_rel of the mean of the runs")
    ax.set_title(f"bias: mean of {rows[0]['runs']} runs at {rows[0]['spp']} spp", fontsize=9)
    ax.legend(fontsize=7)
    save(fig, "fig11_bias.png")
