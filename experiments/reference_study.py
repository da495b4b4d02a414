#!/usr/bin/python3
"""How good are the fd references? For the Fig. 3 scenes and shadow.json at the paper-scale size, fd gradients
at steps h and h/2 (bias: the O(h²) term of central differences) and at two independent seeds (noise), the
Richardson extrapolation (4·g(h/2) − g(h))/3, and edge sampling at high spp as an independent unbiased reference
against each. Writes results/references/{table.csv,table.md}; renders are kept as .npy under
results/references/cache/ (gitignored), so a stopped run resumes where it was.

    PYTHONPATH=build /usr/bin/python3 experiments/reference_study.py [--size 128] [--spp 2048] [--edge-spp 512]
"""
import argparse
import csv
import os
import sys
import time

import numpy as np

import visgrad

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
CASES = [  # (scene, parameter, class of scene for the recommendation)
    ("fig3_sharp", "object.translate.x", "direct, silhouettes"),
    ("fig3_smooth", "object.translate.x", "direct, silhouettes"),
    ("fig3_shadow", "object.translate.x", "direct, shadows"),
    ("shadow", "occluder.translate.x", "direct, shadows"),
    ("fig3_glossy", "object.translate.x", "indirect, glossy"),
    ("fig3_dielectric", "object.translate.x", "indirect, refraction"),
]
STEPS = [0.03, 0.01, 0.003]
SEED_A, SEED_B = 1000003, 2000003  # compare's reference and independent-reference seed offsets


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--spp", type=int, default=2048, help="fd reference spp")
    ap.add_argument("--edge-spp", type=int, default=512, help="spp of the edge-sampling reference")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "references"))
    ap.add_argument("--cases", default="", help="comma-separated scene names (default: all)")
    args = ap.parse_args()
    cache = os.path.join(args.out, "cache")
    os.makedirs(cache, exist_ok=True)
    wanted = set(args.cases.split(",")) if args.cases else None
    size = (args.size, args.size)
    started = time.time()

    def rendered(scene, name, estimator, param, spp, seed, options):
        """A gradient image, from the cache or rendered (and cached)."""
        key = f"{name}_{param}_{estimator}_{args.size}_{spp}_{seed}_" + "_".join(
            f"{k}{v}" for k, v in sorted(options.items()))
        path = os.path.join(cache, key + ".npy")
        if os.path.exists(path):
            return np.load(path)
        t = time.time()
        g = visgrad.render(scene, estimator=estimator, params=[param], spp=spp, size=size, seed=seed,
                           threads=args.threads, options=options).gradients[param].astype(np.float64)
        np.save(path + ".tmp.npy", g)
        os.replace(path + ".tmp.npy", path)
        print(f"  {name} {estimator} {options} seed {seed}: {time.time() - t:.1f} s "
              f"({time.time() - started:.0f} s so far)", file=sys.stderr, flush=True)
        return g

    rows = []
    for name, param, kind in CASES:
        if wanted and name not in wanted:
            continue
        scene = visgrad.load_scene(os.path.join(ROOT, "experiments", "scenes", name + ".json"))
        edge = rendered(scene, name, "edge", param, args.edge_spp, SEED_B + 17, {})
        for h in STEPS:
            fd = lambda eps, seed: rendered(scene, name, "fd", param, args.spp, seed, {"fd_eps": eps})
            g_h, g_h2, g_h_b = fd(h, SEED_A), fd(h / 2, SEED_A), fd(h, SEED_B)
            g_h2_b = fd(h / 2, SEED_B)
            rich, rich_b = (4 * g_h2 - g_h) / 3, (4 * g_h2_b - g_h_b) / 3
            m = visgrad.mae_rel
            rows.append({
                "scene": name, "param": param, "class": kind, "h": h, "spp": args.spp, "size": args.size,
                "step_h_vs_h2": m(g_h, g_h2),          # bias and noise of halving the step
                "seed_noise_h": m(g_h_b, g_h),         # the reference_error of compare at step h
                "seed_noise_h2": m(g_h2_b, g_h2),
                "seed_noise_richardson": m(rich_b, rich),
                "edge_vs_fd_h": m(edge, g_h),
                "edge_vs_fd_h2": m(edge, g_h2),
                "edge_vs_richardson": m(edge, rich),
                "fd_h_vs_edge": m(g_h, edge),          # fd judged by edge's scale
                "edge_spp": args.edge_spp,
            })
            print(f"{name} h={h}: step {rows[-1]['step_h_vs_h2']:.4f}, seeds {rows[-1]['seed_noise_h']:.4f}, "
                  f"edge vs fd {rows[-1]['edge_vs_fd_h']:.4f}", file=sys.stderr, flush=True)

    if not rows:
        sys.exit(f"reference_study.py: no case matches --cases {args.cases!r}")
    fields = list(rows[0].keys())
    with open(os.path.join(args.out, "table.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    write_markdown(rows, args, time.time() - started)


def write_markdown(rows, args, wall):
    md = [f"# fd references: their own error\n",
          f"{args.size}×{args.size}, fd at {args.spp} spp, edge at {args.edge_spp} spp; MAE_rel (the paper's Fig. 3 "
          f"metric) between pairs of references. `seeds`: two fd references of the same step and spp, independent "
          f"seeds (what `compare` reports as `reference_error`); `h vs h/2`: the same seed, half the step; "
          f"`Richardson`: (4·g(h/2) − g(h))/3. `edge vs …`: edge sampling at high spp (unbiased, independent "
          f"noise) against each. Made by `experiments/reference_study.py` in {wall:.0f} s (2 cores).\n",
          "| scene | h | h vs h/2 | seeds (h) | seeds (h/2) | seeds (Richardson) | edge vs fd(h) | edge vs fd(h/2) "
          "| edge vs Richardson |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['scene']} | {r['h']} | {r['step_h_vs_h2']:.4f} | {r['seed_noise_h']:.4f} | "
                  f"{r['seed_noise_h2']:.4f} | {r['seed_noise_richardson']:.4f} | {r['edge_vs_fd_h']:.4f} | "
                  f"{r['edge_vs_fd_h2']:.4f} | {r['edge_vs_richardson']:.4f} |")
    md.append("\n## Recommendation per scene class\n")
    md.append("Per class, the step and method whose worse of (seed noise, disagreement with edge) is smallest; "
              "the disagreement with edge includes edge's own noise, so it bounds the reference's error from "
              "above:\n")
    md.append("| class | scenes | step | method | its seed noise | edge vs it |")
    md.append("|---|---|---|---|---|---|")
    classes = {}
    for r in rows:
        classes.setdefault(r["class"], []).append(r)
    for kind, rs in classes.items():
        best = None
        for r in rs:
            for method, noise, against_edge in (("fd", r["seed_noise_h"], r["edge_vs_fd_h"]),
                                                ("fd-richardson", r["seed_noise_richardson"],
                                                 r["edge_vs_richardson"])):
                score = max(noise, against_edge)
                if best is None or score < best[0]:
                    best = (score, r["h"], method, noise, against_edge)
        # the same choice for the whole class: the mean over its scenes of the chosen setting
        chosen = [r for r in rs if r["h"] == best[1]]
        key_noise = "seed_noise_h" if best[2] == "fd" else "seed_noise_richardson"
        key_edge = "edge_vs_fd_h" if best[2] == "fd" else "edge_vs_richardson"
        md.append(f"| {kind} | {', '.join(sorted({r['scene'] for r in rs}))} | {best[1]} | {best[2]} at "
                  f"{args.spp} spp | {np.mean([r[key_noise] for r in chosen]):.4f} | "
                  f"{np.mean([r[key_edge] for r in chosen]):.4f} |")
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write("\n".join(md) + "\n")


if __name__ == "__main__":
    sys.exit(main())
