#!/usr/bin/env python3
"""Writes experiments/scenes/fig8_apple.json and experiments/optimize/fig8_apple.json: paper Fig. 8's apple-like
problem, where glossy reflections carry the shape. The renderer has no layered material (a textured diffuse base
under a glossy coat), so the apple is a rough conductor without texture and only its shape is fitted: a uv
sphere whose truth displacement map gives it an apple's dimpled top, a narrower bottom and five shallow lobes,
on a floor under two smooth area lights whose highlights and whose reflected floor move over its surface as the
shape changes. 6 views of 128 x 128 at 16 spp, the map refined from 8 x 8 to 64 x 64, every estimator given the
same seconds of stepping."""
import math

from fig8_common import orbit_view, write_problem

N_CONTROLS = 16


def truth_displace():
    values = []
    for j in range(N_CONTROLS):
        v = j / (N_CONTROLS - 1)  # 0 at the bottom pole, 1 at the top
        for i in range(N_CONTROLS):
            u = i / N_CONTROLS
            lobes = 0.12 * math.cos(2 * math.pi * 5 * u) * math.sin(math.pi * v)
            dimple = -0.9 * math.exp(-((1 - v) / 0.12) ** 2)  # the stalk's hollow
            shoulder = 0.25 * math.exp(-((v - 0.72) / 0.15) ** 2)
            narrow = -0.3 * math.exp(-(v / 0.3) ** 2)
            values.append(round(lobes + dimple + shoulder + narrow, 4))
    return values


def view(angle_deg, radius=3.4, height=1.6):
    return orbit_view(angle_deg, radius, height, target_z=0.55, fov=32)


scene = {
    "camera": dict(view(-90), size=[32, 32]),
    "render": {"spp": 16, "max_depth": 2},
    "materials": {
        "floor_white": {"type": "diffuse", "albedo": 0.7},
        "apple_red": {"type": "roughconductor", "roughness": 0.12, "specular": [0.9, 0.25, 0.2]},
    },
    "objects": {
        "floor": {"shape": {"generator": "rectangle"}, "transform": {"scale": 3.0}, "material": "floor_white"},
        "apple": {
            "shape": {"generator": "uv_sphere", "segments": 128, "rings": 64,
                      "displace": {"controls": [8, 8], "scale": 0.3}},
            "transform": {"translate": [0, 0, 0.6], "scale": 0.6},
            "material": "apple_red",
        },
        "key_light": {
            "shape": {"generator": "rectangle"},
            "transform": {"translate": [1.3, -1.5, 3.2], "rotate": [-143, 0, 40], "scale": 0.8},
            "emitter": {"type": "smooth_area", "radiance": 10, "band": 0.1},
        },
        "fill_light": {
            "shape": {"generator": "rectangle"},
            "transform": {"translate": [-1.6, 0.9, 3.0], "rotate": [-143, 0, -120], "scale": 0.6},
            "emitter": {"type": "smooth_area", "radiance": 6, "band": 0.1},
        },
    },
    "emitters": {"sky": {"type": "constant", "radiance": 0.15}},
}

spec = {
    "name": "fig8_apple",
    "description": "Paper Fig. 8 (b): an apple-like rough conductor (a uv sphere whose truth displacement map "
                   "gives it a dimpled top, a narrower bottom and five shallow lobes) on a floor under two smooth "
                   "area lights, so that its highlights and the floor it reflects carry its shape; the shape "
                   "recovered coarse to fine from views around it, starting from the plain sphere; no texture "
                   "(the renderer has no layered material). Adam on the stacked views' residuals, a Laplacian "
                   "smoothness penalty, a new seed every step and a rate falling to a tenth over each stage; "
                   "every estimator gets 300 s of stepping, shared among the stages as their iteration counts "
                   "are. Written by make_fig8_apple.py.",
    "scene": "../scenes/fig8_apple.json",
    "surface": {
        "object": "apple",
        "controls": [8, 16, 32, 64], "iterations": [30, 30, 20, 20],
        "truth": {"controls": N_CONTROLS, "displace": truth_displace()},
        "smoothness": 0.3,
    },
    "views": [view(-90 + 60 * k) for k in range(6)],
    "novel_view": view(-60, radius=3.0, height=2.6),
    "size": [128, 128], "spp": 16, "target_spp": 256,
    "solver": "adam", "learning_rate": 1.0, "fresh_seeds": True, "rate_decay": 0.1, "time_budget": 300,
    "estimators": ["naive", "reparam", "edge", "hybrid"],
    "snapshots": [0],
    "quick": {
        "size": [32, 32], "spp": 16, "target_spp": 128, "time_budget": 0,
        "views": [view(-90 + 120 * k) for k in range(3)],
        "surface": {
            "object": "apple",
            "controls": [8], "iterations": [30],
            "truth": {"controls": N_CONTROLS, "displace": truth_displace()},
            "smoothness": 0.3,
        },
        "estimators": ["naive", "reparam", "edge"],
        "snapshots": [0, 30],
    },
}

write_problem("fig8_apple", scene, spec)
