"""Bad input raises ValueError, TypeError or OSError with the library's message, and
the documented API given bad values never panics (a panic would be a RuntimeError)."""

import itertools

import numpy as np
import pytest

import amray
from conftest import DATA


def test_a_missing_path_is_an_oserror_naming_it(tmp_path):
    with pytest.raises(OSError, match="nowhere"):
        amray.load(tmp_path / "nowhere")


def test_a_directory_no_reader_claims_lists_the_formats(tmp_path):
    with pytest.raises((ValueError, OSError), match="plotfile"):
        amray.load(tmp_path)


def test_unknown_preset_names_the_choices():
    with pytest.raises(ValueError, match="data1"):
        amray.synth("data9")


def test_wrong_types_are_typeerrors():
    with pytest.raises(TypeError):
        amray.synth(3)
    with pytest.raises(TypeError):
        amray.Scene("data1")
    with pytest.raises(TypeError):
        amray.synth("data1", seed="x")


def test_scene_values_are_checked_with_the_library_message():
    s = amray.Scene(amray.synth("data1"))
    s.width = 0
    with pytest.raises(ValueError, match="width"):
        s.render()
    s.width = 16
    s.field = "nope"
    with pytest.raises(ValueError, match="no field \"nope\""):
        s.render()
    s.field = "density"
    with pytest.raises(ValueError, match="backend"):
        s.render(backend="quantum")
    with pytest.raises(ValueError):
        s.sampling = {"step": -1.0}
        s.render()
    with pytest.raises(ValueError, match="unknown image format"):
        s.save("img.tiff")


def test_from_grids_refuses_broken_hierarchies():
    a = np.ones((4, 4, 4))
    good = dict(origin="t", prob_lo=[0.0] * 3, prob_hi=[1.0] * 3, domain=[4, 4, 4],
                ratios=[], fields=["rho"], grids=[(0, [0, 0, 0], [4, 4, 4], [a])])
    amray._amray.from_grids(**good)
    with pytest.raises(ValueError, match="shape"):
        amray._amray.from_grids(**dict(good, grids=[(0, [0, 0, 0], [4, 4, 4], [a[:2]])]))
    with pytest.raises(TypeError, match="float32 or float64"):
        amray._amray.from_grids(**dict(good, grids=[(0, [0, 0, 0], [4, 4, 4],
                                                      [a.astype(np.int32)])]))
    with pytest.raises(ValueError):  # level 0 must cover the domain
        amray._amray.from_grids(**dict(good, grids=[(0, [0, 0, 0], [2, 4, 4], [a[:2]])]))


def test_projection_refuses_bad_axes_and_fields():
    h = amray.load(DATA / "two_level_f64")
    with pytest.raises(ValueError, match="axis"):
        amray.projection(h, "density", "w")
    with pytest.raises(TypeError):
        amray.projection(h, "density", 2.5)
    with pytest.raises(ValueError, match="nope"):
        amray.projection(h, "nope", "z")


BAD_NUMBERS = [0, -1, 1e300, float("nan"), float("inf"), -0.0, 2**31]
BAD_TABLES = {
    "camera": [{"position": [0.5, 0.5, 0.5], "look_at": [0.5, 0.5, 0.5], "up": [0, 0, 1],
                "lens": {"kind": "perspective", "fov_y": 40.0}},
               {"position": [2, 2, 2], "look_at": [0.5] * 3, "up": [2, 2, 2],
                "lens": {"kind": "perspective", "fov_y": 180.0}},
               {"position": [2, 2, 2], "look_at": [0.5] * 3, "up": [0, 0, 1],
                "lens": {"kind": "orthographic", "width": 0.0}},
               {"position": "here"}],
    "transfer_function": [{"kind": "colormap", "colormap": "nope"},
                          {"kind": "colormap", "colormap": "viridis", "scale": "log",
                           "range": [-1.0, 0.0]},
                          {"kind": "colormap", "colormap": "viridis",
                           "opacity": {"kind": "linear", "points": [[1, 0], [0, 1]]}},
                          {"kind": "physical", "density_field": "nope"},
                          {"kind": "projection", "extra": 1}],
    "sampling": [{"step": 0.0}, {"termination": 2.0}, {"interpolation": "cubic"}],
    "tone_map": [{"exposure": -1.0}, {"background": [1, 2]}],
}


def test_bad_values_never_panic():
    """Every bad value through the documented API is a ValueError, TypeError or OSError,
    never a RuntimeError (what a panic at the boundary becomes)."""
    h = amray.synth("data1")
    allowed = (ValueError, TypeError, OSError, OverflowError, IndexError)
    tried = 0

    def attempt(f):
        nonlocal tried
        tried += 1
        try:
            f()
        except RuntimeError as e:  # noqa: PERF203
            pytest.fail(f"RuntimeError (a panic?): {e}")
        except allowed:
            pass

    for w, hgt in itertools.product(BAD_NUMBERS, [1, 16]):
        def sized(w=w, hgt=hgt):
            s = amray.Scene(h)
            s.width, s.height = w, hgt
            s.render()
        attempt(sized)
    for table, values in BAD_TABLES.items():
        for v in values:
            def set_and_render(table=table, v=v):
                s = amray.Scene(h)
                s.width = s.height = 8
                setattr(s, table, v)
                s.render()
            attempt(set_and_render)
    for n in BAD_NUMBERS:
        for key in ("step", "termination"):
            def sampled(n=n, key=key):
                s = amray.Scene(h)
                s.width = s.height = 8
                s.sampling = dict(s.sampling, **{key: n})
                s.render()
            attempt(sampled)
    for bad in ["", "x", "[camera]\nposition = 1", "field = 3", "\x00"]:
        attempt(lambda bad=bad: amray.Scene.from_toml(bad).render())
    for args in [(-1, 0, "density"), (0, 99, "density"), (0, 0, "nope"), (99, 0, "d")]:
        attempt(lambda args=args: h.read_field(*args))
    for axis in ["x", "q", "", "zz"]:
        attempt(lambda axis=axis: amray.projection(h, "density", axis))
    attempt(lambda: amray.synth("data1", seed=-1))
    attempt(lambda: amray.load("/dev/null"))
    assert tried > 50
