#!/usr/bin/python3
"""The gradient of one loss for K parameters: the adjoint pass against K, and against fd at equal time.

experiments/scenes/many_params.json at 64×64 and 4 spp (2 threads) with its floor texture at 256² (texels,
K = 1 … 65,536) or its sphere's displacement map at 64² (controls, K = 1 … 4,096); the first K parameters of the
kind in `visgrad params` order. The loss is L(θ) = ⟨A, I(θ)⟩ with A the adjoint of the L2 loss against a target
rendered with the texture and the map perturbed (A fixed, from 1024-spp renders), so that its fd reference is
well defined:

- time: visgrad.backward for all K, best of 3, per estimator; fd (two renders per parameter, each contracted)
  where it is affordable (K ≤ --fd-max-k);
- accuracy: each estimator's g on 24 random parameters of the largest K against per-parameter fd of L at 1024
  spp (common random numbers; eps 0.02 for texels, 0.3 for controls), as relative L2 error over the subset and
  averaged over 4 seeds; the reference's own error is that of a second reference with another seed;
- equal time: fd's error when its 2K renders get the time the estimator took (its 4-spp error scaled by
  √(4 / spp)); "—" where that leaves fd under 1 spp. crossover K: the smallest K of the sweep from which on the
  estimator is more accurate than fd at equal time;
- memory: peak RSS of `visgrad render --target` (its own process) at the smallest and the largest K.

Writes results/adjoint/many_params.{csv,md} and plots/adjoint_many_params.png (about 12 minutes on 2 cores).

    PYTHONPATH=build /usr/bin/python3 experiments/adjoint_many_params.py [--quick]
"""
import argparse
import json
import math
import os
import subprocess
import tempfile
import time

import numpy as np

import visgrad

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
ESTIMATORS = ["naive", "reparam", "edge", "hybrid"]


def scene_text(texels, controls):
    with open(os.path.join(ROOT, "experiments", "scenes", "many_params.json")) as f:
        j = json.load(f)
    j["materials"]["floor_white"]["albedo"]["texture"]["resolution"] = [texels, texels]
    j["objects"]["object"]["shape"]["displace"]["controls"] = [controls, controls]
    j["camera"]["size"] = [64, 64]
    return j


