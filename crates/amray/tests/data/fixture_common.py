"""What the fixture scripts of amray's HDF5 readers share (make_chombo.py,
make_flash.py): yt's z projection of a field at one pixel per finest cell, its summary
for expected.json, and writing expected.json."""

import json
import os

import numpy as np

ABOUT = (
    "yt's ds.proj(field, 'z').to_frb over the whole domain at one pixel per finest "
    "cell: image[row][col] with col along x and row along y, row 0 at the lowest y "
    "(yt's FRB order); values in code_length * field units"
)


def projection(ds, field, refine):
    """yt's z projection of `field` over the domain, `refine` pixels per level-0 cell."""
    nx = int(ds.domain_dimensions[0]) * refine
    ny = int(ds.domain_dimensions[1]) * refine
    le, re = ds.domain_left_edge.d, ds.domain_right_edge.d
    frb = ds.proj(field, "z").to_frb(
        (re[0] - le[0], "code_length"),
        (nx, ny),
        center=ds.domain_center,
        height=(re[1] - le[1], "code_length"),
    )
    img = np.asarray(frb[field].d)
    assert img.shape == (ny, nx), img.shape
    return img


def projection_json(img, field, whole):
    """The summary of yt's image: sum and max, and either the whole image or the sums
    of its rows and columns and 48 pixels picked at random (seeded)."""
    ny, nx = img.shape
    doc = {
        "field": field,
        "axis": "z",
        "about": ABOUT,
        "shape": [ny, nx],
        "sum": float(img.sum()),
        "max": float(img.max()),
    }
    if whole:
        doc["image"] = [[float(v) for v in row] for row in img]
    else:
        rng = np.random.default_rng(19)
        picks = [(int(rng.integers(nx)), int(rng.integers(ny))) for _ in range(48)]
        doc["row_sums"] = [float(s) for s in img.sum(axis=1)]
        doc["col_sums"] = [float(s) for s in img.sum(axis=0)]
        doc["samples"] = [[x, y, float(img[y, x])] for x, y in picks]
    return doc


def write_expected(out, doc, path):
    """Write `doc` as `out`/expected.json and say what was written."""
    with open(os.path.join(out, "expected.json"), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    print(f"wrote {path} and expected.json; yt agrees")
