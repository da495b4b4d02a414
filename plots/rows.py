#!/usr/bin/python3
"""A figure like the paper's Fig. 3 and Fig. 10 from an experiment's cells: one row per case (scene ×
parameter), primal | reference | each estimator's gradient, at the render's full resolution, one symmetric
colour scale per row (the reference's), MAE_rel and time under each image.

    PYTHONPATH=build /usr/bin/python3 plots/rows.py fig3 [--paper|--quick] [--pick reparam=16,edge=32]

--pick chooses the spp of an estimator's images where a case has several (default: the smallest). The EXRs
are read with the visgrad module (the build tree's, found through PYTHONPATH or VISGRAD_BUILD or ./build).
Writes plots/NAME_rows.png (with the variant's suffix)."""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from common import ROOT, read_table, results_dir, save

sys.path.insert(0, os.environ.get("VISGRAD_BUILD", os.path.join(ROOT, "build")))
try:
    import visgrad
except ImportError:
    print("rows.py: the visgrad module is not built (cmake --build build); no rows figure", file=sys.stderr)
    sys.exit(0)

ORDER = ["naive", "reparam", "edge", "hybrid", "fd"]


def tone(primal):
    return np.clip(primal, 0, 1) ** (1 / 2.2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("name")
    ap.add_argument("--paper", action="store_true")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--pick", default="", help="estimator=spp,… (default: each estimator's smallest spp)")
    args = ap.parse_args()
    rows = read_table(args.name)
    if rows is None:
        return
    pick = dict((k, int(v)) for k, v in (p.split("=") for p in args.pick.split(",") if p))
    cases = list(dict.fromkeys((r["scene"], r["param"]) for r in rows))
    estimators = [e for e in ORDER if any(r["estimator"] == e for r in rows)]
    base = results_dir(args.name)
    grid = []
    for scene, param in cases:
        line = {}
        for est in estimators:
            candidates = [r for r in rows if (r["scene"], r["param"]) == (scene, param) and r["estimator"] == est
                          and r["images"]]
            if est in pick:
                candidates = [r for r in candidates if int(r["spp"]) == pick[est]] or candidates
            if candidates:
                line[est] = min(candidates, key=lambda r: int(r["spp"]))
        if line:
            grid.append((scene, param, line))
    if not grid:
        print(f"rows.py: {args.name}: no images", file=sys.stderr)
        return
    ncols = 2 + len(estimators)
    first_cell = os.path.dirname(os.path.join(base, next(iter(grid[0][2].values()))["images"]))
    if not os.path.exists(os.path.join(first_cell, "reference.exr")):  # EXRs are not committed, only the PNGs
        print(f"rows.py: {first_cell}/reference.exr: not found; run the experiment here first", file=sys.stderr)
        return
    h, w = visgrad.read_exr(os.path.join(first_cell, "reference.exr")).shape[:2]
    inch = max(1.1, w / 90)  # one image pixel per figure pixel at 90 dpi (small images are enlarged)
    fig, axes = plt.subplots(len(grid), ncols, figsize=(inch * ncols, (inch + 0.45) * len(grid)), squeeze=False)
    for i, (scene, param, line) in enumerate(grid):
        cell = os.path.dirname(os.path.join(base, next(iter(line.values()))["images"]))
        ref = visgrad.read_exr(os.path.join(cell, "reference.exr")).mean(axis=2)
        scale = float(np.percentile(np.abs(ref), 99.5)) or 1.0
        axes[i][0].imshow(tone(visgrad.read_exr(os.path.join(cell, "primal.exr"))), interpolation="nearest")
        axes[i][0].set_ylabel(f"{scene}\n{param}", fontsize=7)
        axes[i][1].imshow(ref, cmap="RdBu_r", vmin=-scale, vmax=scale, interpolation="nearest")
        r0 = next(iter(line.values()))
        err = r0.get("reference_error") or ""
        axes[i][1].set_xlabel(f"ref. error {float(err):.3f}" if err else "", fontsize=7)
        for j, est in enumerate(estimators):
            ax = axes[i][2 + j]
            r = line.get(est)
            if r is None:
                ax.set_xlabel("—", fontsize=7)
                continue
            g = visgrad.read_exr(os.path.join(base, os.path.dirname(r["images"]), f"grad_{est}.exr")).mean(axis=2)
            ax.imshow(g, cmap="RdBu_r", vmin=-scale, vmax=scale, interpolation="nearest")
            mae = f"{float(r['mae_rel']):.3f}" if r["mae_rel"] else "zero ref."
            ax.set_xlabel(f"{mae} · {float(r['time_s']):.1f} s", fontsize=7)
        for ax in axes[i]:
            ax.set_xticks([]), ax.set_yticks([])
    spps = {est: sorted({line[est]["spp"] for _, _, line in grid if est in line}, key=int) for est in estimators}
    titles = ["primal", "reference"] + [f"{est} ({'/'.join(spps[est])} spp)" for est in estimators]
    for j, title in enumerate(titles):
        axes[0][j].set_title(title, fontsize=7)
    fig.suptitle(f"{args.name}{' (paper scale)' if args.paper else ''}, {w}×{h}: gradient images\nunder each: "
                 "MAE_rel · time (blue negative, red positive, one scale per row)", fontsize=8)
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.5 / (inch * len(grid) + 0.5)))
    save(fig, f"{args.name}_rows.png", dpi=90)


if __name__ == "__main__":
    main()
