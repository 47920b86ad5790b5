#!/usr/bin/env python3
"""Write the Athena++ fixture `tests/data/athena/three_level/blast.out1.00003.athdf`, check it
with yt and write its `expected.json` and yt's projection `yt_proj_rho.json`.

Run with a Python that has h5py, numpy and yt 4.4.3 (the project's test venv):
`python3 crates/amray/tests/data/make_athena.py`.

The file follows the layout Athena++'s `athena_hdf5.cpp` writes and yt's `athena_pp`
frontend reads (written here from that description, not from their code):

- root attributes: `Coordinates` ("cartesian"), `RootGridX1..3` ([min, max, ratio]; ratio 1
  is a uniform mesh), `RootGridSize`, `MeshBlockSize`, `NumMeshBlocks`, `MaxLevel`, `Time`,
  `NumCycles`, `DatasetNames`, `NumVariables` (per dataset), `VariableNames` (all datasets'
  variables in order);
- datasets `Levels` (int32, per block, 0 = root level), `LogicalLocations` (int64,
  (nblocks, 3): the block's position in blocks of its level), `x1f/x2f/x3f` (face
  coordinates, (nblocks, nx + 1)), `x1v/x2v/x3v` (centres), and per entry of
  `DatasetNames` one float32 dataset `(nvar, nblocks, nx3, nx2, nx1)`.

Only the leaves of the block tree are stored. The mesh: a root grid of 16 x 8 x 8 cells on
[-1, 1] x [0, 1] x [0, 1] in 4^3-cell meshblocks (4 x 2 x 2 root blocks); root blocks (1, 0, 1)
and (2, 0, 1) refined once (16 level-1 blocks, a region not aligned to the domain), and
level-1 block (3, 0, 3) refined again (8 level-2 blocks); 2:1 balance holds, as Athena++
enforces. Blocks are stored in Z-order (depth first, x fastest), as Athena++ orders them.

expected.json keeps the schema of the other fixtures. Per stored meshblock its index in the
file, level, logical location, edges, and per variable sum / min / max / first / second /
last of its float32 values (x fastest, summed in float64); and per level of the hierarchy
amray must build (leaves plus coarse blocks averaged down from their children) each
patch's box in that level's cell indices, whether it is a leaf, and its rho sum and
derived temperature sum. The temperature is T = mu m_H press / (rho k_B) with mu = 0.6 and
Enzo's constants, taking the code units as CGS (yt's default for Athena++); for a coarse
block it is computed from the averaged press and rho.
"""

import json
import os
from pathlib import Path

import h5py
import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "athena" / "three_level"
NAME = "blast.out1.00003.athdf"

ROOT = np.array([16, 8, 8])
MBS = np.array([4, 4, 4])
LO = np.array([-1.0, 0.0, 0.0])
HI = np.array([1.0, 1.0, 1.0])
TIME = 0.25
REFINED = {(0, (1, 0, 1)), (0, (2, 0, 1)), (1, (3, 0, 3))}
DATASETS = [("prim", ["rho", "press", "vel1", "vel2", "vel3"]), ("B", ["Bcc1", "Bcc2", "Bcc3"])]

MU = 0.6
M_H = 1.67262171e-24  # Enzo's phys_constants.h, as amray's Enzo reader uses
K_B = 1.3806504e-16


def fields(x, y, z):
    """Every variable at cell centres (x, y, z): smooth, positive where it must be."""
    return {
        "rho": 1.0 + 0.5 * (x + 1.0) ** 2 + 2.0 * y + 3.0 * z * z + 0.25 * np.sin(7.0 * x * y),
        "press": 0.1 + 0.2 * x * x + y * z + 0.05 * np.cos(5.0 * z),
        "vel1": x,
        "vel2": y - z,
        "vel3": 0.5 + 0.0 * x,
        "Bcc1": 0.1 + 0.0 * x,
        "Bcc2": x * y,
        "Bcc3": z,
    }


