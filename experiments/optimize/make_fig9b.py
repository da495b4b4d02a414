#!/usr/bin/env python3
"""Writes experiments/scenes/fig9b_moon.json and experiments/optimize/fig9b.json: paper Fig. 9b's problem, a
diffuse cratered surface (like the photo of the Moon the paper uses) recovered as a heightfield from one image
under a fixed smooth directional light 15 degrees over the horizon, so that the craters' rims cast shadows into their
bowls. The light's intensity is not taken from the truth: the target is the truth rendered three times as bright
as the scene's sun makes it (target_scale), and each render of the fit is scaled to the target's mean luminance. 128 x 128, 16 spp,
coarse to fine up to 33 x 33 controls, every estimator given the same seconds of stepping."""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
N = 129  # vertices per side

# (centre x, centre y, radius, depth) in the terrain's [-1, 1]² square, object units
CRATERS = [(-0.35, 0.3, 0.38, 0.08), (0.42, -0.25, 0.3, 0.065), (0.3, 0.52, 0.2, 0.045),
           (-0.5, -0.45, 0.24, 0.05), (0.05, -0.05, 0.14, 0.03), (-0.05, 0.72, 0.12, 0.025),
           (0.7, 0.2, 0.12, 0.025)]


def height(x, y):
    h = 0.0
    for cx, cy, r, d in CRATERS:
        s = math.hypot(x - cx, y - cy) / r
        bowl = d * (s * s - 1) if s < 1 else 0.0
        rim = 0.25 * d * math.exp(-((s - 1) / 0.25) ** 2)
        h += bowl + rim
    # fade to 0 at the border, which the fit holds fixed
    fade = min(1.0, (1 - abs(x)) / 0.15) * min(1.0, (1 - abs(y)) / 0.15)
    return round(h * max(0.0, fade), 5)


def heights():
    return [height(2 * i / (N - 1) - 1, 2 * j / (N - 1) - 1) for j in range(N) for i in range(N)]


def sun(elevation_deg, azimuth_deg, irradiance):
    e, a = math.radians(elevation_deg), math.radians(azimuth_deg)
    return {"type": "vmf_directional",
            "direction": [round(math.cos(e) * math.cos(a), 4), round(math.cos(e) * math.sin(a), 4),
                          round(math.sin(e), 4)],
            "irradiance": irradiance, "kappa": 300}


IRRADIANCE = 12.0
scene = {
    "camera": {"look_at": {"origin": [0, -0.6, 4.2], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 30,
               "size": [32, 32]},
    "render": {"spp": 16, "max_depth": 2},
    "materials": {"regolith": {"type": "diffuse", "albedo": 0.6}},
    "objects": {"terrain": {"shape": {"generator": "heightfield", "resolution": [N, N], "heights": heights()},
                            "material": "regolith"}},
    "emitters": {"sun": sun(15, 200, IRRADIANCE)},
}

spec = {
    "name": "fig9b",
    "description": "Paper Fig. 9b: a diffuse cratered surface (seven rimmed bowls on a 129 x 129 grid) recovered "
                   "from one image under a fixed smooth directional light 15 degrees above the horizon, whose rims "
                   "cast shadows into the bowls; the light's intensity estimated from the mean luminance of the "
                   "rendered and target images (the target is three times as bright as the scene's sun makes it), starting "
                   "flat, coarse to fine on 5 x 5 to 33 x 33 controls, Adam with a new seed every step; every "
                   "estimator gets 180 s of stepping. Written by make_fig9b.py.",
    "scene": "../scenes/fig9b_moon.json",
    "heightfield": {"object": "terrain", "controls": [5, 9, 17, 33], "iterations": [40, 40, 40, 40],
                    "height_scale": 0.05, "smoothness": 0.05},
    "size": [128, 128], "spp": 16, "target_spp": 1024,
    "solver": "adam", "learning_rate": 0.5, "fresh_seeds": True, "rate_decay": 0.1, "time_budget": 180,
    "match_mean_luminance": True, "target_scale": 3.0,
    "estimators": ["naive", "reparam", "edge", "hybrid"],
    "snapshots": [0],
    "quick": {"size": [24, 24], "spp": 4, "target_spp": 64, "time_budget": 0,
              "heightfield": {"object": "terrain", "controls": [3, 5], "iterations": [4, 4]},
              "estimators": ["naive", "reparam"]},
}

with open(os.path.join(HERE, "..", "scenes", "fig9b_moon.json"), "w") as f:
    json.dump(scene, f)
    f.write("\n")
with open(os.path.join(HERE, "fig9b.json"), "w") as f:
    json.dump(spec, f, indent=1)
    f.write("\n")
