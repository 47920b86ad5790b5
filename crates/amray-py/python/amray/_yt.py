"""yt datasets in amray: ``from_yt`` walks a grid-based yt index into a ``Hierarchy``
(the field arrays are held as yt made them, not copied, unless amray cannot read their
dtype), and ``projection`` renders yt's ``ds.proj`` image from it.

Lengths are yt's code lengths and field values yt's (in the field's units), so amray's
line integral is in field units times code length; ``projection`` scales it as yt's own
``ds.proj`` computes its numbers: the field times the path length in the dataset's
length unit (cm for cgs), multiplied by unyt (which folds cm into code lengths where the
field's units have them).
"""

import numpy as np

from . import _amray


def _field_names(ds, fields):
    """yt's field keys for ``fields`` and the names amray gives them (yt's short name,
    with the field type in front where two would collide)."""
    if fields is None:
        fields = list(ds.field_list)
    if isinstance(fields, (str, tuple)):
        fields = [fields]
    keys = []
    for f in fields:
        try:
            keys.append(ds._get_field_info(f).name)
        except Exception as e:  # yt raises its own YTFieldNotFound
            raise ValueError(f"from_yt: {ds} has no field {f!r}: {e}") from None
    short = [k[1] if isinstance(k, tuple) else str(k) for k in keys]
    names = [
        f"{k[0]}_{s}" if isinstance(k, tuple) and short.count(s) > 1 else s
        for k, s in zip(keys, short)
    ]
    return keys, names


def _readable(array):
    """``array`` as a float32 or float64 array in native byte order: the same array where
    it already is one (no copy), else converted."""
    a = np.asarray(array)
    if a.dtype in (np.float32, np.float64) and a.dtype.isnative:
        return a
    if a.dtype.kind == "f" and a.dtype.itemsize in (4, 8):
        return a.astype(a.dtype.newbyteorder("="))
    return a.astype(np.float64)


def _subtract(box, cut):
    """The boxes covering ``box`` less ``cut`` (each a ``(lo, hi)`` pair of lists)."""
    lo, hi = list(box[0]), list(box[1])
    clo = [max(a, b) for a, b in zip(lo, cut[0])]
    chi = [min(a, b) for a, b in zip(hi, cut[1])]
    if any(a >= b for a, b in zip(clo, chi)):
        return [box]
    out = []
    for d in range(3):
        if lo[d] < clo[d]:
            h2 = hi[:]
            h2[d] = clo[d]
            out.append((lo[:], h2))
            lo[d] = clo[d]
        if chi[d] < hi[d]:
            l2 = lo[:]
            l2[d] = chi[d]
            out.append((l2, hi[:]))
            hi[d] = chi[d]
    return out


def _average_down(fine, piece, ratio):
    """The arrays of ``fine`` (a patch) averaged onto ``piece``, a box of the next
    coarser level inside ``fine``'s coarsened box."""
    (_, flo, _, arrays), (plo, phi) = fine, piece
    n = [b - a for a, b in zip(plo, phi)]
    off = [a * r - f for a, r, f in zip(plo, ratio, flo)]
    out = []
    for a in arrays:
        sub = a[off[0]:off[0] + n[0] * ratio[0], off[1]:off[1] + n[1] * ratio[1],
                off[2]:off[2] + n[2] * ratio[2]]
        m = sub.reshape(n[0], ratio[0], n[1], ratio[1], n[2], ratio[2])
        out.append(m.mean(axis=(1, 3, 5), dtype=np.float64).astype(a.dtype))
    return out


