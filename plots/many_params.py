#!/usr/bin/python3
"""results/many_params: for each kind of parameter (displacement controls, albedo texels), K and estimator,
the time to all K gradient images and the error over them, against fd at equal time.

The error of a cell is the mean of MAE_rel over its K gradients, leaving out the parameters whose reference is
zero everywhere in view (a control on the far side of the sphere: no relative error; counted in the table). Equal time: fd's error at the estimator's time,
interpolated log-log between fd's own spp points for the same K (common.at_time). Writes
plots/many_params.png, results/many_params/equal_time.md and summary.csv (what is committed of the run: its
table.csv and cells are too large). Without table.csv (a checkout), charts summary.csv and writes nothing else.
"""
import collections
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.ticker import NullLocator

from common import at_time, plain_log_ticks, read_table, results_dir, save

ESTIMATORS = ["naive", "reparam", "edge", "hybrid", "fd"]
COLOURS = {"naive": "tab:grey", "reparam": "tab:blue", "edge": "tab:orange", "hybrid": "tab:green",
           "fd": "black"}
KINDS = ["displacement", "albedo"]


def cells_of(rows):
    """{(kind, cell, estimator): the rows of one cell's estimator, one per parameter}, refusals left out."""
    cells = collections.defaultdict(list)
    for r in rows:
        if not r["time_s"]:
            continue  # refused
        kind = "displacement" if ".displace." in r["param"] else "albedo"
        cells[(kind, r["images"].split("/")[1], r["estimator"])].append(r)
    return cells


def cell_points(rows):
    """{(kind, estimator, K): [(spp, time_s, mean MAE_rel, parameters with a zero reference)]}."""
    points = collections.defaultdict(list)
    for (kind, _, estimator), rs in cells_of(rows).items():
        rel = [float(r["mae_rel"]) for r in rs if r["mae_rel"]]
        points[(kind, estimator, len(rs))].append(
            (int(rs[0]["spp"]), float(rs[0]["time_s"]), sum(rel) / len(rel), len(rs) - len(rel)))
    for v in points.values():
        v.sort()
    return points


def reference_errors(rows):
    """{(kind, K): the mean over a cell's parameters of its reference's own error (MAE_rel against a second
    reference at another seed), the parameters with a zero reference left out}. Every estimator of a cell
    shares its references: fd's rows stand for them."""
    per = collections.defaultdict(list)
    for (kind, _, estimator), rs in cells_of(rows).items():
        if estimator == "fd":
            per[(kind, len(rs))] += [float(r["reference_error"]) for r in rs
                                     if r["mae_rel"] and r.get("reference_error")]
    return {key: sum(v) / len(v) for key, v in per.items() if v}


def fd_at(fd, t):
    """fd's error at time t: (value, "exact") between its runs, (its best, "at most") past its slowest run,
    (its fastest run's error, "at least") before its fastest run (fd has no result that fast), or None."""
    then = at_time(fd, t)
    if then is not None:
        return then[0], "exact" if then[1] else "at most"
    return (fd[0][1], "at least") if fd else None


def equal_time(points, kind, estimator, K):
    """[(spp, time, error, fd_at(...))] for one estimator and K."""
    fd = sorted((t, e) for _, t, e, _ in points.get((kind, "fd", K), []))
    return [(spp, t, e, fd_at(fd, t)) for spp, t, e, _ in points.get((kind, estimator, K), [])]


def beats(e, fd_then):
    """The estimator's error e is below fd's at the same time, provably from the sweep."""
    return fd_then is not None and fd_then[1] != "at most" and e < fd_then[0]


def then_text(fd_then):
    if fd_then is None:
        return "—"
    return {"exact": "", "at most": "≤ ", "at least": "≥ "}[fd_then[1]] + f"{fd_then[0]:.4f}"


def ratio_text(e, fd_then):
    if fd_then is None:
        return "—"
    return {"exact": "", "at most": "≥ ", "at least": "≤ "}[fd_then[1]] + f"{e / fd_then[0]:.2f}"


def summary_points(path):
    """cell_points as summary.csv (written below) records them, for a checkout without the run's table.csv."""
    points = collections.defaultdict(list)
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            points[(r["kind"], r["estimator"], int(r["K"]))].append(
                (int(r["spp"]), float(r["time_s"]), float(r["mean_mae_rel"]), int(r["zero_references"])))
    for v in points.values():
        v.sort()
    return points


