"""The Python module against the command line and against known answers."""
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import warnings

import numpy as np
import pytest

import sddt
from conftest import CLI, SOURCE_DIR, data, run_cli


def circle(n=200, radius=1.0, centre=(0.0, 0.0)):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[centre[0] + radius * np.cos(a), centre[1] + radius * np.sin(a)]


def figure_eight(n=400):
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[np.sin(a), np.sin(a) * np.cos(a)]


# --- the same answers as the command line -------------------------------------------------------

def test_fit_gives_the_cli_model_bit_for_bit(pentagon_cli_model):
    cli = sddt.Model.load(pentagon_cli_model)
    # One network thread here, all cores in the CLI: the fit does not depend on the count.
    model, summary = sddt.fit(sddt.read_sketch(data("silhouettes", "pentagon.csv")), seed=3,
                              threads=1)
    assert summary["verdict"] == "good", summary["verdict_reasons"]
    assert model.parameters.dtype == np.float64
    assert np.array_equal(model.parameters, cli.parameters)
    assert np.array_equal(model.cycle(256), cli.cycle(256))
    assert model.info()["normalisation"] == cli.info()["normalisation"]
    cli_summary = json.loads(cli.to_json())["provenance"]["summary"]
    assert summary["hausdorff"] == cli_summary["hausdorff"]
    assert summary["iterations"] == cli_summary["iterations"]


def test_validate_equals_the_cli_json():
    for name in ("star.csv",):
        path = data("silhouettes", name)
        cli = json.loads(run_cli("validate", path, "--json").stdout)
        assert sddt.validate(sddt.read_sketch(path)) == cli
    # An inadmissible variant: the same crossings, and a report, not an exception.
    path = data("variants", "figure-eight.csv")
    cli = json.loads(run_cli("validate", path, "--json", check=False).stdout)
    report = sddt.validate(sddt.read_sketch(path))
    assert report == cli
    assert not report["admissible"] and report["crossings"]


