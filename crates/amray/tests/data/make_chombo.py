"""Write the Chombo fixture of amray's tests and its expected.json, and check both with yt.

Run with the project's venv (h5py, numpy, yt 4.4.3):

    /work/venv/bin/python crates/amray/tests/data/make_chombo.py

The file follows the layout Chombo's `WriteAMRHierarchyHDF5` writes and yt's Chombo
frontend reads: root attributes `num_components`, `component_N`, `num_levels`, `time`;
group `Chombo_global` with `SpaceDim`; per level `level_N` with attributes `ref_ratio`,
`dx`, `prob_domain` (compound lo_i..hi_k), datasets `boxes` (compound lo_i..hi_k, inclusive
cell indices of the level), `data:offsets=0` (start of each box in `data:datatype=0`),
`data:datatype=0` (per box, component by component, the box grown by `outputGhost`
cells, x fastest) and a group `data_attributes` with `outputGhost` and `comps`.

The fields are analytic at cell centres, so every number below can be recomputed:
density = 1e-24 (1 + x + 2y + 3z) g/cm^3 and pressure = 1e-12 (1 + 4x + yz) erg/cm^3,
both linear in each coordinate, so a coarse cell's value is also the mean of the
finer cells over it. Ghost cells hold -7, which no valid cell does: a reader that
does not cut them gives wrong sums.
"""

import os

import h5py
import numpy as np
from fixture_common import projection, projection_json, write_expected

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "chombo", "three_level")
NAME = "plot.0010.3d.hdf5"
GHOST = 1
SENTINEL = -7.0
TIME = 0.25
DX0 = 1.0 / 16.0
DOMAIN = (16, 12, 8)  # level-0 cells: [0,1] x [0,0.75] x [0,0.5]
RATIO = 2
# Inclusive (lo, hi) boxes per level, in that level's index space.
LEVELS = [
    [((0, 0, 0), (7, 11, 7)), ((8, 0, 0), (15, 11, 7))],
    [((8, 4, 4), (23, 15, 11)), ((24, 8, 0), (31, 19, 7))],
    [((20, 12, 10), (35, 23, 17))],
]
FIELDS = ["density", "pressure"]

BOX_DT = np.dtype([(f"{s}_{a}", "<i4") for s in ("lo", "hi") for a in "ijk"])
GHOST_DT = np.dtype([(f"intvect{a}", "<i4") for a in "ijk"])


def field(name, x, y, z):
    if name == "density":
        return 1e-24 * (1.0 + x + 2.0 * y + 3.0 * z)
    return 1e-12 * (1.0 + 4.0 * x + y * z)


def cell_values(name, lo, hi, dx):
    """Values at the centres of cells lo..hi (inclusive), shaped (nz, ny, nx)."""
    c = [(np.arange(lo[a], hi[a] + 1) + 0.5) * dx for a in range(3)]
    z, y, x = np.meshgrid(c[2], c[1], c[0], indexing="ij")
    return field(name, x, y, z)


def stored_values(name, lo, hi, dx):
    """The box grown by GHOST cells, ghosts set to SENTINEL, shaped (nz, ny, nx)."""
    g = GHOST
    n = [hi[a] - lo[a] + 1 + 2 * g for a in range(3)]
    out = np.full((n[2], n[1], n[0]), SENTINEL)
    out[g : n[2] - g, g : n[1] - g, g : n[0] - g] = cell_values(name, lo, hi, dx)
    return out


