"""What the Fig. 8 problem generators (make_fig8_*.py) share: cameras on a circle around the object, and
writing the scene and the spec."""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def orbit_view(angle_deg, radius, height, target_z, fov):
    """A camera at angle_deg on a circle of `radius` around the z axis, `height` up, looking at (0, 0, target_z)."""
    a = math.radians(angle_deg)
    return {"look_at": {"origin": [round(radius * math.cos(a), 4), round(radius * math.sin(a), 4), height],
                        "target": [0, 0, target_z], "up": [0, 0, 1]}, "fov": fov}


def write_json(path, data):
    with open(path, "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")


def write_problem(name, scene, spec):
    """experiments/scenes/NAME.json and experiments/optimize/NAME.json."""
    write_json(os.path.join(HERE, "..", "scenes", name + ".json"), scene)
    write_spec(name, spec)


def write_spec(name, spec):
    """experiments/optimize/NAME.json alone (a variant of a problem whose scene is written)."""
    write_json(os.path.join(HERE, name + ".json"), spec)