def relative_error(g, ref):
    return float(np.linalg.norm(g - ref) / np.linalg.norm(ref))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="K up to 4096, 256 spp references (about 2 minutes)")
    ap.add_argument("--fd-max-k", type=int, default=256, help="the largest K fd is timed at (default 256)")
    ap.add_argument("--out", default=os.path.join(ROOT, "results", "adjoint"))
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    ref_spp = 256 if args.quick else 1024
    kinds = {
        "texels": dict(scene=scene_text(256, 16), prefix="floor_white.albedo.", eps=0.02,
                       ks=[1, 16, 256, 4096] + ([] if args.quick else [65536])),
        "controls": dict(scene=scene_text(16, 64), prefix="object.displace.", eps=0.3, ks=[1, 16, 256, 4096]),
    }
    rows, accuracy = [], {}
    tmp = tempfile.mkdtemp(prefix="visgrad-adjoint-")
    for kind, spec in kinds.items():
        scene_file = os.path.join(tmp, kind + ".json")
        with open(scene_file, "w") as f:
            json.dump(spec["scene"], f)
        scene = visgrad.load_scene(scene_file)
        names = [p.name for p in visgrad.params(scene) if p.name.startswith(spec["prefix"])]
        # The loss's adjoint: the L2 loss at θ₀ against the scene with every parameter of the kind perturbed.
        rng = np.random.default_rng(1)
        amplitude = 0.15 if kind == "texels" else 0.5
        truth = visgrad.set_parameters(scene, dict(zip(names, rng.uniform(-amplitude, amplitude, len(names)))))
        target = visgrad._primal64(truth, spp=ref_spp, seed=77, threads=args.threads)
        primal = visgrad._primal64(scene, spp=ref_spp, seed=78, threads=args.threads)
        adjoint = 2 * (primal - target) / primal.size
        # Time against K.
        t0 = time.time()
        visgrad._primal64(scene, spp=4, threads=args.threads)
        render_s = min(_timed(lambda: visgrad._primal64(scene, spp=4, threads=args.threads)) for _ in range(3))
        for k in spec["ks"]:
            for est in ESTIMATORS + (["fd"] if k <= args.fd_max_k else []):
                run = lambda: visgrad.backward(scene, adjoint, estimator=est, params=names[:k], spp=4,
                                               threads=args.threads, options={"fd_eps": spec["eps"]})
                best = min(_timed(run) for _ in range(1 if est == "fd" and k > 16 else 3))
                rows.append(dict(kind=kind, estimator=est, K=k, time_s=best))
                print(f"{kind} K={k} {est}: {best:.3f} s", flush=True)
        rows.append(dict(kind=kind, estimator="primal", K=0, time_s=render_s))
        # Accuracy on a random subset, against per-parameter fd of ⟨A, I⟩.
        subset = sorted(rng.choice(len(names), size=24, replace=False))
        sub = [names[i] for i in subset]
        refs = []
        for seed in (1000, 2000):
            _, ref = visgrad.backward(scene, adjoint, estimator="fd", params=sub, spp=ref_spp, seed=seed,
                                      threads=args.threads, options={"fd_eps": spec["eps"]})
            refs.append(ref)
        ref_error = relative_error(refs[1], refs[0])
        errors = {}
        for est in ESTIMATORS + ["fd"]:
            e = [relative_error(visgrad.backward(scene, adjoint, estimator=est, params=sub, spp=4, seed=s,
                                                 threads=args.threads, options={"fd_eps": spec["eps"]})[1], refs[0])
                 for s in range(4)]
            errors[est] = float(np.mean(e))
        accuracy[kind] = dict(reference_error=ref_error, errors=errors, render_s=render_s)
        print(f"{kind}: reference error {ref_error:.4f}, errors {errors} ({time.time() - t0:.0f} s)", flush=True)
    # Memory: the CLI in its own process at the smallest and largest K.
    memory = []
    for kind, spec in kinds.items():
        scene_file = os.path.join(tmp, kind + ".json")
        cli = os.path.join(os.environ.get("VISGRAD_BUILD", os.path.join(ROOT, "build")), "visgrad")
        subprocess.run([cli, "render", scene_file, "--spp", "64", "--seed", "5", "--quiet", "--out",
                        os.path.join(tmp, "target")], check=True)
        for est in ESTIMATORS:
            for k in (spec["ks"][0], spec["ks"][-1]):
                names_k = visgrad.find_params(visgrad.load_scene(scene_file), [spec["prefix"] + "*.*"])
                # All of them by their glob (a list of 65,536 names is longer than one argument may be).
                param = spec["prefix"] + "*.*" if k == len(names_k) else ",".join(names_k[:k])
                out = os.path.join(tmp, "mem")
                # Through a shell that forks it: a process exec'd straight from this one would report this
                # one's peak (Linux carries the parent's high-water mark across fork and exec).
                subprocess.run(["sh", "-c", '"$@"; exit $?', "sh", cli, "render", scene_file, "--estimator", est,
                                "--param", param, "--spp", "4", "--threads", str(args.threads), "--target",
                                os.path.join(tmp, "target", "primal.exr"), "--quiet", "--out", out], check=True)
                with open(os.path.join(out, "run.json")) as f:
                    r = json.load(f)
                memory.append(dict(kind=kind, estimator=est, K=k, peak_rss_mb=r["peak_rss_mb"],
                                   adjoint_time_s=r["adjoint_time_s"]))
    write_outputs(args.out, rows, accuracy, memory, kinds)


