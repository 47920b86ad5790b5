"""Shared fixtures: the repository's paths, the `amray` binary (built when missing), and
a small yt dataset made with `yt.load_amr_grids`."""

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]
DATA = REPO / "crates" / "amray" / "tests" / "data"


@pytest.fixture(scope="session")
def amray_bin():
    """The CLI, for comparisons: $AMRAY_BIN, else target/release/amray (built if absent)."""
    path = Path(os.environ.get("AMRAY_BIN", REPO / "target" / "release" / "amray"))
    if not path.exists():
        subprocess.run(["cargo", "build", "--release", "-p", "amray-cli"], cwd=REPO, check=True)
    return path


def run_cli(amray_bin, *args):
    """Run the CLI, failing the test with its output when it fails."""
    r = subprocess.run([str(amray_bin), *map(str, args)], capture_output=True, text=True)
    assert r.returncode == 0, f"amray {' '.join(map(str, args))}: {r.stdout}{r.stderr}"
    return r.stdout


@pytest.fixture(scope="session")
def yt():
    yt = pytest.importorskip("yt")
    yt.set_log_level(40)
    return yt


@pytest.fixture(scope="session")
def amr_grids(yt):
    """Three levels (refinement 2) over [0, 1] x [0, 2] x [0, 1] with random positive
    density, in kpc so that the projection's unit conversion matters."""
    rng = np.random.default_rng(7)

    def grid(level, left, right, dims):
        return {"level": level, "left_edge": left, "right_edge": right,
                "dimensions": dims, "density": rng.uniform(0.1, 2.0, dims)}

    grids = [
        grid(0, [0.0, 0.0, 0.0], [1.0, 2.0, 1.0], [8, 16, 8]),
        grid(1, [0.25, 0.5, 0.25], [0.75, 1.25, 0.75], [8, 12, 8]),
        grid(1, [0.0, 1.5, 0.0], [0.25, 2.0, 0.5], [4, 8, 8]),
        grid(2, [0.375, 0.75, 0.375], [0.625, 1.0, 0.5], [8, 8, 4]),
    ]
    bbox = np.array([[0.0, 1.0], [0.0, 2.0], [0.0, 1.0]])
    return yt.load_amr_grids(grids, [8, 16, 8], bbox=bbox, length_unit="kpc")
