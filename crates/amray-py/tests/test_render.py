"""Scenes: TOML round trips, the library's checks, and images equal to the CLI's."""

import numpy as np
import pytest

import amray
from conftest import DATA, run_cli

SCENE = """
field = "density"

[data]
synth = "data1"
seed = 5

[image]
width = 48
height = 40

[camera]
position = [2.2, 1.6, 1.3]
look_at = [0.5, 0.5, 0.5]
up = [0.0, 0.0, 1.0]

[camera.lens]
kind = "perspective"
fov_y = 35.0

[transfer_function]
kind = "colormap"
colormap = "inferno"
scale = "log"
opacity_scale = 10.0

[transfer_function.opacity]
kind = "linear"
points = [[0.0, 0.0], [1.0, 1.0]]
"""


@pytest.fixture
def scene_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENE)
    return path


def test_render_equals_the_cli_npy(amray_bin, scene_file, tmp_path):
    npy = tmp_path / "x.npy"
    run_cli(amray_bin, "render", "--scene", scene_file, "-o", npy)
    radiance, transmittance = amray.Scene.load(scene_file).render()
    assert radiance.dtype == np.float32 and radiance.shape == (40, 48, 3)
    assert transmittance.shape == (40, 48, 3)
    cli = np.load(npy)
    assert radiance.max() > 0
    np.testing.assert_array_equal(radiance, cli)
    assert ((transmittance >= 0) & (transmittance <= 1)).all()
    assert transmittance.min() < 1


def test_a_projection_scene_from_a_plotfile_equals_the_cli(amray_bin, tmp_path):
    npy = tmp_path / "p.npy"
    out = tmp_path / "p.toml"
    run_cli(amray_bin, "render", DATA / "two_level_f64", "--tf", "projection", "--view", "y",
            "--width", 32, "-o", npy, "--save-scene", out)
    s = amray.Scene.load(out)
    assert s.transfer_function == {"kind": "projection"}
    np.testing.assert_array_equal(s.render()[0], np.load(npy))


def test_toml_round_trip_and_table_setters(scene_file):
    s = amray.Scene.load(scene_file)
    again = amray.Scene.from_toml(s.to_toml())
    assert again.to_toml() == s.to_toml()
    cam = s.camera
    cam["lens"] = {"kind": "orthographic", "width": 1.5}
    s.camera = cam
    assert s.camera["lens"] == {"kind": "orthographic", "width": 1.5}
    s.sampling = dict(s.sampling, step=0.25)
    assert s.sampling["step"] == 0.25
    assert "step = 0.25" in s.to_toml()
    with pytest.raises(ValueError, match="amray.Scene.camera"):
        s.camera = dict(cam, zoom=2)


def test_scene_of_a_hierarchy_renders_and_saves(tmp_path):
    h = amray.synth("data1")
    s = amray.Scene(h)
    s.width, s.height = 32, 24
    s.transfer_function = {"kind": "projection"}
    s.view_axis("z", 32)
    assert s.height == 32
    calls = []
    radiance, _ = s.render(progress=lambda done, total: calls.append((done, total)))
    assert radiance.shape == (32, 32, 3)
    assert calls and calls[-1][0] == calls[-1][1]
    png = tmp_path / "img.png"
    s.save(png)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert s._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"
    s.save(tmp_path / "img.npy")
    np.testing.assert_array_equal(np.load(tmp_path / "img.npy"), radiance)


def test_a_second_render_reuses_nothing_stale():
    s = amray.Scene(amray.synth("data1"))
    s.width, s.height = 24, 24
    first = s.render()[0]
    s.transfer_function = {"kind": "projection"}
    second = s.render()[0]
    fresh = amray.Scene.from_toml(s.to_toml()).render()[0]
    np.testing.assert_array_equal(second, fresh)
    assert not np.array_equal(first, second)


def test_a_progress_callback_that_raises_is_reported():
    s = amray.Scene(amray.synth("data1"))
    s.width, s.height = 16, 16

    def boom(done, total):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        s.render(progress=boom)
    with pytest.raises(TypeError, match="progress"):
        s.render(progress=3)


def test_progress_true_draws_a_bar(capsys):
    pytest.importorskip("tqdm")
    s = amray.Scene(amray.synth("data1"))
    s.width, s.height = 16, 16
    s.render(progress=True)
    assert "rendering" in capsys.readouterr().err


def test_the_gil_is_released_while_rendering():
    import threading
    import time

    s = amray.Scene(amray.synth("data2"))
    s.width, s.height = 256, 256
    s.render()  # build the renderer first: only the frame is timed below
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    start = time.perf_counter()
    s.render()
    end = time.perf_counter()
    stop.set()
    t.join()
    # A thread that holds the GIL for the whole frame would leave no tick inside it.
    assert sum(start < x < end for x in ticks) >= 2


def test_gpu_render_equals_the_cli_gpu_npy(amray_bin, scene_file, tmp_path):
    """The GPU backend through Python gives the CLI's GPU image (lavapipe in CI; skipped
    without an adapter unless AMRAY_REQUIRE_GPU is set, as the Rust GPU tests are)."""
    import os

    s = amray.Scene.load(scene_file)
    try:
        radiance, _ = s.render(backend="gpu")
    except OSError as e:
        if os.environ.get("AMRAY_REQUIRE_GPU"):
            raise
        pytest.skip(f"no GPU: {e}")
    npy = tmp_path / "g.npy"
    run_cli(amray_bin, "render", "--scene", scene_file, "--backend", "gpu", "-o", npy)
    np.testing.assert_array_equal(radiance, np.load(npy))
    cpu, _ = s.render(backend="cpu")
    assert np.abs(radiance - cpu).max() <= 1e-3 * cpu.max()


def test_a_memory_budget_gives_the_same_image_and_bad_ones_are_refused(scene_file):
    s = amray.Scene.load(scene_file)
    radiance, transmittance = s.render()
    s.sampling = dict(s.sampling, memory_budget="128KiB")
    assert 'memory_budget = "128KiB"' in s.to_toml()
    budgeted = s.render()
    assert np.array_equal(radiance, budgeted[0])
    assert np.array_equal(transmittance, budgeted[1])
    with pytest.raises(ValueError, match="memory_budget"):
        s.sampling = dict(s.sampling, memory_budget="a lot")
