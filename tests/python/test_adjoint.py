"""The adjoint request from Python: visgrad.backward against the forward gradient images and the CLI's
gradient.csv, and its errors (visgrad.torch: test_torch.py)."""
import csv
import os
import subprocess

import numpy as np
import pytest

import visgrad
from conftest import BUILD, ROOT

CLI = os.path.join(BUILD, "visgrad")
MANY = os.path.join(ROOT, "experiments", "scenes", "many_params.json")
SHADOW = os.path.join(ROOT, "experiments", "scenes", "shadow.json")


def adjoint_of(shape, seed=3):
    return np.random.default_rng(seed).uniform(-1, 1, size=shape)


@pytest.mark.parametrize("estimator", ["naive", "edge"])
def test_backward_equals_the_forward_images_contracted(estimator):
    s = visgrad.load_scene(MANY)
    params = ["floor_white.albedo.[4-7].2", "object.translate.x", "object.displace.3.3"]
    a = adjoint_of((16, 16, 3))
    names, g = visgrad.backward(s, a, estimator=estimator, params=params, spp=2, size=(16, 16), seed=5, threads=2)
    assert g.dtype == np.float64 and g.shape == (len(names),) and len(names) == 6
    r = visgrad.render(s, estimator=estimator, params=names, spp=2, size=(16, 16), seed=5, threads=2)
    for name, value in zip(names, g):
        jac = r.gradients[name].astype(np.float64)  # the EXRs' float32: agreement to float precision
        expected = float(np.sum(a * jac))
        assert value == pytest.approx(expected, rel=1e-5, abs=1e-6 * float(np.sum(np.abs(a * jac))) + 1e-12), name
    assert np.count_nonzero(g) == len(g)


def test_backward_equals_the_cli_gradient_csv(tmp_path):
    # The CLI's --target forms 2 (I − T) / n from its primal: from Python, the same adjoint from _primal64.
    target = tmp_path / "target"
    subprocess.run([CLI, "render", MANY, "--size", "12x12", "--spp", "2", "--seed", "9", "--quiet", "--out",
                    str(target)], check=True)
    out = tmp_path / "out"
    subprocess.run([CLI, "render", MANY, "--size", "12x12", "--spp", "2", "--seed", "1", "--estimator", "naive",
                    "--param", "floor_white.albedo.*.1[0-2],object.translate.?", "--target",
                    str(target / "primal.exr"), "--quiet", "--out", str(out)], check=True)
    assert sorted(p.name for p in out.iterdir()) == ["gradient.csv", "primal.exr", "primal.png", "run.json"]
    rows = list(csv.reader(open(out / "gradient.csv")))
    # A forward render into the same folder leaves no gradient.csv of the earlier run behind (and back).
    subprocess.run([CLI, "render", MANY, "--size", "12x12", "--spp", "1", "--param", "object.translate.x",
                    "--quiet", "--out", str(out)], check=True)
    assert sorted(p.name for p in out.iterdir()) == ["grad.exr", "grad.png", "primal.exr", "primal.png", "run.json"]
    assert rows[0] == ["param", "value"] and len(rows) == 1 + 48 + 3
    s = visgrad.load_scene(MANY)
    # The small render: the CLI's primal at 12×12 with seed 1, and the target as the CLI wrote it.
    mine = visgrad.render(s, spp=2, size=(12, 12), seed=1).primal.astype(np.float64)
    t = visgrad.read_exr(str(target / "primal.exr")).astype(np.float64)
    a = 2 * (mine - t) / mine.size
    names, g = visgrad.backward(s, a, params=[r[0] for r in rows[1:]], spp=2, size=(12, 12), seed=1)
    csv_values = {r[0]: float(r[1]) for r in rows[1:]}
    scale = max(abs(v) for v in csv_values.values())
    for name, value in zip(names, g):  # the Python primal is float32: agreement to that
        assert value == pytest.approx(csv_values[name], abs=1e-4 * scale), name


def test_backward_refuses_bad_adjoints():
    s = visgrad.load_scene(MANY)
    with pytest.raises(RuntimeError, match="the adjoint is 8x16 but the scene's image is 16x16"):
        visgrad.backward(s, np.zeros((16, 8, 3)), params=["object.translate.x"], size=(16, 16))
    bad = np.zeros((16, 16, 3))
    bad[5, 3, 1] = np.nan
    with pytest.raises(RuntimeError, match=r"non-finite value at pixel \(3, 5\)"):
        visgrad.backward(s, bad, params=["object.translate.x"], size=(16, 16))
    with pytest.raises(ValueError, match=r"\(H, W, 3\)"):
        visgrad.backward(s, np.zeros((16, 16)), params=["object.translate.x"], size=(16, 16))
    with pytest.raises(ValueError, match="params is empty"):
        visgrad.backward(s, np.zeros((16, 16, 3)), size=(16, 16))
    with pytest.raises(RuntimeError, match="unknown estimator"):
        visgrad.backward(s, np.zeros((16, 16, 3)), estimator="nope", params=["object.translate.x"], size=(16, 16))


def test_cli_refuses_bad_adjoint_and_target_files(tmp_path):
    bad = tmp_path / "bad.exr"
    bad.write_text("not an image")
    for option in ("--adjoint", "--target"):
        out = tmp_path / ("out" + option)
        r = subprocess.run([CLI, "render", MANY, "--param", "object.translate.x", option, str(bad), "--quiet",
                            "--out", str(out)], capture_output=True, text=True)
        assert r.returncode != 0 and f"{option}: {bad}: cannot read EXR" in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and not out.exists()
    small = tmp_path / "small"
    subprocess.run([CLI, "render", MANY, "--size", "8x8", "--spp", "1", "--quiet", "--out", str(small)], check=True)
    r = subprocess.run([CLI, "render", MANY, "--size", "12x12", "--param", "object.translate.x", "--target",
                        str(small / "primal.exr"), "--quiet", "--out", str(tmp_path / "o")],
                       capture_output=True, text=True)
    assert r.returncode != 0 and "the target is 8x8 but the scene's image is 12x12" in r.stderr