def leaves():
    """(level, (lx1, lx2, lx3)) of every leaf, in Z-order."""
    out = []

    def visit(level, loc):
        if (level, loc) in REFINED:
            for c in range(8):
                child = tuple(2 * loc[a] + ((c >> a) & 1) for a in range(3))
                visit(level + 1, child)
        else:
            out.append((level, loc))

    nroot = ROOT // MBS
    # Athena++ walks the root blocks in Z-order too; for these counts (4 x 2 x 2) that is
    # x fastest within 2 x 2 x 2 groups.
    roots = [(i, j, k) for k in range(nroot[2]) for j in range(nroot[1]) for i in range(nroot[0])]
    roots.sort(key=lambda l: (l[0] // 2, l[2], l[1], l[0] % 2))
    for loc in roots:
        visit(0, loc)
    return out


def block_geometry(level, loc):
    dx = (HI - LO) / ROOT / 2**level
    lo = LO + np.array(loc) * MBS * dx
    faces = [lo[a] + dx[a] * np.arange(MBS[a] + 1) for a in range(3)]
    centres = [0.5 * (f[1:] + f[:-1]) for f in faces]
    return faces, centres


def block_values(level, loc):
    """{name: float32 array (nx3, nx2, nx1)} of one block."""
    _, (xc, yc, zc) = block_geometry(level, loc)
    z, y, x = np.meshgrid(zc, yc, xc, indexing="ij")
    return {k: v.astype(np.float32) for k, v in fields(x, y, z).items()}


def stats(a):
    flat = a.reshape(-1)
    return {
        "sum": float(flat.astype(np.float64).sum()),
        "min": float(flat.min()),
        "max": float(flat.max()),
        "first": float(flat[0]),
        "second": float(flat[1]),
        "last": float(flat[-1]),
    }


def temperature(press, rho):
    return MU * M_H * press.astype(np.float64) / (rho.astype(np.float64) * K_B)


def write(path, blocks):
    names = [v for _, vs in DATASETS for v in vs]
    n = len(blocks)
    with h5py.File(path, "w") as f:
        f.attrs["Coordinates"] = np.bytes_("cartesian")
        for a in range(3):
            f.attrs[f"RootGridX{a + 1}"] = np.array([LO[a], HI[a], 1.0])
        f.attrs["RootGridSize"] = ROOT.astype(np.int32)
        f.attrs["MeshBlockSize"] = MBS.astype(np.int32)
        f.attrs["NumMeshBlocks"] = np.int32(n)
        f.attrs["MaxLevel"] = np.int32(max(l for l, _ in blocks))
        f.attrs["Time"] = np.float64(TIME)
        f.attrs["NumCycles"] = np.int32(3)
        f.attrs["DatasetNames"] = np.array([d for d, _ in DATASETS], dtype="S")
        f.attrs["NumVariables"] = np.array([len(v) for _, v in DATASETS], dtype=np.int32)
        f.attrs["VariableNames"] = np.array(names, dtype="S")
        f["Levels"] = np.array([l for l, _ in blocks], dtype=np.int32)
        f["LogicalLocations"] = np.array([loc for _, loc in blocks], dtype=np.int64)
        geo = [block_geometry(l, loc) for l, loc in blocks]
        for a in range(3):
            f[f"x{a + 1}f"] = np.array([g[0][a] for g in geo], dtype=np.float32)
            f[f"x{a + 1}v"] = np.array([g[1][a] for g in geo], dtype=np.float32)
        values = [block_values(l, loc) for l, loc in blocks]
        for dname, vs in DATASETS:
            data = np.stack([np.stack([v[name] for v in values]) for name in vs])
            f.create_dataset(dname, data=data.astype(np.float32))
    return values


def averaged_levels(blocks, values):
    """Per level, {loc: (leaf?, {name: float64 array})}: leaves as stored, every refined
    block the mean of its 8 children's 2x2x2 cells, computed from the finest level up."""
    max_level = max(l for l, _ in blocks)
    levels = [dict() for _ in range(max_level + 1)]
    for (l, loc), v in zip(blocks, values):
        levels[l][loc] = (True, {k: a.astype(np.float64) for k, a in v.items()})
    for l in range(max_level, 0, -1):
        parents = {}
        for loc in levels[l]:
            parents.setdefault(tuple(c // 2 for c in loc), []).append(loc)
        for ploc, kids in parents.items():
            assert len(kids) == 8, (l, ploc, kids)
            out = {}
            for name in levels[l][kids[0]][1]:
                fine = np.zeros(tuple(2 * MBS[::-1]))
                for kid in kids:
                    off = [kid[a] - 2 * ploc[a] for a in range(3)]
                    sl = tuple(slice(off[a] * MBS[a], (off[a] + 1) * MBS[a]) for a in (2, 1, 0))
                    fine[sl] = levels[l][kid][1][name]
                nz, ny, nx = MBS[::-1]
                out[name] = fine.reshape(nz, 2, ny, 2, nx, 2).mean(axis=(1, 3, 5))
            levels[l - 1][ploc] = (False, out)
    return levels


def expected(blocks, values, levels):
    names = [v for _, vs in DATASETS for v in vs]
    meshblocks = []
    for i, ((l, loc), v) in enumerate(zip(blocks, values)):
        faces, _ = block_geometry(l, loc)
        meshblocks.append({
            "index": i,
            "level": l,
            "logical_location": list(loc),
            "left_edge": [float(np.float32(faces[a][0])) for a in range(3)],
            "right_edge": [float(np.float32(faces[a][-1])) for a in range(3)],
            "fields": {n: stats(v[n]) for n in names},
        })
    patches = []
    for l, lev in enumerate(levels):
        rows = []
        for loc in sorted(lev, key=lambda c: (c[2], c[1], c[0])):
            leaf, v = lev[loc]
            lo = [int(loc[a] * MBS[a]) for a in range(3)]
            rows.append({
                "lo": lo,
                "hi": [lo[a] + int(MBS[a]) for a in range(3)],
                "leaf": leaf,
                "rho_sum": float(v["rho"].sum()),
                "temperature_sum": float(temperature(v["press"], v["rho"]).sum()),
                "rho_first": float(v["rho"].reshape(-1)[0]),
            })
        patches.append(rows)
    return {
        "about": "Athena++ .athdf, uniform Cartesian, 16x8x8 root cells on [-1,1]x[0,1]x[0,1] "
                 "in 4^3 meshblocks; two root blocks refined once, one level-1 block refined "
                 "again: 37 stored meshblocks (leaves only), 3 levels. float32 data.",
        "schema": __doc__.split("keeps the schema of the other fixtures.")[1].strip(),
        "generator": "crates/amray/tests/data/make_athena.py (h5py, after athena_hdf5.cpp and "
                     "yt's athena_pp frontend)",
        "reader_check": "yt 4.4.3",
        "file": NAME,
        "time": TIME,
        "domain_left_edge": LO.tolist(),
        "domain_right_edge": HI.tolist(),
        "root_grid_size": ROOT.tolist(),
        "meshblock_size": MBS.tolist(),
        "fields": names,
        "temperature": {"mu": MU, "m_h": M_H, "k_b": K_B},
        "meshblocks": meshblocks,
        "levels": patches,
    }


def check_with_yt(path, blocks, values):
    """yt reads the file as we mean it; return its projection of rho along z at one pixel
    per finest cell over the whole domain (row 0 at the lowest y)."""
    import yt

    yt.set_log_level(40)
    ds = yt.load(str(path))
    assert ds.index.num_grids == len(blocks), ds.index.num_grids
    assert int(ds.index.max_level) == max(l for l, _ in blocks)
    assert np.allclose(ds.domain_left_edge.d, LO) and np.allclose(ds.domain_right_edge.d, HI)
    assert float(ds.current_time.d) == TIME
    for g, (l, loc), v in zip(ds.index.grids, blocks, values):
        assert g.Level == l, (g.Level, l)
        faces, _ = block_geometry(l, loc)
        assert np.allclose(g.LeftEdge.d, [faces[a][0] for a in range(3)], atol=1e-6)
        got = np.asarray(g["athena_pp", "rho"].d)  # (nx, ny, nz)
        assert np.array_equal(got, v["rho"].astype(np.float64).transpose()), l
    finest = (ROOT * 2 ** max(l for l, _ in blocks))
    nx, ny = int(finest[0]), int(finest[1])
    field = ("athena_pp", "rho")
    proj = ds.proj(field, "z")
    width = ds.domain_width[0]
    height = ds.domain_width[1]
    frb = proj.to_frb(width, (nx, ny), center=ds.domain_center, height=height)
    image = np.asarray(frb[field].d, dtype=np.float64)
    assert image.shape == (ny, nx), image.shape
    # The column integral of the leaves: every finest-level column sums its cells' value x
    # dz, whatever level they are on; yt's total must be the volume integral / dx dy.
    all_data = ds.all_data()
    integral = float((all_data[field] * all_data["index", "cell_volume"]).sum().d)
    pixel_area = (width.d / nx) * (height.d / ny)
    assert abs(image.sum() * pixel_area / integral - 1) < 1e-12, image.sum() * pixel_area / integral
    return image, str(frb[field].units)


def write_atomically(path, text):
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    blocks = leaves()
    path = OUT / NAME
    values = write(path, blocks)
    levels = averaged_levels(blocks, values)
    exp = expected(blocks, values, levels)
    image, units = check_with_yt(path, blocks, values)
    # Averaging conserves the integral: every level's patches hold the same mass as the
    # leaves under them, so a projection of the averaged-down hierarchy is yt's.
    for l in range(len(levels) - 1):
        for loc, (leaf, v) in levels[l].items():
            if not leaf:
                kids = [levels[l + 1][tuple(2 * loc[a] + ((c >> a) & 1) for a in range(3))]
                        for c in range(8)]
                assert abs(v["rho"].sum() * 8 - sum(k[1]["rho"].sum() for k in kids)) < 1e-9
    write_atomically(OUT / "expected.json", json.dumps(exp, indent=1) + "\n")
    proj = {
        "about": "yt 4.4.3: ds.proj(('athena_pp', 'rho'), 'z').to_frb(domain width, "
                 "(nx, ny), center=domain centre, height=domain height), one pixel per "
                 "finest-level cell; row 0 at the lowest y, column 0 at the lowest x.",
        "units": units,
        "shape": list(image.shape),
        "image": image.tolist(),
    }
    write_atomically(OUT / "yt_proj_rho.json", json.dumps(proj) + "\n")
    print(f"wrote {path}, {len(blocks)} meshblocks; yt projection {image.shape}, "
          f"max {image.max():.6g} {units}")


if __name__ == "__main__":
    main()
