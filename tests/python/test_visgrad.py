"""The Python module against the command line: same arrays, same messages, same lists; dict scenes,
set_parameters, Ctrl-C and the GIL; and the example fit, where reparam must end closer than naive."""
import json
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import visgrad
from conftest import BUILD, ROOT

CLI = os.path.join(BUILD, "visgrad")
SHADOW = os.path.join(ROOT, "experiments", "scenes", "shadow.json")
PARAM = "occluder.translate.x"


def cli(*args, check=True):
    return subprocess.run([CLI, *args], capture_output=True, text=True, check=check)


@pytest.mark.parametrize("estimator", ["naive", "reparam", "edge"])
def test_render_arrays_equal_the_cli_exrs(tmp_path, estimator):
    cli("render", SHADOW, "--estimator", estimator, "--param", PARAM + ",occluder.translate.z", "--spp", "4",
        "--size", "20x16", "--seed", "3", "--threads", "2", "--aux-rays", "2", "--quiet", "--out", str(tmp_path))
    s = visgrad.load_scene(SHADOW)
    r = visgrad.render(s, estimator=estimator, params=[PARAM, "occluder.translate.z"], spp=4, size=(20, 16),
                       seed=3, threads=2, options={"aux_rays": 2})
    assert r.primal.shape == (16, 20, 3) and r.primal.dtype == np.float32
    np.testing.assert_array_equal(r.primal, visgrad.read_exr(str(tmp_path / "primal.exr")))
    for p in (PARAM, "occluder.translate.z"):
        np.testing.assert_array_equal(r.gradients[p], visgrad.read_exr(str(tmp_path / f"grad_{p}.exr")))
    assert r.primal.max() > 0
    if estimator != "naive":  # naive: zero, the occluder is out of view and its shadow's term is missed
        assert np.abs(r.gradients[PARAM]).max() > 0
    run = json.loads((tmp_path / "run.json").read_text())
    assert r.rays == run["rays"] and r.nonfinite == run["nonfinite"]


def test_options_change_the_render_as_on_the_cli():
    s = visgrad.load_scene(SHADOW)
    a = visgrad.render(s, estimator="reparam", params=[PARAM], spp=2, size=(12, 12), options={"no_cv": True})
    b = visgrad.render(s, estimator="reparam", params=[PARAM], spp=2, size=(12, 12))
    assert not np.array_equal(a.gradients[PARAM], b.gradients[PARAM])


def test_compare_returns_the_cli_json(tmp_path):
    args = dict(params=[PARAM], estimators=["naive", "edge"], spp=16, runs=2, reference_spp=256, size=(24, 24),
                seed=5, fd_eps=0.02, cache=str(tmp_path / "cache"))
    c = visgrad.compare(visgrad.load_scene(SHADOW), **args)
    out = cli("compare", SHADOW, "--param", PARAM, "--estimators", "naive,edge", "--spp", "16", "--runs", "2",
              "--reference-spp", "256", "--size", "24x24", "--seed", "5", "--fd-eps", "0.02", "--cache", str(tmp_path / "cache"),
              "--json", "--quiet")
    j = json.loads(out.stdout)
    assert [r["estimator"] for r in c["results"]] == ["naive", "edge"]
    for mine, theirs in zip(c["results"], j["results"]):
        for key in ("mae_rel", "bias_rel", "proj", "mae", "ref_peak", "nonfinite"):
            assert mine[key] == theirs[key], key
    assert c["reference"]["reference_error"] == j["reference"]["reference_error"] > 0
    # naive misses the shadow's boundary term; edge does not
    naive, edge = c["results"]
    assert abs(naive["proj"]) < 0.1 and edge["proj"] > 0.5


