#!/usr/bin/python3
"""Equal-time comparison from results/convergence/: at the time of each of hybrid's runs, the error edge and
reparam reach in the same time (log-log interpolation between their own sweep points, never extrapolated).
Writes results/convergence/equal_time.md: whether hybrid beats both at equal time, against the better of the two.
"""
import os

from common import at_time, read_table, results_dir

PAIRS = [("hybrid", "edge", "reparam"), ("hybrid-no-conv", "edge", "reparam-no-conv"),
         ("hybrid-econv", "edge", "reparam-econv")]


def curve(rows, scene, estimator):
    pts = sorted((float(r["time_s"]), float(r["mae_rel"])) for r in rows
                 if r["scene"] == scene and r["estimator"] == estimator and r["mae_rel"])
    return pts


def fmt(x):
    if x is None:
        return "—"
    return f"{x[0]:.4f}" if x[1] else f"≤ {x[0]:.4f}"


rows = read_table("convergence")
if rows is not None:
    scenes = list(dict.fromkeys(r["scene"] for r in rows))
    estimators = set(r["estimator"] for r in rows)
    lines = ["# Equal time: hybrid against the better of edge and reparam", "",
             "From table.csv (`plots/equal_time.py`). At each of hybrid's runs, the MAE_rel edge and reparam "
             "reach in the same time, interpolated log-log between their own sweep points; past an estimator's "
             "slowest run, its last error bounds it (≤); before its fastest, it has none (—). ratio = hybrid ÷ "
             "the better of the two (≥ when that is a bound); ≤ 1 meets the goal.", ""]
    for hybrid, edge, reparam in PAIRS:
        if not {hybrid, edge, reparam} <= estimators:
            continue
        lines += [f"## {hybrid} against {edge} and {reparam}", "",
                  f"| scene | spp | time (s) | {hybrid} | {edge} then | {reparam} then | ratio |",
                  "|---|---|---|---|---|---|---|"]
        for scene in scenes:
            e_pts, r_pts = curve(rows, scene, edge), curve(rows, scene, reparam)
            for r in rows:
                if r["scene"] != scene or r["estimator"] != hybrid or not r["mae_rel"]:
                    continue
                t, e = float(r["time_s"]), float(r["mae_rel"])
                others = [x for x in (at_time(e_pts, t), at_time(r_pts, t)) if x is not None]
                ratio = "—"
                if others:
                    best = min(others)
                    ratio = f"{e / best[0]:.2f}" if best[1] else f"≥ {e / best[0]:.2f}"
                lines.append(f"| {scene} | {r['spp']} | {t:.3f} | {e:.4f} | {fmt(at_time(e_pts, t))} | "
                             f"{fmt(at_time(r_pts, t))} | {ratio} |")
        lines.append("")
    out = os.path.join(results_dir("convergence"), "equal_time.md")
    with open(out, "w") as f:
        f.write("\n".join(lines))
    print(out)
