//! Ghost zones cut away: readers whose files store each patch with a layer of ghost
//! cells around it (AMReX FABs with `nghost > 0`, Enzo with `WriteGhostZones`, and the
//! Chombo, FLASH and Athena++ layouts that store guard cells) read the stored box and
//! keep the cells of the valid box, before the raw bytes are decoded.

use crate::IBox;

/// The bytes of the cells of `inner` out of `raw`, the values of `outer` (x fastest,
/// `bytes` each); `None` unless `inner` lies inside `outer` and `raw` holds all of it.
pub(in crate::io) fn cut(raw: &[u8], outer: &IBox, inner: &IBox, bytes: usize) -> Option<Vec<u8>> {
    let whole = outer.num_cells()?.checked_mul(bytes as u64)?;
    if !outer.contains_box(inner) || raw.len() as u64 != whole {
        return None;
    }
    let [nx, ny, _] = outer.size().map(|v| v as usize);
    let [ix, _, _] = inner.size().map(|v| v as usize);
    let row = ix * bytes;
    let mut out = Vec::with_capacity(inner.num_cells().unwrap_or(0) as usize * bytes);
    for k in inner.lo[2]..inner.hi[2] {
        for j in inner.lo[1]..inner.hi[1] {
            let i0 = (inner.lo[0] - outer.lo[0]) as usize;
            let j0 = (j - outer.lo[1]) as usize;
            let k0 = (k - outer.lo[2]) as usize;
            let start = (i0 + nx * (j0 + ny * k0)) * bytes;
            out.extend_from_slice(&raw[start..start + row]);
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cut_keeps_the_inner_cells_in_order() {
        let outer = IBox::new([0; 3], [4, 3, 3]);
        let inner = IBox::new([1; 3], [3, 2, 2]);
        let raw: Vec<u8> = (0..36).collect();
        assert_eq!(cut(&raw, &outer, &inner, 1).unwrap(), [17, 18]);
        let wide: Vec<u8> = (0..36u16).flat_map(|v| v.to_le_bytes()).collect();
        assert_eq!(cut(&wide, &outer, &inner, 2).unwrap(), [17, 0, 18, 0]);
        assert_eq!(cut(&raw[1..], &outer, &inner, 1), None);
        assert_eq!(cut(&raw, &inner, &outer, 1), None);
    }
}
