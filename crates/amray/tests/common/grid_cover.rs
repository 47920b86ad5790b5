//! What the reader tests of every format ask of a hierarchy's layout: which patch each
//! grid of an `expected.json` is (grids listed level by level in file order), and which
//! cells of a patch no finer patch covers.

use amray::{Hierarchy, IBox};
use serde_json::Value;

/// The patch index of each expected grid: a level's grids in the order listed.
pub fn patch_indices(grids: &[Value]) -> Vec<(usize, usize)> {
    let mut count = Vec::<usize>::new();
    grids
        .iter()
        .map(|g| {
            let l = g["level"].as_u64().unwrap() as usize;
            if count.len() <= l {
                count.resize(l + 1, 0);
            }
            count[l] += 1;
            (l, count[l] - 1)
        })
        .collect()
}

/// Which cells of patch `p` on level `l` (x fastest) no patch of level `l + 1` covers.
pub fn uncovered(h: &Hierarchy, l: usize, p: usize) -> Vec<bool> {
    let bx = h.levels()[l].patches()[p].bx;
    let fine: Vec<IBox> = match (h.levels().get(l + 1), h.levels()[l].ratio_to_next()) {
        (Some(next), Some(r)) => next.patches().iter().map(|q| q.bx.coarsen(r)).collect(),
        _ => Vec::new(),
    };
    let mut out = Vec::new();
    for k in bx.lo[2]..bx.hi[2] {
        for j in bx.lo[1]..bx.hi[1] {
            for i in bx.lo[0]..bx.hi[0] {
                let c = IBox::new([i, j, k], [i + 1, j + 1, k + 1]);
                out.push(!fine.iter().any(|f| f.intersects(&c)));
            }
        }
    }
    out
}