def write(path):
    with h5py.File(path, "w") as f:
        f.attrs["num_components"] = np.int32(len(FIELDS))
        for i, name in enumerate(FIELDS):
            f.attrs[f"component_{i}"] = np.bytes_(name)
        f.attrs["num_levels"] = np.int32(len(LEVELS))
        f.attrs["max_level"] = np.int32(len(LEVELS) - 1)
        f.attrs["time"] = np.float64(TIME)
        f.attrs["iteration"] = np.int32(10)
        f.attrs["filetype"] = np.bytes_("VanillaAMRFileType")
        g = f.create_group("Chombo_global")
        g.attrs["SpaceDim"] = np.int32(3)
        g.attrs["testReal"] = np.float64(0.0)
        for l, boxes in enumerate(LEVELS):
            dx = DX0 / RATIO**l
            lev = f.create_group(f"level_{l}")
            lev.attrs["ref_ratio"] = np.int32(RATIO)
            lev.attrs["dx"] = np.float64(dx)
            lev.attrs["dt"] = np.float64(0.01 / RATIO**l)
            lev.attrs["time"] = np.float64(TIME)
            hi = tuple(DOMAIN[a] * RATIO**l - 1 for a in range(3))
            lev.attrs["prob_domain"] = np.array((0, 0, 0) + hi, dtype=BOX_DT)
            lev.create_dataset(
                "boxes", data=np.array([lo + hi for lo, hi in boxes], dtype=BOX_DT)
            )
            chunks, offsets = [], [0]
            for lo, hi in boxes:
                for name in FIELDS:
                    chunks.append(stored_values(name, lo, hi, dx).ravel())
                offsets.append(offsets[-1] + sum(c.size for c in chunks[-len(FIELDS) :]))
            lev.create_dataset("data:offsets=0", data=np.array(offsets, dtype="<i8"))
            lev.create_dataset("data:datatype=0", data=np.concatenate(chunks))
            da = lev.create_group("data_attributes")
            da.attrs["outputGhost"] = np.array((GHOST,) * 3, dtype=GHOST_DT)
            da.attrs["comps"] = np.int32(len(FIELDS))
            da.attrs["objectType"] = np.bytes_("FArrayBox")


