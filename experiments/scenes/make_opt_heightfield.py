#!/usr/bin/env python3
"""Writes opt_heightfield.json: a diffuse 33 x 33 heightfield with a few smooth craters and mounds (the ground
truth of experiments/optimize/heightfield.json), seen from above under a smooth directional light 20 degrees
above the horizon, so that slopes turned away from the light fall into shadow. Run from this folder."""
import json
import math

N = 33
# (centre u, centre v, height, radius): Gaussian mounds (> 0) and hollows (< 0) in object units.
FEATURES = [(-0.45, 0.35, 0.32, 0.26), (0.4, -0.3, -0.3, 0.28), (0.4, 0.5, 0.2, 0.18), (-0.3, -0.5, -0.18, 0.2)]


def height(x, y):
    h = sum(a * math.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * r * r)) for cx, cy, a, r in FEATURES)
    edge = min(1.0, (1 - max(abs(x), abs(y))) / 0.15)  # flat at the border: the outline does not move
    return round(h * max(edge, 0.0), 5)


heights = [height(2 * i / (N - 1) - 1, 2 * j / (N - 1) - 1) for j in range(N) for i in range(N)]
scene = {
    "camera": {"look_at": {"origin": [0, -0.8, 4.2], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 31,
               "size": [32, 32]},
    "render": {"spp": 16, "max_depth": 2},
    "materials": {"regolith": {"type": "diffuse", "albedo": 0.6}},
    "objects": {"terrain": {"shape": {"generator": "heightfield", "resolution": [N, N], "heights": heights},
                            "material": "regolith"}},
    "emitters": {"sun": {"type": "vmf_directional", "direction": [0.814, 0.47, 0.342], "irradiance": 6,
                         "kappa": 300}},
}
rows = ",\n".join("    " + ", ".join(str(h) for h in heights[j * N:(j + 1) * N]) for j in range(N))
scene["objects"]["terrain"]["shape"]["heights"] = "HEIGHTS"
text = json.dumps(scene, indent=1).replace('"HEIGHTS"', "[\n" + rows + "\n   ]")
with open("opt_heightfield.json", "w") as f:
    f.write(text + "\n")
