"""Write the FLASH (PARAMESH) fixture of amray's tests and its expected.json, and check
both with yt.

Run with the project's venv (h5py, numpy, yt 4.4.3):

    /work/venv/bin/python crates/amray/tests/data/make_flash.py

The file follows the layout of FLASH 3/4 plotfiles (`io_writeData` of the HDF5 I/O
unit, file format version 9) as yt's FLASH frontend reads them: one dataset per
variable shaped (nblocks, nzb, nyb, nxb), per block `bounding box` (nblocks, 3, 2),
`refine level` (1-based), `node type` (1 leaf, 2 parent of leaves, 3 above), `gid`
(6 neighbours, parent, 8 children; 1-based, -1 for none; the neighbours are not filled
here), `coordinates`, `block size`; `unknown names`; and the compound tables
`integer scalars`, `real scalars`, `integer runtime parameters`, `real runtime
parameters`, `string runtime parameters` of (name, value) with names padded by blanks
to 80 characters, as FLASH writes them.

The tree: two root blocks of 4^3 cells on [0,2] x [0,1] x [0,1]; the first refined into
eight, whose first (lowest corner) is refined again: 18 blocks on 3 levels, in
PARAMESH's Morton order (a block, then its children's subtrees). Every block, parents
included, holds dens = 1e-24 (1 + x + 2y + 3z) and temp = 1e4 (1 + x + yz) at its cell
centres, float32 as plotfiles store them; both are linear in each coordinate, so a
parent's values are also the means of its children's, as FLASH's restriction gives.
"""

import os

import h5py
import numpy as np
from fixture_common import projection, projection_json, write_expected

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "flash", "three_level")
NAME = "sedov_hdf5_plt_cnt_0002"
NB = (4, 4, 4)  # nxb, nyb, nzb
ROOTS = [((0.0, 0.0, 0.0), (1.0, 1.0, 1.0)), ((1.0, 0.0, 0.0), (2.0, 1.0, 1.0))]
DOMAIN_LO, DOMAIN_HI = (0.0, 0.0, 0.0), (2.0, 1.0, 1.0)
TIME = 0.0125
FIELDS = ["dens", "temp"]


def field(name, x, y, z):
    if name == "dens":
        return 1e-24 * (1.0 + x + 2.0 * y + 3.0 * z)
    return 1e4 * (1.0 + x + y * z)


def children(lo, hi):
    """The eight children of a block, x fastest then y then z (PARAMESH's order)."""
    mid = [(lo[a] + hi[a]) / 2 for a in range(3)]
    out = []
    for k in range(2):
        for j in range(2):
            for i in range(2):
                c = (i, j, k)
                clo = tuple(lo[a] if c[a] == 0 else mid[a] for a in range(3))
                chi = tuple(mid[a] if c[a] == 0 else hi[a] for a in range(3))
                out.append((clo, chi))
    return out


def tree():
    """Blocks in Morton order: (lo, hi, level 1-based, parent index or -1, children)."""
    blocks = []

    def add(lo, hi, level, parent, refine):
        me = len(blocks)
        blocks.append({"lo": lo, "hi": hi, "level": level, "parent": parent, "kids": []})
        if refine:
            for n, (clo, chi) in enumerate(children(lo, hi)):
                blocks[me]["kids"].append(len(blocks))
                add(clo, chi, level + 1, me, refine=(level == 1 and n == 0))
        return me

    add(*ROOTS[0], 1, -1, refine=True)
    add(*ROOTS[1], 1, -1, refine=False)
    return blocks


def node_type(b, blocks):
    if not b["kids"]:
        return 1
    return 2 if all(not blocks[c]["kids"] for c in b["kids"]) else 3


def block_values(name, b):
    """Values at the block's cell centres, shaped (nz, ny, nx)."""
    c = [
        b["lo"][a] + (np.arange(NB[a]) + 0.5) * (b["hi"][a] - b["lo"][a]) / NB[a]
        for a in range(3)
    ]
    z, y, x = np.meshgrid(c[2], c[1], c[0], indexing="ij")
    return field(name, x, y, z).astype("<f4")