def test_errors_raise_with_the_cli_messages(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"camera": {"size": [8, 8]}, "objects": {"a": {"shape": "sphere", "colour": 1}}}')
    message = cli("render", str(bad), check=False).stderr.strip()
    assert message.startswith("visgrad: error: ")
    with pytest.raises(RuntimeError) as e:
        visgrad.load_scene(str(bad))
    assert str(e.value) == message[len("visgrad: error: "):]

    s = visgrad.load_scene(SHADOW)
    message = cli("render", SHADOW, "--param", "occluder.nope", "--quiet", "--out", str(tmp_path / "o"),
                  check=False).stderr.strip()
    with pytest.raises(RuntimeError) as e:
        visgrad.render(s, params=["occluder.nope"])
    assert str(e.value) == message[len("visgrad: error: "):]
    assert not (tmp_path / "o").exists()

    with pytest.raises(RuntimeError, match="unknown estimator|no estimator|'nope'"):
        visgrad.render(s, estimator="nope", params=[PARAM])
    with pytest.raises(ValueError, match="unknown key 'bogus'"):
        visgrad.render(s, options={"bogus": 1})
    with pytest.raises(ValueError, match="--aux-rays"):
        visgrad.render(s, estimator="reparam", params=[PARAM], options={"aux_rays": 99})
    with pytest.raises(RuntimeError, match="--size"):
        visgrad.render(s, size=(0, 4))


def test_refusals_raise_unsupported():
    point = os.path.join(ROOT, "experiments", "scenes", "stab_point_light.json")
    if not os.path.exists(point):
        pytest.skip("no point-light scene")
    s = visgrad.load_scene(point)
    p = [n for n, moves, _ in visgrad.params(s) if moves][0]
    with pytest.raises(visgrad.Unsupported, match="point light"):
        visgrad.render(s, estimator="edge", params=[p], spp=1, size=(4, 4))


def test_params_and_estimators_match_the_cli():
    s = visgrad.load_scene(SHADOW)
    lines = cli("params", SHADOW).stdout.splitlines()[1:]
    assert [(n, m, u) for n, m, u in visgrad.params(s)] == [
        (l.split()[0], l.split()[1] == "yes", " ".join(l.split()[2:])) for l in lines]
    names = [l.split()[0] for l in cli("estimators").stdout.splitlines()]
    assert [n for n, _ in visgrad.estimators()] == names
    assert {"naive", "fd", "reparam", "edge", "hybrid"} <= set(names)


def test_dict_scenes_render_as_their_file(tmp_path):
    with open(SHADOW) as f:
        d = json.load(f)
    base = os.path.dirname(SHADOW)
    a = visgrad.render(visgrad.load_scene(SHADOW), spp=2, size=(16, 16))
    b = visgrad.render(visgrad.load_scene(d, base_dir=base), spp=2, size=(16, 16))
    np.testing.assert_array_equal(a.primal, b.primal)
    # an edit in memory changes the image: the occluder removed, the shadow goes
    del d["objects"]["occluder"]
    c = visgrad.render(visgrad.load_scene(d, base_dir=base), spp=2, size=(16, 16))
    assert c.primal.mean() > a.primal.mean()
    d["objects"]["floor"]["shapee"] = 1
    with pytest.raises(RuntimeError, match="shapee"):
        visgrad.load_scene(d, base_dir=base)


def test_set_parameters_matches_fd_of_the_moved_scene():
    s = visgrad.load_scene(SHADOW)
    h = 0.01
    plus = visgrad.render(visgrad.set_parameters(s, {PARAM: h}), spp=4, size=(16, 16), seed=1).primal
    minus = visgrad.render(visgrad.set_parameters(s, {PARAM: -h}), spp=4, size=(16, 16), seed=1).primal
    fd = visgrad.render(s, estimator="fd", params=[PARAM], spp=4, size=(16, 16), seed=1,
                        options={"fd_eps": h}).gradients[PARAM]
    np.testing.assert_allclose((plus.astype(np.float64) - minus) / (2 * h), fd, atol=2e-3)
    assert np.abs(fd).max() > 0.1
    with pytest.raises(RuntimeError, match="nope"):
        visgrad.set_parameters(s, {"nope": 1.0})


