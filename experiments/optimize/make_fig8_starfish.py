#!/usr/bin/env python3
"""Writes experiments/scenes/fig8_starfish.json, experiments/optimize/fig8_starfish.json and
experiments/optimize/fig8_starfish_600s.json: paper Fig. 8's starfish-like problem. A flattened uv sphere on a
floor whose truth displacement map pushes four thin arms out of its equator (a one-node ridge of a 16 × 16 map
every fourth column), with a smooth albedo pattern on its top, under a smooth area light that makes the arms cast
shadows; views around it at 50 degrees elevation. At the paper's scale: 6 views of 128 × 128 at 16 spp, the
displacement map refined to 64 × 64 and the texture to 128 × 128, every estimator given the same seconds of
stepping. The 600-s spec is the same problem with twice the budget, the emitter convolution and the texels'
rate warmed up on refined stages."""
import math

from fig8_common import orbit_view, write_problem, write_spec

N_CONTROLS, N_TEXTURE = 16, 16


def truth_displace():
    band = {7: 1.0, 8: 1.0, 6: 0.4, 9: 0.4}  # rows of v around the equator (v = j / 15)
    values = []
    for j in range(N_CONTROLS):
        for i in range(N_CONTROLS):
            arm = 1.0 if i % 4 == 0 else 0.0  # u = i / 16: an arm every quarter turn, one node wide
            values.append(round(1.6 * arm * band.get(j, 0.0), 4))
    return values


def truth_albedo():
    values = []
    for j in range(N_TEXTURE):
        for i in range(N_TEXTURE):
            u, v = (i + 0.5) / N_TEXTURE, (j + 0.5) / N_TEXTURE
            # a two-lobed pattern over the top half, fading towards the equator and zero below it
            top = max(0.0, math.cos(math.pi * v)) ** 0.5
            values.append(round(0.3 * top * math.cos(2 * math.pi * 2 * u + 0.6), 4))
    return values


def view(angle_deg, radius=3.6, height=3.0):
    return orbit_view(angle_deg, radius, height, target_z=0.25, fov=40)


scene = {
    "camera": dict(view(-90), size=[32, 32]),
    "render": {"spp": 16, "max_depth": 2},
    "materials": {
        "floor_white": {"type": "diffuse", "albedo": 0.7},
        "star_albedo": {"type": "diffuse", "albedo": {"texture": {"resolution": [8, 8], "value": 0.5}}},
    },
    "objects": {
        "floor": {"shape": {"generator": "rectangle"}, "transform": {"scale": 3.0}, "material": "floor_white"},
        "star": {
            "shape": {"generator": "uv_sphere", "segments": 128, "rings": 64,
                      "displace": {"controls": [8, 8], "scale": 0.5}},
            "transform": {"translate": [0, 0, 0.4], "scale": [0.8, 0.8, 0.25]},
            "material": "star_albedo",
        },
        "light": {
            "shape": {"generator": "rectangle"},
            "transform": {"translate": [0.7, -0.5, 3.6], "rotate": [180, 0, 0], "scale": 0.7},
            "emitter": {"type": "smooth_area", "radiance": 14, "band": 0.1},
        },
    },
}

spec = {
    "name": "fig8_starfish",
    "description": "Paper Fig. 8 (a): a starfish-like object (a flattened uv sphere whose truth displacement map "
                   "pushes four thin arms out of its equator) with an albedo pattern on its top, on a floor under "
                   "a smooth area light, so that the arms are thin silhouettes and cast shadows; shape and texture "
                   "recovered coarse to fine from views around it, starting from the plain flattened sphere with a "
                   "uniform albedo, the texture a stage behind the map until the last; Adam on the stacked views' residuals, a Laplacian smoothness penalty on both "
                   "grids, a new seed every step and a rate falling to a tenth over each stage; every estimator gets "
                   "300 s of stepping, shared among the stages as their iteration counts are. Written by "
                   "make_fig8_starfish.py.",
    "scene": "../scenes/fig8_starfish.json",
    "surface": {
        "object": "star", "material": "star_albedo",
        # The texture lags the map until the last stage, as the paper (§ 7) keeps it coarser than the map early
        # on, so that the texels do not take up the misfit of a shape still without its arms: at 300 s that
        # took naive's texture error from 0.48 to 0.28 and edge's from 0.43 to 0.33 (results/README §
        # fig8_starfish).
        "controls": [8, 16, 32, 64], "texture": [8, 8, 16, 128], "iterations": [30, 30, 20, 20],
        "truth": {"controls": N_CONTROLS, "displace": truth_displace(),
                  "texture": N_TEXTURE, "albedo": truth_albedo()},
        "smoothness": 0.3,
    },
    "views": [view(-90 + 60 * k) for k in range(6)],
    "novel_view": view(-60, radius=3.2, height=2.2),
    "size": [128, 128], "spp": 16, "target_spp": 256,
    "solver": "adam", "learning_rate": 1.0, "fresh_seeds": True, "rate_decay": 0.1, "time_budget": 300,
    "estimators": ["naive", "reparam", "edge", "hybrid"],
    "snapshots": [0],
    "quick": {
        "size": [32, 32], "spp": 16, "target_spp": 128, "time_budget": 0,
        "views": [view(-90 + 120 * k) for k in range(3)],
        "surface": {
            "object": "star", "material": "star_albedo",
            "controls": [8], "texture": [8], "iterations": [30],
            "truth": {"controls": N_CONTROLS, "displace": truth_displace(),
                      "texture": N_TEXTURE, "albedo": truth_albedo()},
            "smoothness": 0.3,
        },
        "estimators": ["naive", "reparam", "edge"],
        "snapshots": [0, 30],
    },
}

write_problem("fig8_starfish", scene, spec)

# At 600 s, with the emitter convolution (which removes reparam's push on the hidden controls below the arms)
# and the texels' rate warmed up on refined stages (Adam's first full-rate step after the 128² refinement
# raised the texture error by 0.009–0.017): the settings under which edge, hybrid and reparam end below 0.3 of
# the start's texture error (results/README § fig8_starfish_600s).
spec_600s = dict(spec, name="fig8_starfish_600s", time_budget=600, rate_warmup=5, rate_warmup_on="texels",
                 estimator_options={"emitter-convolution": True})
spec_600s["description"] = spec["description"].replace("300 s of stepping", "600 s of stepping").replace(
    "Written by", "Reparam and hybrid use the emitter convolution; after the first stage the texels' rate rises "
    "over 5 steps. Written by")
write_spec("fig8_starfish_600s", spec_600s)