def _timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def write_outputs(out, rows, accuracy, memory, kinds):
    with open(os.path.join(out, "many_params.csv"), "w") as f:
        f.write("kind,estimator,K,time_s\n")
        for r in rows:
            f.write(f"{r['kind']},{r['estimator']},{r['K']},{r['time_s']:.5f}\n")
    with open(os.path.join(out, "memory.csv"), "w") as f:
        f.write("kind,estimator,K,peak_rss_mb,adjoint_time_s\n")
        for r in memory:
            f.write(f"{r['kind']},{r['estimator']},{r['K']},{r['peak_rss_mb']:.1f},{r['adjoint_time_s']:.4f}\n")
    md = ["# The adjoint pass against K (`experiments/adjoint_many_params.py`)", "",
          "64×64, 4 spp, 2 threads; time of `visgrad.backward` for all K (best of 3), and the one-render primal.", ""]
    for kind, spec in kinds.items():
        t = {(r["estimator"], r["K"]): r["time_s"] for r in rows if r["kind"] == kind}
        ks = spec["ks"]
        acc = accuracy[kind]
        md += [f"## {kind}", "", f"primal render: {acc['render_s']:.3f} s; the reference's own error (relative L2 "
               f"over the subset): {acc['reference_error']:.4f}", "",
               "| estimator | " + " | ".join(f"K = {k}" for k in ks) + f" | K = {ks[-1]} ÷ K = 1 | error | "
               "fd at equal time, per K | crossover K |",
               "|---" * (len(ks) + 5) + "|"]
        fd_err4 = acc["errors"]["fd"]
        for est in ESTIMATORS + ["fd"]:
            times = [t.get((est, k)) for k in ks]
            cells = [f"{x:.3f}" if x is not None else "—" for x in times]
            ratio = f"{times[-1] / times[0]:.2f}" if times[-1] is not None else "—"
            err = acc["errors"][est]
            if est == "fd":
                md.append(f"| fd | " + " | ".join(cells) + f" | {ratio} | {err:.4f} | — | — |")
                continue
            fd_eq, crossover = [], None
            for k, x in zip(ks, times):
                spp = x / (2 * k * acc["render_s"] / 4)  # fd's spp for 2K renders in the estimator's time
                fd_eq.append(fd_err4 * math.sqrt(4 / spp) if spp >= 1 else None)
            for i in range(len(ks)):
                if all(e is None or err < e for e in fd_eq[i:]):
                    crossover = ks[i]
                    break
            eq = ", ".join(f"{e:.3f}" if e is not None else "—" for e in fd_eq)
            md.append(f"| {est} | " + " | ".join(cells) + f" | {ratio} | {err:.4f} | {eq} | "
                      f"{crossover if crossover is not None else 'none'} |")
        md += [""]
    md += ["## peak memory (`visgrad render --target`, its own process)", "",
           "| kind | estimator | K = 1 (MiB) | largest K | peak RSS (MiB) | ratio |", "|---|---|---|---|---|---|"]
    for i in range(0, len(memory), 2):
        a, b = memory[i], memory[i + 1]
        md.append(f"| {a['kind']} | {a['estimator']} | {a['peak_rss_mb']:.1f} | {b['K']} | {b['peak_rss_mb']:.1f} | "
                  f"{b['peak_rss_mb'] / a['peak_rss_mb']:.2f} |")
    with open(os.path.join(out, "many_params.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, axes = plt.subplots(1, len(kinds), figsize=(5 * len(kinds), 3.8))
    for ax, (kind, spec) in zip(axes, kinds.items()):
        for est in ESTIMATORS + ["fd"]:
            pts = sorted((r["K"], r["time_s"]) for r in rows if r["kind"] == kind and r["estimator"] == est)
            if pts:
                ax.loglog(*zip(*pts), marker="o", label=est)
        ax.set_title(f"{kind}: loss gradient of all K")
        ax.set_xlabel("K")
        ax.set_ylabel("time (s)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.join(ROOT, "plots"), exist_ok=True)
    fig.savefig(os.path.join(ROOT, "plots", "adjoint_many_params.png"), dpi=110)


if __name__ == "__main__":
    main()
