"""load, synth and info: the hierarchy as the library and the CLI see it."""

import json

import numpy as np
import pytest

import amray
from conftest import DATA, run_cli


def test_load_plotfile_has_its_levels_patches_and_fields():
    h = amray.load(DATA / "three_level_mixed_f32_be")
    assert h.format == "AMReX plotfile"
    assert len(h.levels) == 3
    assert h.num_patches == sum(len(h.patches(l)) for l in range(3))
    assert "density" in h.fields
    lo, hi = h.domain
    assert lo == [-1.0, -1.5, -2.0] and hi == [1.0, 1.5, 2.0]
    p = h.patches(1)[0]
    dx = h.levels[1]["dx"]
    assert p["left_edge"][0] == pytest.approx(lo[0] + p["lo"][0] * dx[0])


def test_synth_depends_on_the_seed():
    a = amray.synth("data1", seed=1)
    b = amray.synth("data1", seed=2)
    assert a.origin.startswith("synth:")
    fa = a.read_field(0, 0, "density")
    fb = b.read_field(0, 0, "density")
    assert fa.shape == tuple(np.subtract(a.patches(0)[0]["hi"], a.patches(0)[0]["lo"]))
    assert not np.array_equal(fa, fb)


@pytest.mark.parametrize("args", [
    ["--synth", "data1"],
    [DATA / "two_level_f64"],
    [DATA / "enzo" / "two_level" / "DD0000" / "DD0000"],
])
def test_info_is_the_cli_json(amray_bin, args):
    cli = json.loads(run_cli(amray_bin, "info", "--json", *args))
    if args[0] == "--synth":
        h = amray.synth(args[1])
    else:
        h = amray.load(args[0])
    ours = h.info()
    assert ours.keys() == cli.keys()
    cli.pop("seconds")
    ours.pop("seconds")
    assert ours == cli


def test_read_field_is_indexed_like_yt():
    h = amray.load(DATA / "two_level_f64")
    a = h.read_field(0, 0, "density")
    assert a.dtype == np.float64 and a.ndim == 3
    # x fastest in the library: numpy's Fortran order over (x, y, z).
    assert a.flags["F_CONTIGUOUS"]
