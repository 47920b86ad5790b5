//! The block tree of an `.athdf` file made into amray levels. The file stores the leaves
//! of Athena++'s block tree only, each by its level and logical location (its position,
//! in blocks, on its level); every refined block above them is rebuilt here as a patch
//! whose values are averaged down from its children (see [`Node`]). Each level's patches
//! are its leaves and its refined blocks, ordered by location (z, then y, then x).
//!
//! Checks, each a `Format` error naming the file and the meshblock: a level within
//! `MaxLevel`, a location inside its level's domain, face coordinates (`x1f`...) where
//! the level and location put the block, no two blocks in one place, no block inside
//! another, and every refined block refined whole (all its children stored).

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use super::header::Header;
use crate::{Error, IBox, Result};

/// What one patch of the hierarchy is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Node {
    /// A stored meshblock: its index in the file's block order.
    Leaf(usize),
    /// A refined block, not stored: the mean of its children, which are patches of the
    /// next level, with each child's offset (0 or 1 per axis) inside it.
    Refined(Vec<(usize, [i64; 3])>),
}

/// The hierarchy's patches, per level, and what each is.
#[derive(Clone, Debug)]
pub(super) struct Layout {
    /// Per level, the boxes of its patches in the level's cell indices.
    pub boxes: Vec<Vec<IBox>>,
    /// Per level, per patch, what it is.
    pub nodes: Vec<Vec<Node>>,
}

/// Build the levels from the blocks' `levels` and `locations`, checking each block's
/// faces (`faces[a]` holds `x{a+1}f`, `block[a] + 1` values per block).
pub(super) fn layout(
    h: &Header,
    path: &Path,
    levels: &[f64],
    locations: &[f64],
    faces: &[Vec<f64>; 3],
) -> Result<Layout> {
    let n_levels = 1 + levels.iter().fold(0.0f64, |m, &l| m.max(l)).max(0.0) as usize;
    // Keyed by (z, y, x) so that a level's patches come out in that order.
    let mut tree: Vec<BTreeMap<[i64; 3], Option<usize>>> = vec![BTreeMap::new(); n_levels];
    for b in 0..h.blocks {
        let bad = |what: String| Error::format(path, format!("meshblock {b}: {what}"));
        let level = super::values::whole(levels[b], 0..=h.max_level as i64).ok_or_else(|| {
            bad(format!(
                "Levels gives {}, outside 0..={} (MaxLevel)",
                levels[b], h.max_level
            ))
        })? as usize;
        let n = h.level_blocks(level);
        let mut loc = [0i64; 3];
        for a in 0..3 {
            let v = locations[3 * b + a];
            loc[a] = super::values::whole(v, 0..=n[a] - 1).ok_or_else(|| {
                bad(format!(
                    "LogicalLocations gives {v} on axis {}, outside the {} blocks of level \
                     {level}",
                    a + 1,
                    n[a]
                ))
            })?;
        }
        check_faces(h, b, level, loc, faces).map_err(bad)?;
        let key = [loc[2], loc[1], loc[0]];
        if let Some(Some(other)) = tree[level].insert(key, Some(b)) {
            return Err(bad(format!(
                "it is at level {level} location {loc:?}, as meshblock {other} is"
            )));
        }
    }
    // Every refined block above a leaf, up to the root.
    for level in (1..n_levels).rev() {
        let keys: Vec<[i64; 3]> = tree[level].keys().copied().collect();
        for key in keys {
            let parent = [0, 1, 2].map(|a| key[a] / h.ratio[2 - a]);
            if let Some(Some(b)) = tree[level - 1].insert(parent, None) {
                return Err(Error::format(
                    path,
                    format!(
                        "meshblock {b} (level {}) is stored, but level {level} has a block \
                         inside it: the file must hold leaves only",
                        level - 1
                    ),
                ));
            }
        }
    }
    // A patch's index on its level is its rank in the level's (z, y, x) order.
    let index: Vec<HashMap<[i64; 3], usize>> = tree
        .iter()
        .map(|t| t.keys().enumerate().map(|(i, k)| (*k, i)).collect())
        .collect();
    let mut boxes = Vec::with_capacity(n_levels);
    let mut nodes = Vec::with_capacity(n_levels);
    for (level, blocks) in tree.iter().enumerate() {
        let mut lb = Vec::with_capacity(blocks.len());
        let mut ln = Vec::with_capacity(blocks.len());
        for (key, leaf) in blocks {
            let loc = [key[2], key[1], key[0]];
            let lo = [0, 1, 2].map(|a| loc[a] * h.block[a]);
            lb.push(IBox::new(lo, [0, 1, 2].map(|a| lo[a] + h.block[a])));
            ln.push(match leaf {
                Some(b) => Node::Leaf(*b),
                None => Node::Refined(children(h, path, &index[level + 1], level, loc)?),
            });
        }
        boxes.push(lb);
        nodes.push(ln);
    }
    Ok(Layout { boxes, nodes })
}

/// The children of the refined block at `loc` of `level`: their patch indices in the
/// next level (`next`) and offsets. All must be there.
fn children(
    h: &Header,
    path: &Path,
    next: &HashMap<[i64; 3], usize>,
    level: usize,
    loc: [i64; 3],
) -> Result<Vec<(usize, [i64; 3])>> {
    let r = h.ratio;
    let mut out = Vec::with_capacity((r[0] * r[1] * r[2]) as usize);
    for k in 0..r[2] {
        for j in 0..r[1] {
            for i in 0..r[0] {
                let child = [loc[0] * r[0] + i, loc[1] * r[1] + j, loc[2] * r[2] + k];
                let key = [child[2], child[1], child[0]];
                let Some(&index) = next.get(&key) else {
                    return Err(Error::format(
                        path,
                        format!(
                            "the level-{level} block at location {loc:?} is refined, but its \
                             child at level {} location {child:?} is not stored: a refined \
                             block must be refined whole",
                            level + 1
                        ),
                    ));
                };
                out.push((index, [i, j, k]));
            }
        }
    }
    Ok(out)
}

/// That block `b`'s faces are where `level` and `loc` put it, to a tenth of a cell (the
/// faces are stored in float32 by default).
fn check_faces(
    h: &Header,
    b: usize,
    level: usize,
    loc: [i64; 3],
    faces: &[Vec<f64>; 3],
) -> std::result::Result<(), String> {
    let cells = h.level_cells(level);
    for a in 0..3 {
        let n = h.block[a] as usize;
        let dx = (h.hi[a] - h.lo[a]) / cells[a] as f64;
        let x0 = h.lo[a] + (loc[a] * h.block[a]) as f64 * dx;
        let row = &faces[a][b * (n + 1)..(b + 1) * (n + 1)];
        for (i, &x) in row.iter().enumerate() {
            let want = x0 + i as f64 * dx;
            if (x - want).abs() > 0.1 * dx || !x.is_finite() {
                return Err(format!(
                    "x{}f[{i}] is {x}, but level {level} location {loc:?} puts that face at \
                     {want} (a uniform mesh)",
                    a + 1
                ));
            }
        }
    }
    Ok(())
}