def chart(points):
    """plots/many_params.png: time (top) and error against fd at equal time (bottom) per kind, a colour per
    estimator and a line style per spp, one legend for all four panels."""
    Ks = sorted({K for (_, _, K) in points})
    spps = sorted({p[0] for v in points.values() for p in v})
    styles = dict(zip(spps, [":", "--", "-"][-len(spps):]))
    fig, axes = plt.subplots(2, 2, figsize=(10, 7.5), sharex=True, sharey="row", constrained_layout=True)
    mid = spps[len(spps) // 2]
    for col, kind in enumerate(KINDS):
        ax = axes[0][col]
        for est in ESTIMATORS:
            pts = [(K, p[1]) for K in Ks for p in points.get((kind, est, K), []) if p[0] == mid]
            if pts:
                ax.plot(*zip(*pts), styles.get(mid, "-"), marker="o", color=COLOURS[est])
        ax.set(xscale="log", yscale="log", title=f"{kind}: time at {mid} spp")
        ax = axes[1][col]
        for est in ESTIMATORS[:-1]:
            for spp, style in styles.items():
                pts = [(K, e / fd_then[0]) for K in Ks
                       for s, _, e, fd_then in equal_time(points, kind, est, K) if s == spp and fd_then]
                if pts:
                    ax.plot(*zip(*pts), style, marker="o", color=COLOURS[est])
        ax.axhline(1, color="black", lw=0.8)
        ax.set(xscale="log", yscale="log", xlabel="K parameters (log scale)",
               title=f"{kind}: against fd at equal time")
    axes[0][0].set_ylabel("time for all K gradients (s, log scale)")
    axes[1][0].set_ylabel("error ÷ fd's error at equal time (log scale)")
    for ax in axes.flat:
        ax.set_xticks(Ks, [str(K) for K in Ks])
        ax.xaxis.set_minor_locator(NullLocator())
        plain_log_ticks(ax, "y")
        ax.grid(True, which="both", alpha=0.3)
    # One legend: the colours are the estimators (fd only in the time panels), the line styles the spp.
    handles = [Line2D([], [], color=COLOURS[est], marker="o", label=est) for est in ESTIMATORS]
    handles += [Line2D([], [], color="dimgrey", ls=style, label=f"{spp} spp") for spp, style in styles.items()]
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=len(handles),
               fontsize=9)  # below the panels (save() crops to what is drawn)
    save(fig, "many_params.png")


table = os.path.join(results_dir("many_params"), "table.csv")
summary = os.path.join(results_dir("many_params"), "summary.csv")
if not os.path.exists(table) and os.path.exists(summary):
    # table.csv is not committed (see .gitignore): chart the summary drawn from it (equal_time.md and
    # summary.csv stay as the run wrote them).
    print(f"{table}: not found; charting {summary}")
    chart(summary_points(summary))
rows = read_table("many_params") if os.path.exists(table) or not os.path.exists(summary) else None
if rows is not None:
    points = cell_points(rows)
    Ks = sorted({K for (_, _, K) in points})
    spps = sorted({p[0] for v in points.values() for p in v})
    zero = {(kind, K): p[3] for (kind, _, K), v in points.items() for p in v}
    ref_error = reference_errors(rows)
    lines = ["# many_params: K parameters in one request, against fd at equal time", "",
             "From table.csv (`plots/many_params.py`). error = MAE_rel averaged over the K gradients of a cell "
             "(without those whose reference is zero in view); "
             "fd then: fd's error at the same time for the same K, log-log between its spp points (≤: past "
             "fd's slowest run, its best error bounds it; ≥: faster than fd's fastest run, which fd cannot "
             "match, so its fastest run's error bounds it from below). ratio < 1: the estimator beats fd at "
             "equal time.", ""]
    crossover_lines = []
    for kind in KINDS:
        lines += [f"## {kind}", ""]
        lines += [f"K = {K}: {zero[(kind, K)]} of the {K} references are zero in view." for K in Ks
                  if zero.get((kind, K))]
        lines += ["", "The references' own error (`reference_error`, mean over the cell's parameters): " +
                  ", ".join(f"K = {K} {ref_error[(kind, K)]:.4f}" for K in Ks if (kind, K) in ref_error) + "."]
        lines += ["", "| K | estimator | spp | time (s) | error | fd then | ratio |", "|---|---|---|---|---|---|---|"]
        for K in Ks:
            for est in ESTIMATORS[:-1]:
                for spp, t, e, fd_then in equal_time(points, kind, est, K):
                    lines.append(f"| {K} | {est} | {spp} | {t:.3f} | {e:.4f} | {then_text(fd_then)} | "
                                 f"{ratio_text(e, fd_then)} |")
        lines.append("")
        for est in ESTIMATORS[:-1]:
            for spp in spps:
                # The smallest K from which on the estimator at this spp beats fd at equal time for every K.
                wins = {}
                for K in Ks:
                    for s, t, e, fd_then in equal_time(points, kind, est, K):
                        if s == spp:
                            wins[K] = beats(e, fd_then)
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
    # The per-cell summary this chart and equal_time.md are drawn from, small enough to commit (table.csv holds
    # one row per estimator and parameter: 10,230 rows, 3 MB).
    with open(os.path.join(results_dir("many_params"), "summary.csv"), "w") as f:
        f.write("kind,K,estimator,spp,time_s,mean_mae_rel,zero_references,mean_reference_error\n")
        for (kind, est, K), v in sorted(points.items()):
            for spp, t, e, zero_refs in v:
                f.write(f"{kind},{K},{est},{spp},{t},{e},{zero_refs},{ref_error.get((kind, K), '')}\n")
    out = os.path.join(results_dir("many_params"), "equal_time.md")
    with open(out, "w") as f:
        f.write("\n".join(lines) + "\n")
    print(out)

    chart(points)
