"""`amray render -o x.fits` read back with astropy: the built binary renders the Athena++
fixture (the projection of rho along z, one pixel per finest cell, and a colormap), and
astropy must find the header (field, transfer function, units, WCS) and the pixels that
`amray render -o x.npy` of the same view writes.

Run with `pytest crates/amray-cli/tests/python/test_fits.py` after
`cargo build --release -p amray-cli`; `AMRAY` names another binary.
"""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest
from astropy.io import fits
from astropy.wcs import WCS

REPO = Path(__file__).resolve().parents[4]
FIXTURE = REPO / "crates/amray/tests/data/athena/three_level/blast.out1.00003.athdf"
AMRAY = Path(os.environ.get("AMRAY", REPO / "target/release/amray"))
# The fixture's finest level: 64 x 32 cells across x and y on [-1, 1] x [0, 1].
WIDTH, HEIGHT, DX = 64, 32, 2.0 / 64


def render(tmp_path, name, *flags):
    if not AMRAY.exists():
        pytest.skip(f"{AMRAY} is not built")
    out = tmp_path / name
    cmd = [str(AMRAY), "render", str(FIXTURE), "-o", str(out), "--view", "z",
           "--width", str(WIDTH), *flags]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


def test_projection_is_one_plane_with_units_and_a_wcs(tmp_path):
    flags = ["--tf", "projection", "--field", "rho", "--interp", "nearest"]
    path = render(tmp_path, "proj.fits", *flags)
    npy = np.load(render(tmp_path, "proj.npy", *flags))
    with fits.open(path) as hdul:
        hdu = hdul[0]
        h = hdu.header
        assert hdu.data.shape == (HEIGHT, WIDTH)
        assert hdu.data.dtype.kind == "f" and hdu.data.dtype.itemsize == 4
        # FITS rows run bottom up; the NPY's row 0 is the top of the image.
        assert np.array_equal(hdu.data, npy[::-1, :, 0])
        assert h["FIELD"] == "rho"
        assert h["TRANSFUN"] == "projection"
        assert h["BUNIT"] == "code_rho*code_length"
        assert h["DATASET"] == str(FIXTURE)
        wcs = WCS(h)
        # Pixel (0, 0) is the centre of the lowest-x, lowest-y finest cell; one pixel
        # per finest cell.
        x, y = wcs.pixel_to_world_values(0, 0)
        assert abs(x - (-1.0 + DX / 2)) < 1e-9 and abs(y - DX / 2) < 1e-9
        x, y = wcs.pixel_to_world_values(WIDTH - 1, HEIGHT - 1)
        assert abs(x - (1.0 - DX / 2)) < 1e-9 and abs(y - (1.0 - DX / 2)) < 1e-9
        assert list(wcs.wcs.cunit) == ["code_length", "code_length"]
        assert hdu.data.max() > 1.0


def test_colormap_is_three_planes_r_g_b(tmp_path):
    path = render(tmp_path, "cmap.fits", "--tf", "colormap", "--field", "temperature")
    npy = np.load(render(tmp_path, "cmap.npy", "--tf", "colormap", "--field", "temperature"))
    with fits.open(path) as hdul:
        data = hdul[0].data
        assert data.shape == (3, HEIGHT, WIDTH)
        for c in range(3):
            assert np.array_equal(data[c], npy[::-1, :, c])
        assert hdul[0].header["TRANSFUN"] == "colormap"
        assert not np.array_equal(data[0], data[1])
