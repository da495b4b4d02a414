#!/usr/bin/python3
"""Recover a 64×64 albedo texture from one view with torch.optim.Adam, through visgrad.torch.

A textured square seen from above under a smooth area light. The target is rendered with a pattern of texel
albedos; the fit starts from a uniform texture and runs Adam on the mean squared pixel difference, written in
PyTorch: every iteration is one primal render and one adjoint pass for all 4,096 texels (visgrad.torch's
backward), whatever their number. Prints the loss and the texels' RMS error per iteration.

    PYTHONPATH=build /usr/bin/python3 examples/fit_texture_torch.py [--texture 64] [--iterations 100]
"""
import argparse
import math
import time

import torch

import visgrad
import visgrad.torch


def scene_dict(texture, size):
    return {
        "camera": {"look_at": {"origin": [0, 0, 3], "target": [0, 0, 0], "up": [0, 1, 0]},
                   "fov": 2 * math.degrees(math.atan(1 / 3)), "size": [size, size]},
        "render": {"max_depth": 2},
        "materials": {"canvas": {"type": "diffuse",
                                 "albedo": {"texture": {"resolution": [texture, texture], "value": 0.5}}}},
        "objects": {
            "square": {"shape": {"generator": "rectangle"}, "material": "canvas"},
            "light": {"shape": {"generator": "rectangle"},
                      "transform": {"translate": [0, 0, 4], "rotate": [180, 0, 0], "scale": 3},
                      "emitter": {"type": "smooth_area", "radiance": 6, "band": 0.1}}}}


def pattern(texture):
    """Texel offsets from 0.5: rings and a diagonal band, in [-0.35, 0.35]."""
    i = torch.arange(texture, dtype=torch.float64)
    u, v = torch.meshgrid((i + 0.5) / texture, (i + 0.5) / texture, indexing="xy")
    r = torch.sqrt((u - 0.5) ** 2 + (v - 0.5) ** 2)
    return (0.2 * torch.cos(18 * r) + 0.15 * torch.sign(torch.sin(6 * (u + v)))).flatten()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--texture", type=int, default=64, help="texels per side (default 64)")
    ap.add_argument("--size", type=int, default=64, help="image width and height (default 64)")
    ap.add_argument("--iterations", type=int, default=100)
    ap.add_argument("--spp", type=int, default=4, help="samples per pixel per iteration (default 4)")
    ap.add_argument("--target-spp", type=int, default=256)
    ap.add_argument("--lr", type=float, default=0.03, help="Adam's learning rate, in albedo (default 0.03)")
    ap.add_argument("--decay", type=float, default=0.97, help="the learning rate's factor per iteration")
    ap.add_argument("--estimator", default="naive", help="an albedo moves no edge: naive is exact here")
    ap.add_argument("--threads", type=int, default=0)
    args = ap.parse_args()

    scene = visgrad.load_scene(scene_dict(args.texture, args.size))
    names = visgrad.find_params(scene, ["canvas.albedo.*.*"])
    truth = pattern(args.texture)
    target = torch.from_numpy(visgrad._primal64(visgrad.set_parameters(scene, dict(zip(names, truth.tolist()))),
                                                spp=args.target_spp, seed=1000, threads=args.threads))
    values = torch.zeros(len(names), dtype=torch.float64, requires_grad=True)
    adam = torch.optim.Adam([values], lr=args.lr)
    # A decaying rate: at 4 spp the gradient's noise, not its bias, sets where a constant rate stalls.
    schedule = torch.optim.lr_scheduler.ExponentialLR(adam, gamma=args.decay)
    print(f"{len(names)} texels, {args.size}×{args.size} image, {args.spp} spp, estimator {args.estimator}")
    start = time.time()
    for k in range(args.iterations + 1):
        image = visgrad.torch.render(scene, names, values, estimator=args.estimator, spp=args.spp, seed=k,
                                     threads=args.threads)
        loss = torch.mean((image - target) ** 2)
        error = torch.sqrt(torch.mean((values.detach() - truth) ** 2)).item()
        print(f"iteration {k:3d}  loss {loss.item():.3e}  texel RMS error {error:.4f}  {time.time() - start:6.1f} s",
              flush=True)
        if k == args.iterations:
            break
        adam.zero_grad()
        loss.backward()
        adam.step()
        schedule.step()
        with torch.no_grad():  # albedos stay in [0.02, 0.98]
            values.clamp_(-0.48, 0.48)


if __name__ == "__main__":
    main()