def table(rows, value_dtype):
    dt = np.dtype([("name", "S80"), ("value", value_dtype)])
    return np.array([(n.ljust(80).encode(), v) for n, v in rows], dtype=dt)


def write(path, blocks):
    n = len(blocks)
    with h5py.File(path, "w") as f:
        for name in FIELDS:
            f.create_dataset(name, data=np.stack([block_values(name, b) for b in blocks]))
        f.create_dataset("unknown names", data=np.array([[s.encode()] for s in FIELDS], "S4"))
        f.create_dataset(
            "bounding box",
            data=np.array([[[b["lo"][a], b["hi"][a]] for a in range(3)] for b in blocks]),
        )
        f.create_dataset("refine level", data=np.array([b["level"] for b in blocks], "<i4"))
        f.create_dataset(
            "node type", data=np.array([node_type(b, blocks) for b in blocks], "<i4")
        )
        gid = np.full((n, 15), -1, dtype="<i4")
        for i, b in enumerate(blocks):
            gid[i, 6] = b["parent"] + 1 if b["parent"] >= 0 else -1
            for c, kid in enumerate(b["kids"]):
                gid[i, 7 + c] = kid + 1
        f.create_dataset("gid", data=gid)
        f.create_dataset(
            "coordinates",
            data=np.array([[(b["lo"][a] + b["hi"][a]) / 2 for a in range(3)] for b in blocks]),
        )
        f.create_dataset(
            "block size",
            data=np.array([[b["hi"][a] - b["lo"][a] for a in range(3)] for b in blocks]),
        )
        f.create_dataset("file format version", data=np.array([9], "<i4"))
        f.create_dataset(
            "integer scalars",
            data=table(
                [("nxb", NB[0]), ("nyb", NB[1]), ("nzb", NB[2]), ("globalnumblocks", n),
                 ("nstep", 20), ("dimensionality", 3)],
                "<i4",
            ),
        )
        f.create_dataset("real scalars", data=table([("time", TIME), ("dt", 1e-3)], "<f8"))
        f.create_dataset(
            "integer runtime parameters",
            data=table(
                [("lrefine_min", 1), ("lrefine_max", 3), ("nblockx", 2), ("nblocky", 1),
                 ("nblockz", 1)],
                "<i4",
            ),
        )
        f.create_dataset(
            "real runtime parameters",
            data=table(
                [(f"{ax}{s}", (DOMAIN_LO if s == "min" else DOMAIN_HI)[a])
                 for a, ax in enumerate("xyz") for s in ("min", "max")]
                + [("gamma", 5.0 / 3.0)],
                "<f8",
            ),
        )
        f.create_dataset(
            "string runtime parameters",
            data=table([("geometry", "cartesian".ljust(80).encode())], "S80"),
        )


def expected(blocks):
    grids, leaf_cells = [], 0
    leaf_sum = {n: 0.0 for n in FIELDS}
    dx0 = [(ROOTS[0][1][a] - ROOTS[0][0][a]) / NB[a] for a in range(3)]
    for i, b in enumerate(blocks):
        l = b["level"] - 1
        dx = [dx0[a] / 2**l for a in range(3)]
        lo = [round((b["lo"][a] - DOMAIN_LO[a]) / dx[a]) for a in range(3)]
        flat = {n: block_values(n, b).ravel().astype("f8") for n in FIELDS}
        uncovered = 0 if b["kids"] else NB[0] * NB[1] * NB[2]
        grids.append(
            {
                "id": i + 1,
                "level": l,
                "node_type": node_type(b, blocks),
                "start_index": lo,
                "end_index": [lo[a] + NB[a] - 1 for a in range(3)],
                "left_edge": list(b["lo"]),
                "right_edge": list(b["hi"]),
                "dims": list(NB),
                "uncovered_cells": uncovered,
                "sum": {n: float(flat[n].sum()) for n in FIELDS},
                "first": {n: float(flat[n][0]) for n in FIELDS},
                "second": {n: float(flat[n][1]) for n in FIELDS},
                "last": {n: float(flat[n][-1]) for n in FIELDS},
                "min": {n: float(flat[n].min()) for n in FIELDS},
                "max": {n: float(flat[n].max()) for n in FIELDS},
            }
        )
        if uncovered:
            leaf_cells += uncovered
            for n in FIELDS:
                leaf_sum[n] += float(flat[n].sum())
    return grids, leaf_cells, leaf_sum