def test_the_gil_is_released_while_rendering():
    s = visgrad.load_scene(SHADOW)
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(1)
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    before = len(ticks)
    r = visgrad.render(s, estimator="reparam", params=[PARAM], spp=64, size=(64, 64), threads=1)
    during = len(ticks) - before
    stop.set()
    t.join()
    assert r.time_s > 0.2, "render too short to tell"
    assert during >= 20, f"{during} ticks in {r.time_s:.2f} s: the GIL was held"


def test_ctrl_c_stops_a_long_render():
    code = ("import sys, time; sys.path.insert(0, %r); import visgrad\n"
            "s = visgrad.load_scene(%r)\n"
            "print('start', flush=True)\n"
            "t = time.time()\n"
            "try:\n"
            "    visgrad.render(s, estimator='reparam', params=['%s'], spp=4096, size=(128, 128), threads=1)\n"
            "    print('finished')\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted after %%.1f s' %% (time.time() - t))\n"
            "visgrad.render(s, spp=1, size=(4, 4))\n"
            "print('usable')\n") % (BUILD, SHADOW, PARAM)
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    try:
        out, _ = p.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        p.kill()  # it did not stop: do not leave it rendering at 4096 spp
        raise
    assert p.returncode == 0
    assert out.startswith("interrupted after") and "usable" in out, out


def test_example_fit_reparam_ends_closer_than_naive():
    out = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "fit_shadow.py"), "--iterations", "8",
                          "--size", "20", "--spp", "8", "--threads", "2"],
                         capture_output=True, text=True, check=True, env={**os.environ, "PYTHONPATH": BUILD})
    last = out.stdout.strip().splitlines()[-1]
    final = dict((e, float(v)) for e, v in (item.split() for item in last.split(": ")[1].split(", ")))
    assert final["naive"] > 0.9  # no gradient from the shadow: it stays where it started
    assert final["reparam"] < 0.3 * final["naive"]


def test_docstrings_list_every_option_and_params_are_named_tuples():
    keys = [line.split("|")[1].strip().strip("`").split()[0][2:].replace("-", "_")
            for line in cli("estimators", "--options-markdown").stdout.splitlines()[2:]]
    assert "aux_rays" in keys and "no_cv" in keys
    for key in keys + ["fd_eps"]:
        assert key + " (" in visgrad.render.__doc__, key
    assert "Returns:" in visgrad.render.__doc__ and "Raises:" in visgrad.compare.__doc__
    p = visgrad.params(visgrad.load_scene(SHADOW))[0]
    assert (p.name, p.moves_edges, p.unit) == tuple(p)
    # Every key the docstring names is taken, and a number out of range is refused with the CLI's words.
    s = visgrad.load_scene(SHADOW)
    with pytest.raises(ValueError, match="--kappa: 0.5 is not in"):
        visgrad.render(s, estimator="reparam", params=[PARAM], options={"kappa": 0.5})
    with pytest.raises(ValueError, match="is a flag"):
        visgrad.render(s, estimator="reparam", params=[PARAM], options={"no_cv": 1})
    with pytest.raises(ValueError, match="fd_eps: must be positive"):
        visgrad.compare(s, params=[PARAM], estimators=["fd"], fd_eps=-0.1)
    with pytest.raises(ValueError, match="spp: must be between"):
        visgrad.render(s, params=[PARAM], spp=0)


def test_compare_caches_references_only_where_asked(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    visgrad.compare(visgrad.load_scene(SHADOW), params=[PARAM], estimators=["naive"], spp=1, size=(4, 4),
                    reference_spp=4, reference_error=False, threads=1)
    assert not (tmp_path / "results").exists()
    visgrad.compare(visgrad.load_scene(SHADOW), params=[PARAM], estimators=["naive"], spp=1, size=(4, 4),
                    reference_spp=4, reference_error=False, threads=1, cache=str(tmp_path / "c"))
    assert any((tmp_path / "c").iterdir())
