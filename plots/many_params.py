#!/usr/bin/python3
"""results/many_params: for each kind of parameter (displacement controls, albedo texels), K and estimator,
the time to all K gradient images and the error over them, against fd at equal time.

The error of a cell is Σ_k MAE_k / Σ_k peak_k over its K parameters (MAE_k: mean |g − ref| over every pixel;
peak_k: max |ref|), MAE_rel pooled so that a parameter whose reference is zero in view (a control on the far
side of the sphere) adds its error without a division by zero. Equal time: fd's error at the estimator's time,
interpolated log-log between fd's own spp points for the same K (common.at_time). Writes
plots/many_params.png and results/many_params/equal_time.md.
"""
import collections
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from common import at_time, read_table, results_dir, save

ESTIMATORS = ["naive", "reparam", "edge", "hybrid", "fd"]
COLOURS = {"naive": "tab:grey", "reparam": "tab:blue", "edge": "tab:orange", "hybrid": "tab:green",
           "fd": "black"}
KINDS = ["displacement", "albedo"]


def cell_points(rows):
    """{(kind, estimator, K): [(spp, time_s, pooled error)]} from table.csv's rows."""
    cells = collections.defaultdict(list)
    for r in rows:
        if not r["time_s"]:
            continue  # refused
        cell = r["images"].split("/")[1]
        kind = "displacement" if ".displace." in r["param"] else "albedo"
        cells[(kind, cell, r["estimator"])].append(r)
    points = collections.defaultdict(list)
    for (kind, _, estimator), rs in cells.items():
        error = sum(float(r["mae"]) for r in rs) / sum(float(r["ref_peak"]) for r in rs)
        points[(kind, estimator, len(rs))].append((int(rs[0]["spp"]), float(rs[0]["time_s"]), error))
    for v in points.values():
        v.sort()
    return points


def equal_time(points, kind, estimator, K):
    """[(spp, time, error, fd's error then (value, exact) or None)] for one estimator and K."""
    fd = sorted((t, e) for _, t, e in points.get((kind, "fd", K), []))
    return [(spp, t, e, at_time(fd, t)) for spp, t, e in points.get((kind, estimator, K), [])]


def ratio_text(e, fd_then):
    if fd_then is None:
        return "—"
    return f"{e / fd_then[0]:.2f}" if fd_then[1] else f"≥ {e / fd_then[0]:.2f}"


rows = read_table("many_params")
if rows is not None:
    points = cell_points(rows)
    Ks = sorted({K for (_, _, K) in points})
    spps = sorted({spp for v in points.values() for spp, _, _ in v})
    lines = ["# many_params: K parameters in one request, against fd at equal time", "",
             "From table.csv (`plots/many_params.py`). error = Σ MAE / Σ peak over the K gradients of a cell; "
             "fd then: fd's error at the same time for the same K, log-log between its spp points (≤: past "
             "fd's slowest run, its last error bounds it; —: faster than fd's fastest run). ratio < 1: the "
             "estimator beats fd at equal time.", ""]
    crossover_lines = []
    for kind in KINDS:
        lines += [f"## {kind}", "", "| K | estimator | spp | time (s) | error | fd then | ratio |",
                  "|---|---|---|---|---|---|---|"]
        for K in Ks:
            for est in ESTIMATORS[:-1]:
                for spp, t, e, fd_then in equal_time(points, kind, est, K):
                    then = "—" if fd_then is None else (f"{fd_then[0]:.4f}" if fd_then[1] else
                                                        f"≤ {fd_then[0]:.4f}")
                    lines.append(f"| {K} | {est} | {spp} | {t:.3f} | {e:.4f} | {then} | "
                                 f"{ratio_text(e, fd_then)} |")
        lines.append("")
        for est in ESTIMATORS[:-1]:
            for spp in spps:
                # The smallest K from which on the estimator at this spp beats fd at equal time for every K.
                wins = {}
                for K in Ks:
                    for s, t, e, fd_then in equal_time(points, kind, est, K):
                        if s == spp:
                            wins[K] = fd_then is not None and e < fd_then[0]
                crossover = None
                for K in reversed(Ks):
                    if not wins.get(K, False):
                        break
                    crossover = K
                crossover_lines.append(f"| {kind} | {est} | {spp} | "
                                       f"{crossover if crossover is not None else 'none up to ' + str(Ks[-1])} |")
    lines += ["## Crossover", "", "The smallest K from which on each estimator beats fd at equal time (at every "
              "larger K of the sweep too).", "", "| kind | estimator | spp | crossover K |", "|---|---|---|---|"]
    lines += crossover_lines
    out = os.path.join(results_dir("many_params"), "equal_time.md")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(out)

    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), constrained_layout=True)
    mid = spps[len(spps) // 2]
    for col, kind in enumerate(KINDS):
        ax = axes[0][col]
        for est in ESTIMATORS:
            pts = [(K, t) for K in Ks for spp, t, _ in points.get((kind, est, K), []) if spp == mid]
            if pts:
                ax.plot(*zip(*pts), "o-", color=COLOURS[est], label=est)
        ax.set(xscale="log", yscale="log", xlabel="K parameters", ylabel=f"time for all K gradients (s), {mid} spp",
               title=f"{kind}: time")
        ax = axes[1][col]
        for est in ESTIMATORS[:-1]:
            for spp, style in zip(spps, [":", "--", "-"][-len(spps):]):
                pts = [(K, e / fd_then[0]) for K in Ks
                       for s, _, e, fd_then in equal_time(points, kind, est, K) if s == spp and fd_then]
                if pts:
                    ax.plot(*zip(*pts), style, marker="o", color=COLOURS[est],
                            label=f"{est} {spp} spp" if col == 0 else None)
        ax.axhline(1, color="black", lw=0.8)
        ax.set(xscale="log", yscale="log", xlabel="K parameters", ylabel="error ÷ fd's error at equal time",
               title=f"{kind}: against fd at equal time")
    axes[0][0].legend(loc="upper left")
    fig.legend(*axes[1][0].get_legend_handles_labels(), loc="upper center", bbox_to_anchor=(0.5, 0.0),
               ncol=4)  # below the panels (save() crops to what is drawn)
    save(fig, "many_params.png")