def check_with_yt(path, grids):
    """yt reads the same blocks, values and coverage; returns its z projection."""
    import yt

    ds = yt.load(path)
    assert type(ds).__name__ == "FLASHDataset", type(ds)
    assert float(ds.current_time) == TIME
    assert list(ds.domain_dimensions) == [8, 4, 4], ds.domain_dimensions
    assert ds.index.num_grids == len(grids)
    assert sorted(f for t, f in ds.field_list if t == "flash") == sorted(FIELDS)
    for g, e in zip(ds.index.grids, grids, strict=True):
        assert g.id == e["id"] and g.Level == e["level"], (g, e)
        assert list(g.ActiveDimensions) == e["dims"], (g, e)
        assert np.allclose(g.LeftEdge.d, e["left_edge"], rtol=0, atol=1e-14)
        assert np.allclose(g.RightEdge.d, e["right_edge"], rtol=0, atol=1e-14)
        assert list(g.get_global_startindex()) == e["start_index"], (g, e)
        assert int(g.child_mask.sum()) == e["uncovered_cells"], (g, e)
        for n in FIELDS:
            v = g["flash", n].d.transpose().ravel()
            assert abs(v.sum() - e["sum"][n]) <= 1e-12 * abs(e["sum"][n]), (g, n)
            assert v[0] == e["first"][n] and v[1] == e["second"][n], (g, n)
            assert v[-1] == e["last"][n], (g, n)
    img = projection(ds, ("flash", "dens"), 2 ** max(e["level"] for e in grids))
    # Rows along y from the lowest, columns along x (dens grows with x and 2y), in the
    # root block that is not refined: 4 finest pixels per cell of it.
    dx = (DOMAIN_HI[0] - DOMAIN_LO[0]) / img.shape[1]
    depth = DOMAIN_HI[2] - DOMAIN_LO[2]
    assert np.isclose(img[0, -1] - img[0, -2], 1e-24 * 4 * dx * depth, rtol=1e-5)
    return img


def main():
    os.makedirs(OUT, exist_ok=True)
    path = os.path.join(OUT, NAME)
    blocks = tree()
    write(path, blocks)
    grids, leaf_cells, leaf_sum = expected(blocks)
    img = check_with_yt(path, grids)
    doc = {
        "about": "FLASH 4 plotfile (file format version 9, PARAMESH): 2 root blocks of "
        "4^3 cells on [0,2] x [0,1] x [0,1], the first refined into 8, the first of those "
        "into 8 again: 18 blocks, 3 levels, every block (parents too) with data; float32; "
        "dens = 1e-24 (1 + x + 2y + 3z), temp = 1e4 (1 + x + yz) at cell centres",
        "schema": "file: the HDF5 file. Per block in file order (Morton): id (1-based, "
        "yt's grid id), level (refine level - 1), node_type, start_index / end_index "
        "(inclusive cell indices of the level), left_edge / right_edge (bounding box), "
        "dims, uncovered_cells (0 for a refined block), and per field sum / min / max "
        "and first / second / last (flat index 0, 1, n-1, x fastest) of its f32 values "
        "summed in f64. leaf_cells / leaf_sum over leaf blocks. projection: yt's z "
        "projection of dens, the whole image.",
        "generator": "crates/amray/tests/data/make_flash.py (h5py)",
        "reader_check": "yt 4.4.3",
        "file": NAME,
        "time": TIME,
        "domain": [8, 4, 4],
        "domain_left_edge": list(DOMAIN_LO),
        "domain_right_edge": list(DOMAIN_HI),
        "refine_by": 2,
        "max_level": max(g["level"] for g in grids),
        "num_grids": len(grids),
        "dtype": "<f4",
        "fields": FIELDS,
        "leaf_cells": leaf_cells,
        "leaf_sum": leaf_sum,
        "grids": grids,
        "projection": projection_json(img, "dens", whole=True),
    }
    write_expected(OUT, doc, path)

if __name__ == "__main__":
    main()
