#!/usr/bin/python3
"""Recover an occluder's position from its shadow alone, in pure Python with visgrad's gradients.

The occluder (a flat box) is above the camera's frame: only its shadow on the floor is seen, so the image
depends on its position through visibility only. naive differentiates the path tracer without the boundary
term and gets no gradient from a moving shadow; reparam's reparameterized integrals see it. Each estimator
runs Adam on the mean squared pixel difference to a target rendered at the truth, and the parameter error
|x − x_true| / |x_start − x_true| is printed per iteration.

    PYTHONPATH=build /usr/bin/python3 examples/fit_shadow.py [--iterations 12] [--size 32]
"""
import argparse
import os
import sys

import numpy as np

import visgrad

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "..", "experiments", "scenes", "opt_shadow_cube.json")
PARAM = "occluder.translate.x"


def fit(scene, estimator, target, start, args):
    """Adam (β₁ = 0.5: little momentum) on ½ mean (image − target)², the step in units of |start| (a unit-free learning rate), decayed by
    `decay` per iteration so that the momentum does not carry it far past the minimum."""
    x, m, v = start, 0.0, 0.0
    errors = []
    for k in range(args.iterations + 1):
        at_x = visgrad.set_parameters(scene, {PARAM: x})
        r = visgrad.render(at_x, estimator=estimator, params=[PARAM], spp=args.spp, size=(args.size, args.size),
                           seed=1, threads=args.threads)
        residual = r.primal.astype(np.float64) - target
        loss = float(np.mean(residual**2))
        errors.append(abs(x) / abs(start))
        print(f"{estimator:8s} iteration {k:2d}  x {x:+.4f}  loss {loss:.3e}  parameter error {errors[-1]:.4f}",
              flush=True)
        if k == args.iterations:
            break
        g = float(np.mean(residual * r.gradients[PARAM]))  # d(½ mean r²)/dx
        m = 0.5 * m + 0.5 * g
        v = 0.999 * v + 0.001 * g * g
        mh, vh = m / (1 - 0.5 ** (k + 1)), v / (1 - 0.999 ** (k + 1))
        x -= args.learning_rate * args.decay**k * abs(start) * mh / (np.sqrt(vh) + 1e-12)
    return errors


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--iterations", type=int, default=12)
    ap.add_argument("--size", type=int, default=32, help="image width and height")
    ap.add_argument("--spp", type=int, default=16)
    ap.add_argument("--start", type=float, default=0.3, help="initial offset of occluder.translate.x")
    ap.add_argument("--learning-rate", type=float, default=0.2)
    ap.add_argument("--decay", type=float, default=0.9, help="learning-rate factor per iteration")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--estimators", default="naive,reparam")
    args = ap.parse_args()

    scene = visgrad.load_scene(SCENE)  # the truth: occluder.translate.x = 0
    target = visgrad.render(scene, spp=256, size=(args.size, args.size), seed=7919,
                            threads=args.threads).primal.astype(np.float64)
    final = {}
    for estimator in args.estimators.split(","):
        final[estimator] = fit(scene, estimator, target, args.start, args)[-1]
    print("final parameter error: " + ", ".join(f"{e} {err:.4f}" for e, err in final.items()))


if __name__ == "__main__":
    sys.exit(main())