def test_model_io_info_floquet_and_eval_match_the_cli(pentagon_cli_model, tmp_path):
    model = sddt.Model.load(pentagon_cli_model)
    cli_info = json.loads(run_cli("info", str(pentagon_cli_model), "--json").stdout)
    info = model.info()
    floquet = model.floquet()
    for key in ("architecture", "parameter_count", "base", "normalisation", "T_world_surface"):
        assert info[key] == cli_info[key], key
    assert floquet == cli_info["floquet"]
    assert floquet["consistent"]
    cli_eval = json.loads(run_cli("eval", str(pentagon_cli_model),
                                  data("silhouettes", "pentagon.csv"), "--json").stdout)
    assert model.evaluate(sddt.read_sketch(data("silhouettes", "pentagon.csv"))) == cli_eval
    # save / load round trip, and the cycle of `sddt cycle`.
    copy = tmp_path / "copy.json"
    model.save(copy)
    assert np.array_equal(sddt.Model.load(copy).parameters, model.parameters)
    run_cli("cycle", str(pentagon_cli_model), "--samples", "100", "-o", str(tmp_path / "c.csv"))
    cli_cycle = np.loadtxt(tmp_path / "c.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(model.cycle(100), cli_cycle, rtol=0, atol=1e-9)


def test_project_equals_the_cli(tmp_path):
    scene = data("scenes", "star-wall-oblique.json")
    run_cli("project", "--scene", scene, "-o", str(tmp_path / "p.json"))
    cli = json.loads((tmp_path / "p.json").read_text())
    out = sddt.project(scene)
    np.testing.assert_allclose(out["surface_points"], np.array(cli["surface_points"]), atol=1e-9)
    np.testing.assert_allclose(out["X_WS"], np.array(cli["T_world_surface"]), atol=1e-12)
    # The same pixels given as an array with the camera of the scene as a dict.
    d = json.loads(open(scene).read())
    pixels = np.array(d.pop("pixels"))
    again = sddt.project(d, pixels)
    np.testing.assert_array_equal(again["surface_points"], out["surface_points"])
    # A per-pixel z-depth taken from the plane projection gives the same world points back.
    X_WC = np.array(d["camera"]["T_world_camera"])
    p_C = (np.linalg.inv(X_WC) @ np.c_[out["world_points"], np.ones(len(pixels))].T)[:3].T
    depth = sddt.project(d, pixels, depth=p_C[:, 2])
    np.testing.assert_allclose(depth["world_points"], out["world_points"], atol=1e-9)


# --- arrays in and out --------------------------------------------------------------------------

def test_sketch_forms_agree():
    path = data("silhouettes", "star.csv")
    sketch = sddt.read_sketch(path)
    assert sketch.points.shape == (len(sketch), 2) and sketch.kind == "sketch"
    a = sddt.validate(sketch.points)
    b = sddt.validate(sketch.points.tolist())
    c = sddt.validate(sketch.points.astype(np.float32).astype(np.float64))
    for r in (a, b, c):
        assert r["admissible"] and r["points"] == sddt.validate(sketch)["points"]
    assert a["source"] == "<array>"
    # An integer array is numbers too.
    assert sddt.validate(np.round(circle(100, 50)).astype(np.int64))["admissible"]
    # Two strokes with the pen lifted: joined.
    pts = circle(300)
    joined = sddt.validate([pts[:150], pts[152:]])
    assert joined["admissible"], joined["errors"]


def test_policy_velocity_is_the_single_point_jacobian_field():
    model = sddt.Model.identity(2.0, (1.0, -1.0))
    policy = sddt.Policy(model)
    rng = np.random.default_rng(0)
    P = rng.normal(size=(20000, 3)) * 2 + [1.0, 0.0, -1.0]
    v = policy.velocity(P)
    assert v.shape == P.shape and v.dtype == np.float64
    # The base system about (1, -1), radius 2: y' = -alpha y, radial speed mu r (1 - r^2 / R^2).
    r = np.hypot(P[:, 0] - 1.0, P[:, 2] + 1.0)
    radial = ((P[:, 0] - 1.0) * v[:, 0] + (P[:, 2] + 1.0) * v[:, 2]) / r
    np.testing.assert_allclose(v[:, 1], -P[:, 1], rtol=1e-12)
    np.testing.assert_allclose(radial, r * (1 - r ** 2 / 4.0), rtol=1e-9, atol=1e-12)
    # The Jacobian against central differences of the batched velocity.
    J = policy.velocity_jacobian(P[:50])
    h = 1e-6
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        fd = (policy.velocity(P[:50] + e) - policy.velocity(P[:50] - e)) / (2 * h)
        np.testing.assert_allclose(J[:, :, j], fd, rtol=1e-5, atol=1e-6)
    # An empty batch is an empty answer.
    assert policy.velocity(np.zeros((0, 3))).shape == (0, 3)


def test_world_frame_velocity_and_rollout(pentagon_cli_model):
    model = sddt.Model.load(pentagon_cli_model)
    policy = sddt.Policy(model)
    X = model.X_WS
    c = model.cycle(64)
    P_S = np.c_[c[:, 0] * 1.2, np.full(64, 3.0), c[:, 1] * 1.2]
    P_W = (X[:3, :3] @ P_S.T).T + X[:3, 3]
    np.testing.assert_allclose(policy.velocity(P_W, frame="world"),
                               (X[:3, :3] @ policy.velocity(P_S).T).T, rtol=1e-9, atol=1e-9)
    t, x = sddt.rollout(model, P_S[:3], duration=10.0, dt=0.05)
    assert t.shape == (201,) and x.shape == (3, 201, 3)
    assert t[0] == 0 and t[-1] == 10.0
    np.testing.assert_array_equal(x[:, 0], P_S[:3])
    _, x_rk4 = sddt.rollout(policy, P_S[:3], 10.0, 0.005, method="dopri5")
    np.testing.assert_allclose(x_rk4[:, ::10], x, atol=1e-6 * np.abs(c).max())
    # After 10 time units the states are on the surface, near the learned cycle.
    assert np.abs(x[:, -1, 1]).max() < 1e-3


def test_extract_from_an_array_and_a_file(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    h, w, r = 120, 160, 40.0
    rows, cols = np.mgrid[0:h, 0:w]
    disc = np.where((rows - 60) ** 2 + (cols - 70) ** 2 <= r ** 2, 0, 255).astype(np.uint8)
    out = sddt.extract(disc)
    assert out["width"] == w and out["height"] == h and out["holes"] == 0
    assert abs(out["area"] - math.pi * r * r) < 0.05 * math.pi * r * r
    centre = out["points"].mean(axis=0)
    np.testing.assert_allclose(centre, [70, h - 1 - 60], atol=1.0)
    # RGB and RGBA arrays, and the same image through a PNG file, give the same outline.
    rgb = np.repeat(disc[:, :, None], 3, axis=2)
    np.testing.assert_array_equal(sddt.extract(rgb)["points"], out["points"])
    png = tmp_path / "disc.png"
    plt.imsave(png, rgb)
    np.testing.assert_array_equal(sddt.extract(str(png))["points"], out["points"])
    with pytest.raises(sddt.InputError, match="uint8"):
        sddt.extract(disc.astype(np.float32))
    with pytest.raises(sddt.InputError, match="channels"):
        sddt.extract(np.zeros((10, 10, 5), np.uint8))


# --- errors -------------------------------------------------------------------------------------

def test_errors_name_the_argument_and_the_file(tmp_path):
    with pytest.raises(sddt.InputError, match=r"sketch: expected an \(N, 2\) array, got shape \(4, 3\)"):
        sddt.validate(np.zeros((4, 3)))
    with pytest.raises(sddt.InputError, match="real numbers, got dtype complex128"):
        sddt.validate(np.zeros((4, 2), complex))
    with pytest.raises(ValueError, match="dtype <U1"):  # InputError is a ValueError
        sddt.validate([["a", "b"]])
    with pytest.raises(sddt.InputError, match=r"points: expected an \(N, 3\) array"):
        sddt.Policy(sddt.Model.identity(1.0)).velocity(np.zeros((5, 2)))
    with pytest.raises(sddt.InputError, match="nowhere.csv"):
        sddt.read_sketch(tmp_path / "nowhere.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y\n1,2\n3,abc\n")
    with pytest.raises(sddt.InputError, match="bad.csv:3"):
        sddt.read_sketch(bad)
    with pytest.raises(sddt.InputError, match="bad.json"):
        (tmp_path / "bad.json").write_text("{}")
        sddt.Model.load(tmp_path / "bad.json")
    with pytest.raises(sddt.InputError, match="unknown solver 'simplex'"):
        sddt.fit(circle(), solver="simplex")
    with pytest.raises(sddt.InputError, match="unknown key 'loops'"):
        sddt.validate(circle(), repair={"loops": 0.1})
    with pytest.raises(sddt.InputError, match="frame"):
        sddt.rollout(sddt.Model.identity(1.0), [[1, 0, 0]], 1.0, frame="camera")
    with pytest.raises(sddt.InputError, match="method"):
        sddt.rollout(sddt.Model.identity(1.0), [[1, 0, 0]], 1.0, method="euler")


def test_jitter_is_smoothed_unless_turned_off():
    # A circle of radius 200 drawn with 0.8 units of jitter (no grid): one "jitter" repair, as in
    # `sddt validate`, whose size estimates the noise; repair={"smooth_jitter": False} keeps it.
    rng = np.random.default_rng(4)
    t = np.linspace(0.0, 2.0 * math.pi, 1200, endpoint=False)
    drawn = 200.0 * np.c_[np.cos(t), np.sin(t)] + rng.normal(0.0, 0.8, (t.size, 2))
    kinds = lambda report: [r["kind"] for r in report["repairs"]]
    smoothed = sddt.validate(drawn)
    assert smoothed["admissible"], smoothed
    jitter = [r for r in smoothed["repairs"] if r["kind"] == "jitter"]
    assert len(jitter) == 1 and 0.6 < jitter[0]["size"] < 1.0, smoothed["repairs"]
    kept = sddt.validate(drawn, repair={"smooth_jitter": False})
    assert "jitter" not in kinds(kept)
    assert "jitter" not in kinds(sddt.validate(drawn, repair={"smooth_jitter": np.False_}))
    with pytest.raises(sddt.InputError, match="smooth_jitter"):
        sddt.validate(drawn, repair={"smooth_jitter": 1.0})
    with pytest.raises(sddt.InputError, match="jitter_min"):
        sddt.validate(drawn, repair={"jitter_min": -1.0})


def test_an_inadmissible_sketch_raises_with_its_report():
    with pytest.raises(sddt.InadmissibleSketch) as caught:
        sddt.fit(figure_eight())
    report = caught.value.report
    assert isinstance(caught.value, sddt.InputError) and isinstance(caught.value, ValueError)
    assert issubclass(sddt.Error, ValueError) and issubclass(sddt.InputError, sddt.Error)
    assert report == sddt.validate(figure_eight())
    assert not report["admissible"] and report["crossings"]
    assert "not an admissible sketch" in str(caught.value)


# --- threads, progress, Ctrl-C --------------------------------------------------------------------

@pytest.mark.filterwarnings("ignore::sddt.PoorFitWarning")  # a fit stopped after 5 iterations
def test_progress_can_stop_a_fit():
    rows = []

    def progress(row):
        rows.append(row)
        return len(rows) < 5

    model, summary = sddt.fit(circle(300, 2.0), progress=progress, fallback=False)
    assert len(rows) == 5
    assert set(rows[0]) == {"iteration", "time", "stage", "objective", "max_distance",
                            "hausdorff_normalised"}
    assert summary["termination"] == "USER_STOPPED"
    assert model.cycle(16).shape == (16, 2)


def test_an_exception_in_progress_stops_the_fit_and_is_raised():
    def progress(row):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        sddt.fit(circle(300, 2.0), progress=progress)


def test_fits_in_two_threads_match_and_release_the_gil():
    sketches = [sddt.read_sketch(data("silhouettes", n)) for n in ("pentagon.csv", "big-egg.csv")]
    sequential = [sddt.fit(s, seed=1, threads=1)[0] for s in sketches]
    results = [None, None]
    ticks = []

    def work(i):
        results[i] = sddt.fit(sketches[i], seed=1)[0]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    # While both fits run, this thread keeps running Python: the fits do not hold the GIL.
    while any(t.is_alive() for t in threads):
        ticks.append(time.monotonic())
        time.sleep(0.01)
    for t in threads:
        t.join()
    span = ticks[-1] - ticks[0]
    assert len(ticks) > 0.3 * span / 0.01, (len(ticks), span)
    for a, b in zip(results, sequential):
        assert np.array_equal(a.parameters, b.parameters)


def test_ctrl_c_stops_a_fit():
    script = textwrap.dedent(f"""
        import os, signal, threading, time, numpy as np, sddt
        a = np.linspace(0, 2 * np.pi, 400, endpoint=False)
        star = sddt.read_sketch({data("silhouettes", "eagle.csv")!r})
        threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        start = time.monotonic()
        try:
            sddt.fit(star, max_time=100)
        except KeyboardInterrupt:
            print("interrupted after %.1f s" % (time.monotonic() - start))
        """)
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            timeout=120, env=dict(os.environ))
    assert result.returncode == 0, result.stderr
    assert "interrupted after" in result.stdout, result.stdout + result.stderr
    assert float(result.stdout.split()[2]) < 20


def test_a_poor_fit_warns_and_returns_the_model():
    # No fit is within 1e-9 of the diagonal: a poor verdict, a warning, a usable model (one
    # attempt: an explicit evaluation budget runs no fallback).
    with pytest.warns(sddt.PoorFitWarning, match="above the tolerance"):
        model, summary = sddt.fit(sddt.read_sketch(data("silhouettes", "pentagon.csv")),
                                  max_iterations=200, tolerance=1e-9)
    assert summary["verdict"] == "poor" and summary["verdict_reasons"]
    assert model.cycle(8).shape == (8, 2)


def test_help_is_worth_reading():
    for f in (sddt.fit, sddt.validate, sddt.project, sddt.extract, sddt.read_sketch, sddt.rollout,
              sddt.Policy.velocity):
        assert len(f.__doc__) > 200, f.__name__
    assert "InadmissibleSketch" in sddt.fit.__doc__
    stub = os.path.join(os.path.dirname(sddt.__file__), "__init__.pyi")
    assert os.path.exists(stub)
    for name in sddt.__all__:
        assert name in open(stub).read(), name


def test_the_example_fits_plots_and_rolls_out(tmp_path):
    out = tmp_path / "star.png"
    result = subprocess.run([sys.executable, os.path.join(SOURCE_DIR, "examples", "fit_and_plot.py"),
                             "-o", str(out)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "consistent: True" in result.stdout and "verdict good" in result.stdout, result.stdout
    assert out.stat().st_size > 20000


def test_a_numerical_error_is_an_sddt_error_with_the_cpp_message():
    # A model whose weights overflow on its own cycle is refused when read, naming the field ...
    text = json.loads(sddt.Model.identity(1.0).to_json())
    rng = np.random.default_rng(1)
    text["parameters"] = (rng.normal(size=len(text["parameters"])) * 30).tolist()
    with pytest.raises(sddt.InputError, match="field 'parameters'.*learned cycle is unusable"):
        sddt.Model.from_json(json.dumps(text))
    # ... and a velocity that is not finite is a numerical error (not bad input), naming the point.
    policy = sddt.Policy(sddt.Model.identity(1.0))
    with pytest.raises(sddt.Error, match=r"velocity at \(1e\+300, 0, 0\) is not finite") as caught:
        policy.velocity(np.array([[0.5, 0.0, 0.0], [1e300, 0.0, 0.0]]))
    assert not isinstance(caught.value, sddt.InputError) and isinstance(caught.value, ValueError)