def covered(l, lo, hi):
    """Mask shaped (nz, ny, nx) of the cells of box lo..hi on level l under level l + 1."""
    n = [hi[a] - lo[a] + 1 for a in range(3)]
    mask = np.zeros((n[2], n[1], n[0]), dtype=bool)
    if l + 1 >= len(LEVELS):
        return mask
    for flo, fhi in LEVELS[l + 1]:
        clo = [max(flo[a] // RATIO, lo[a]) - lo[a] for a in range(3)]
        chi = [min(fhi[a] // RATIO, hi[a]) - lo[a] + 1 for a in range(3)]
        if all(clo[a] < chi[a] for a in range(3)):
            mask[clo[2] : chi[2], clo[1] : chi[1], clo[0] : chi[0]] = True
    return mask


def expected():
    grids, leaf_cells = [], 0
    leaf_sum = {n: 0.0 for n in FIELDS}
    gid = 0
    for l, boxes in enumerate(LEVELS):
        dx = DX0 / RATIO**l
        for lo, hi in boxes:
            vals = {n: cell_values(n, lo, hi, dx) for n in FIELDS}
            cov = covered(l, lo, hi)
            flat = {n: v.ravel() for n, v in vals.items()}
            grids.append(
                {
                    "id": gid,
                    "level": l,
                    "start_index": list(lo),
                    "end_index": list(hi),
                    "left_edge": [lo[a] * dx for a in range(3)],
                    "right_edge": [(hi[a] + 1) * dx for a in range(3)],
                    "dims": [hi[a] - lo[a] + 1 for a in range(3)],
                    "uncovered_cells": int((~cov).sum()),
                    "sum": {n: float(flat[n].sum()) for n in FIELDS},
                    "first": {n: float(flat[n][0]) for n in FIELDS},
                    "second": {n: float(flat[n][1]) for n in FIELDS},
                    "last": {n: float(flat[n][-1]) for n in FIELDS},
                    "min": {n: float(flat[n].min()) for n in FIELDS},
                    "max": {n: float(flat[n].max()) for n in FIELDS},
                }
            )
            gid += 1
            leaf_cells += int((~cov).sum())
            for n in FIELDS:
                leaf_sum[n] += float(vals[n][~cov].sum())
    return grids, leaf_cells, leaf_sum


def check_with_yt(path, grids):
    """yt reads the same boxes, values and coverage; returns its z projection."""
    import yt

    ds = yt.load(path)
    assert type(ds).__name__ == "ChomboDataset", type(ds)
    assert float(ds.current_time) == TIME
    assert list(ds.domain_dimensions) == list(DOMAIN)
    assert ds.index.num_grids == len(grids)
    fields = sorted(f for t, f in ds.field_list if t == "chombo")
    assert fields == sorted(FIELDS), fields
    for g, e in zip(ds.index.grids, grids, strict=True):
        assert g.Level == e["level"], (g, e)
        assert list(g.ActiveDimensions) == e["dims"], (g, e)
        assert np.allclose(g.LeftEdge.d, e["left_edge"], rtol=0, atol=1e-14)
        assert np.allclose(g.RightEdge.d, e["right_edge"], rtol=0, atol=1e-14)
        assert int(g.child_mask.sum()) == e["uncovered_cells"], (g, e)
        for n in FIELDS:
            # yt's arrays are (x, y, z); ours are flat x fastest.
            v = g["chombo", n].d.transpose().ravel()
            assert abs(v.sum() - e["sum"][n]) <= 1e-12 * abs(e["sum"][n]), (g, n)
            assert v[0] == e["first"][n] and v[1] == e["second"][n], (g, n)
            assert v[-1] == e["last"][n], (g, n)
    refine = RATIO ** (len(LEVELS) - 1)
    img = projection(ds, ("chombo", "density"), refine)
    # Rows along y from the lowest, columns along x: density grows by dx (x) and 2 dx
    # (y) per pixel, times the depth 0.5, away from the level-2 box.
    dx, depth = DX0 / refine, DOMAIN[2] * DX0
    assert np.isclose(img[0, 1] - img[0, 0], 1e-24 * dx * depth, rtol=1e-6)
    assert np.isclose(img[1, 0] - img[0, 0], 2e-24 * dx * depth, rtol=1e-6)
    return img


def main():
    os.makedirs(OUT, exist_ok=True)
    path = os.path.join(OUT, NAME)
    write(path)
    grids, leaf_cells, leaf_sum = expected()
    img = check_with_yt(path, grids)
    doc = {
        "about": "Chombo HDF5 (as Chombo's WriteAMRHierarchyHDF5 writes it): 16 x 12 x 8 "
        "level-0 cells on [0,1] x [0,0.75] x [0,0.5] in two boxes, two level-1 boxes and "
        "one level-2 box (ref_ratio 2), one ghost cell per side stored (value -7), "
        "float64; density = 1e-24 (1 + x + 2y + 3z), pressure = 1e-12 (1 + 4x + yz) at "
        "cell centres",
        "schema": "file: the HDF5 file. Per grid in file order (level by level, box by "
        "box): level, start_index / end_index (inclusive cell indices of the level), "
        "left_edge / right_edge, dims, uncovered_cells (cells under no finer box), and "
        "per field sum / min / max and first / second / last (flat index 0, 1, n-1, x "
        "fastest) over the valid cells. leaf_cells / leaf_sum over cells under no finer "
        "box. projection: yt's z projection of density.",
        "generator": "crates/amray/tests/data/make_chombo.py (h5py)",
        "reader_check": "yt 4.4.3",
        "file": NAME,
        "time": TIME,
        "domain": list(DOMAIN),
        "domain_left_edge": [0.0, 0.0, 0.0],
        "domain_right_edge": [DOMAIN[a] * DX0 for a in range(3)],
        "refine_by": RATIO,
        "max_level": len(LEVELS) - 1,
        "num_grids": len(grids),
        "num_ghost_zones": GHOST,
        "dtype": "<f8",
        "fields": FIELDS,
        "leaf_cells": leaf_cells,
        "leaf_sum": leaf_sum,
        "grids": grids,
        "projection": projection_json(img, "density", whole=False),
    }
    write_expected(OUT, doc, path)

if __name__ == "__main__":
    main()
