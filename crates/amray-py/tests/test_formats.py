"""The Chombo, FLASH and Athena++ fixtures through the Python module: ``amray.load``
(amray's own readers) renders them, and ``from_yt`` of the same files as yt loads them
gives ``amray.projection`` equal to yt's ``ds.proj`` on the same pixels (1e-5 of the
maximum); for Athena++, whose yt index holds only the leaf meshblocks, through the coarse
patches ``from_yt`` averages down."""

import numpy as np
import pytest

import amray
from conftest import DATA
from test_yt import assert_close, yt_projection

FIXTURES = {
    "chombo": (DATA / "chombo" / "three_level" / "plot.0010.3d.hdf5", ("chombo", "density")),
    "flash": (DATA / "flash" / "three_level" / "sedov_hdf5_plt_cnt_0002", ("flash", "dens")),
    "athena": (DATA / "athena" / "three_level" / "blast.out1.00003.athdf", ("athena_pp", "rho")),
}


@pytest.mark.parametrize("name", sorted(FIXTURES))
def test_load_renders_the_fixture(name):
    h = amray.load(FIXTURES[name][0])
    assert len(h.levels) == 3
    s = amray.Scene(h)
    s.width, s.height = 32, 24
    radiance, transmittance = s.render(backend="cpu")
    assert radiance.shape == (24, 32, 3) and transmittance.shape == (24, 32, 3)
    assert radiance.max() > 0 and transmittance.min() < 1


@pytest.mark.parametrize("name", sorted(FIXTURES))
@pytest.mark.parametrize("axis", ["x", "z"])
def test_from_yt_projection_equals_yt(yt, name, axis):
    pytest.importorskip("h5py")
    path, field = FIXTURES[name]
    ds = yt.load(str(path))
    a = amray.projection(ds, field, axis)
    assert_close(a, yt_projection(ds, field, axis, a.shape))


def test_from_yt_of_leaf_only_grids_averages_the_coarse_levels_down(yt):
    path, field = FIXTURES["athena"]
    ds = yt.load(str(path))
    h = amray.from_yt(ds, fields=[field])
    # yt's index holds the 37 leaves; the three refined blocks come back averaged down.
    assert h.num_patches > len(ds.index.grids)
    ours = amray.load(path)
    assert [lev["patches"] for lev in h.levels][-1] == [lev["patches"] for lev in ours.levels][-1]
    np.testing.assert_allclose(
        sum(float(np.sum(h.read_field(0, p, "rho"))) for p in range(len(h.patches(0)))),
        sum(float(np.sum(ours.read_field(0, p, "rho"))) for p in range(len(ours.patches(0)))),
        rtol=1e-6,
    )
