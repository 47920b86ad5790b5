"""from_yt on yt's own datasets and the project's fixtures as yt loads them, and
amray.projection against yt's ds.proj on the same pixels (1e-5 of the maximum)."""

import numpy as np
import pytest

import amray
from conftest import DATA

AXES = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}  # yt's image axes for each view axis


def yt_projection(ds, field, axis, shape):
    """yt's projection buffer over the whole domain, `shape` = (rows, columns)."""
    ih, iv = AXES[axis]
    proj = ds.proj(field, axis)
    w = ds.domain_width
    frb = proj.to_frb(w[ih], (shape[1], shape[0]), height=w[iv], center=ds.domain_center)
    return np.asarray(frb[field].d, dtype=np.float64)


def assert_close(a, y):
    assert a.shape == y.shape
    assert y.max() > 0
    err = np.abs(a - y).max() / np.abs(y).max()
    assert err < 1e-5, f"max |amray - yt| is {err:.2e} of the maximum"


def test_from_yt_keeps_the_grids_and_their_values(amr_grids):
    h = amray.from_yt(amr_grids, fields=[("stream", "density")])
    assert h.fields == ["density"]
    assert len(h.levels) == 3
    assert h.num_patches == len(amr_grids.index.grids)
    assert [lev["ratio_to_next"] for lev in h.levels] == [[2, 2, 2], [2, 2, 2], None]
    for g in amr_grids.index.grids:
        level = h.patches(int(g.Level))
        lo = [int(i) for i in g.get_global_startindex()]
        p = [i for i, q in enumerate(level) if q["lo"] == lo][0]
        np.testing.assert_array_equal(h.read_field(int(g.Level), p, "density"),
                                      g[("stream", "density")].d)


@pytest.mark.parametrize("order", ["C", "F"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_grid_arrays_are_held_not_copied(order, dtype):
    """A change to the array after the hierarchy is made shows in what the library reads:
    it holds the array itself (either memory order), and copies only on reading."""
    a = np.zeros((4, 6, 8), dtype=dtype, order=order)
    h = amray._amray.from_grids("t", [0.0] * 3, [1.0, 1.5, 2.0], [4, 6, 8], [], ["rho"],
                                [(0, [0, 0, 0], [4, 6, 8], [a])])
    a[...] = np.arange(a.size, dtype=dtype).reshape(a.shape)
    got = h.read_field(0, 0, "rho")
    assert got.dtype == dtype
    np.testing.assert_array_equal(got, a)


@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_projection_of_load_amr_grids_equals_yt(amr_grids, axis):
    field = ("stream", "density")
    a = amray.projection(amr_grids, field, axis)
    assert_close(a, yt_projection(amr_grids, field, axis, a.shape))


@pytest.mark.parametrize("fixture", ["two_level_f64", "three_level_mixed_f32_be"])
@pytest.mark.parametrize("axis", ["x", "y", "z"])
def test_projection_of_amrex_fixtures_equals_yt(yt, fixture, axis):
    ds = yt.load(str(DATA / fixture))
    field = ("boxlib", "density")
    a = amray.projection(ds, field, axis)
    assert_close(a, yt_projection(ds, field, axis, a.shape))


@pytest.mark.parametrize("path", ["two_level/DD0000/DD0000", "three_level/DD0003/DD0003"])
@pytest.mark.parametrize("axis", ["x", "z"])
def test_projection_of_enzo_fixtures_equals_yt(yt, path, axis):
    pytest.importorskip("h5py")
    ds = yt.load(str(DATA / "enzo" / path))
    field = ("gas", "density")
    a = amray.projection(ds, field, axis)
    assert_close(a, yt_projection(ds, field, axis, a.shape))


def test_from_yt_of_a_plotfile_renders_as_amray_load_does(yt):
    path = DATA / "two_level_f64"
    ds = yt.load(str(path))
    ours = amray.load(path)
    theirs = amray.from_yt(ds, fields=[("boxlib", "density")])
    a, b = amray.Scene(ours), amray.Scene(theirs)
    for s in (a, b):
        s.field = "density"
        s.width, s.height = 24, 24
    np.testing.assert_array_equal(a.render()[0], b.render()[0])


def test_projection_of_a_hierarchy_is_in_its_own_units():
    h = amray.load(DATA / "two_level_f64")
    a = amray.projection(h, "density", "z")
    finest = h.levels[-1]
    assert a.shape == (16 * finest["domain"][1][1] // 16, finest["domain"][1][0])
    assert a.dtype == np.float64 and a.min() > 0
