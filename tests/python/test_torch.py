"""visgrad.torch: a PyTorch loss back-propagated into scene parameters through visgrad's adjoint pass, against
finite differences of the loss and torch.autograd.gradcheck; the example texture fit."""
import os
import subprocess
import sys

import numpy as np
import pytest

import visgrad
from conftest import BUILD, ROOT

torch = pytest.importorskip("torch")


def adjoint_of(shape, seed=3):
    return np.random.default_rng(seed).uniform(-1, 1, size=shape)


def texture_scene():
    return visgrad.load_scene({
        "camera": {"look_at": {"origin": [0, 0, 3], "target": [0, 0, 0], "up": [0, 1, 0]}, "fov": 40,
                   "size": [12, 12]},
        "render": {"max_depth": 2},
        "materials": {"canvas": {"type": "diffuse", "albedo": {"texture": {"resolution": [4, 4], "value": 0.5}}}},
        "objects": {"square": {"shape": {"generator": "rectangle"}, "material": "canvas"},
                    "light": {"shape": {"generator": "rectangle"},
                              "transform": {"translate": [0.2, 0, 4], "rotate": [180, 0, 0], "scale": 3},
                              "emitter": {"type": "smooth_area", "radiance": 6, "band": 0.1}}}})


def test_torch_backward_agrees_with_fd_of_the_loss():
    import visgrad.torch as vt
    s = texture_scene()
    names = ["canvas.albedo.1.1", "canvas.albedo.2.3", "light.translate.x", "square.translate.y"]
    weights = torch.from_numpy(adjoint_of((12, 12, 3), seed=8))

    def loss(values):  # common random numbers: the same seed at every evaluation
        image = vt.render(s, names, values, estimator="naive", spp=16, seed=2)
        return torch.sum(weights * image) + 0.5 * torch.sum(image**2)

    values = torch.tensor([0.1, -0.05, 0.02, 0.0], dtype=torch.float64, requires_grad=True)
    loss(values).backward()
    h = 1e-4
    for k in range(3):  # texels and a smooth light: naive is exact; fd with common random numbers agrees
        e = torch.zeros(4, dtype=torch.float64)
        e[k] = h
        fd = (loss(values.detach() + e) - loss(values.detach() - e)).item() / (2 * h)
        assert values.grad[k].item() == pytest.approx(fd, rel=2e-4, abs=1e-8), names[k]

def test_torch_edge_backward_has_the_boundary_term_naive_misses():
    # The square's outline is in view and moves with square.translate.y: the loss is the top half's sum, where
    # the outline enters the image (the bottom half's exit would cancel it). fd of the loss (256 spp, common
    # random numbers) against edge's adjoint, and naive's, which misses the outline's term.
    import visgrad.torch as vt
    s = texture_scene()
    names = ["square.translate.y"]
    weights = torch.zeros((12, 12, 3), dtype=torch.float64)
    weights[:6] = 1

    def loss(values, estimator="naive", spp=256):
        return torch.sum(weights * vt.render(s, names, values, estimator=estimator, spp=spp, seed=2))

    h = 0.02
    fd = (loss(torch.tensor([h], dtype=torch.float64)) - loss(torch.tensor([-h], dtype=torch.float64))).item() / (2 * h)
    grads = {}
    for estimator in ("edge", "naive"):
        v = torch.zeros(1, dtype=torch.float64, requires_grad=True)
        loss(v, estimator, 64).backward()
        grads[estimator] = v.grad.item()
    assert grads["edge"] == pytest.approx(fd, rel=0.1), (grads, fd)
    assert abs(grads["naive"]) < 0.01 * abs(fd), (grads, fd)


def test_torch_gradcheck_on_linear_parameters():
    # Texels enter the image linearly (one bounce onto a diffuse square): torch.autograd.gradcheck's numerical
    # Jacobian is exact up to rounding, and visgrad's backward must give the same vector-Jacobian products.
    import visgrad.torch as vt
    s = texture_scene()
    names = visgrad.find_params(s, ["canvas.albedo.[0-1].[0-1]"])
    values = torch.zeros(len(names), dtype=torch.float64, requires_grad=True)
    f = lambda x: vt.render(s, names, x, spp=4, seed=1)[4:8, 4:8]
    assert torch.autograd.gradcheck(f, (values,), eps=1e-3, atol=1e-7, rtol=1e-4)


def test_torch_render_refuses_values_of_the_wrong_shape():
    import visgrad.torch as vt
    s = texture_scene()
    with pytest.raises(ValueError, match="1-D tensor of 2 offsets"):
        vt.render(s, ["canvas.albedo.1.1", "canvas.albedo.2.2"], torch.zeros(3, dtype=torch.float64))


def test_fit_texture_example_reduces_the_texel_error():
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "fit_texture_torch.py"), "--texture", "8",
                        "--size", "16", "--iterations", "25", "--lr", "0.05", "--target-spp", "64"],
                       capture_output=True, text=True, env={**os.environ, "PYTHONPATH": BUILD}, check=True)
    errors = [float(line.split("texel RMS error")[1].split()[0]) for line in r.stdout.splitlines()
              if "texel RMS error" in line]
    assert len(errors) == 26
    assert errors[-1] < 0.35 * errors[0], r.stdout