def _cover_coarse_levels(patches, ratios):
    """Add, where a level's grids do not cover the region of a finer grid (yt's
    Athena++ index holds the leaf meshblocks only), patches averaged down from the finer
    grid, finest level first, so that every level covers the next as amray's hierarchy
    requires (as amray's own Athena++ reader does). Grids that already nest are left as
    they are; a fine grid not aligned to the ratio is left for the library to refuse."""
    nlevels = len(ratios) + 1
    for level in range(nlevels - 1, 0, -1):
        r = ratios[level - 1]
        coarse = [(p[1], p[2]) for p in patches if p[0] == level - 1]
        clo = np.array([b[0] for b in coarse], dtype=np.int64).reshape(-1, 3)
        chi = np.array([b[1] for b in coarse], dtype=np.int64).reshape(-1, 3)
        added = []
        for fine in [p for p in patches if p[0] == level]:
            _, lo, hi, _ = fine
            if any(a % q or b % q for a, b, q in zip(lo, hi, r)):
                continue
            box = ([a // q for a, q in zip(lo, r)], [b // q for b, q in zip(hi, r)])
            near = np.all((clo < box[1]) & (chi > box[0]), axis=1) if len(clo) else []
            pieces = [box]
            for k in np.flatnonzero(near):
                pieces = [q for p in pieces for q in _subtract(p, coarse[k])]
            for p in added:
                pieces = [q for piece in pieces for q in _subtract(piece, (p[1], p[2]))]
            for piece in pieces:
                added.append((level - 1, piece[0], piece[1], _average_down(fine, piece, r)))
        patches.extend(added)
    return patches


def from_yt(ds, fields=None):
    """A ``Hierarchy`` of the grids of yt dataset ``ds`` (any grid-based index: Enzo,
    AMReX, Chombo, FLASH, Athena++, ``yt.load_amr_grids``) with ``fields`` (yt field
    names or keys; default ``ds.field_list``). Each grid becomes a patch at its level
    with its index box in that level's cells; its field arrays are read through yt.
    Where a level does not cover a finer grid (Athena++ stores only the leaves), the
    coarse patches are made by averaging the finer grid down."""
    return _from_yt(ds, fields)[0]


def _from_yt(ds, fields):
    """``from_yt``, and the units of each field's values (yt's, of ``g[field]``)."""
    index = getattr(ds, "index", None)
    grids = getattr(index, "grids", None)
    if grids is None or len(grids) == 0:
        raise TypeError(f"from_yt: {ds} has no grid index (ds.index.grids); "
                        "amray reads grid-based AMR datasets")
    keys, names = _field_names(ds, fields)
    dle = np.asarray(ds.domain_left_edge.to("code_length").d, dtype=np.float64)
    dre = np.asarray(ds.domain_right_edge.to("code_length").d, dtype=np.float64)
    dims = [int(n) for n in ds.domain_dimensions]
    nlevels = int(max(g.Level for g in grids)) + 1
    dds = [None] * nlevels
    for g in grids:
        if dds[g.Level] is None:
            dds[g.Level] = np.asarray(g.dds.to("code_length").d, dtype=np.float64)
    if any(d is None for d in dds):
        missing = [l for l, d in enumerate(dds) if d is None]
        raise ValueError(f"from_yt: {ds} has no grids on levels {missing}")
    ratios = [[int(round(r)) for r in dds[l] / dds[l + 1]] for l in range(nlevels - 1)]
    patches = []
    units = [None] * len(keys)
    for g in grids:
        lo = [int(i) for i in g.get_global_startindex()]
        hi = [a + int(n) for a, n in zip(lo, g.ActiveDimensions)]
        values = [g[k] for k in keys]
        units = [str(v.units) for v in values]
        arrays = [_readable(v.d) for v in values]
        patches.append((int(g.Level), lo, hi, arrays))
    patches = _cover_coarse_levels(patches, ratios)
    time = float(ds.current_time.to("code_time").d) if ds.current_time is not None else 0.0
    h = _amray.from_grids(f"yt:{ds}", list(dle), list(dre), dims, ratios, names,
                          patches, time)
    return h, units


def projection(data, field, axis):
    """The line integral of ``field`` along ``axis`` ("x", "y", "z" or 0, 1, 2) over the
    whole domain, on one pixel per finest-level cell, as a float64 array laid out as
    yt's ``ds.proj(field, axis).to_frb(...)`` buffer over the domain: image axes as yt's,
    row 0 at the lowest coordinate. ``data``: an ``amray.Hierarchy`` (values in its
    units) or a yt dataset (read with ``from_yt``; values in yt's units, as ``ds.proj``)."""
    axis = "xyz"[axis] if isinstance(axis, int) and 0 <= axis < 3 else axis
    if not isinstance(axis, str):
        raise TypeError(f"projection: axis must be 'x', 'y', 'z' or 0, 1, 2, got {axis!r}")
    if isinstance(data, _amray.Hierarchy):
        if not isinstance(field, str):
            raise TypeError(f"projection: an amray.Hierarchy's field is a name, got {field!r}")
        return _amray.projection(data, field, axis)
    h, units = _from_yt(data, [field])
    image = _amray.projection(h, h.fields[0], axis)
    # yt multiplies the field by the path length in its unit system's length (cm) with
    # unyt, which folds a length unit of the field's (code units) into the number.
    dl = data.quan(1.0, "code_length").to(data.unit_system["length"])
    return image * float((data.quan(1.0, units[0]) * dl).d)
