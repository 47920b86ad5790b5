//! A level cap for progressive rendering (issue 16; docs/design.md §7.2): a hierarchy
//! with fine patches removed, so that their regions are drawn from the coarser level
//! beneath them, which every reader's data hold under each fine patch.
//!
//! Two rules pick what goes: a `max_level` (every level above it), and an error
//! tolerance on [`PatchErrors`]: a patch at level `l ≥ 1` whose `e_p` — the largest
//! change of the transfer function's mapped value `t` at any sample in its region (its
//! own and its descendants') when level `l − 1` draws that region — is *below* the
//! tolerance goes (so tolerance 0 removes nothing). A removed patch takes every finer
//! patch overlapping its region with it (proper nesting), and the result is made by
//! [`Hierarchy::new`], so it passes every structural check. Its field source is the
//! original one behind an index map: nothing is copied, and every renderer draws the
//! pruned hierarchy unchanged.

mod error;
mod mapping;
mod source;

use std::sync::Arc;

pub use error::PatchErrors;
pub use mapping::Mapping;

use crate::hierarchy::{BoxIndex, HierarchyDesc};
use crate::{Hierarchy, IBox, Result};
use source::IndexedSource;

/// Which patches a level cap removes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Cap<'a> {
    /// Remove every level above this one.
    pub max_level: Option<usize>,
    /// Remove every patch whose error is below `tolerance` (with the errors measured).
    pub tolerance: Option<(&'a PatchErrors, f64)>,
}

/// `h` with the levels above `max_level` removed (`h` itself, cloned, when it has no
/// level above it).
pub fn cap_levels(h: &Hierarchy, max_level: usize) -> Result<Hierarchy> {
    prune(
        h,
        Cap {
            max_level: Some(max_level),
            tolerance: None,
        },
    )
}

/// `h` as the scene's `render.max_level` caps it (`None`: `h` unchanged).
pub fn for_max_level(h: &Hierarchy, max_level: Option<u32>) -> Result<Hierarchy> {
    match max_level {
        Some(m) => cap_levels(h, m as usize),
        None => Ok(h.clone()),
    }
}

/// `h` without the patches `cap` removes, and without every patch overlapping a
/// removed one's region at the next finer level (recursively), checked by
/// [`Hierarchy::new`].
pub fn prune(h: &Hierarchy, cap: Cap) -> Result<Hierarchy> {
    let levels = h.levels();
    let mut kept: Vec<Vec<usize>> = vec![(0..levels[0].patches().len()).collect()];
    for l in 1..levels.len() {
        if cap.max_level.is_some_and(|m| l > m) {
            break;
        }
        let ratio = levels[l - 1]
            .ratio_to_next()
            .expect("a finer level follows");
        let coarse: Vec<IBox> = levels[l - 1].patches().iter().map(|p| p.bx).collect();
        let mut parent_kept = vec![false; coarse.len()];
        for &p in &kept[l - 1] {
            parent_kept[p] = true;
        }
        let index = BoxIndex::new(&coarse);
        let here: Vec<usize> = (0..levels[l].patches().len())
            .filter(|&p| {
                let bx = levels[l].patches()[p].bx;
                let accurate = cap.tolerance.is_some_and(|(e, tol)| e.errors[l][p] < tol);
                let under = bx.coarsen(ratio);
                let nested = index
                    .candidates(&under)
                    .into_iter()
                    .filter(|&c| coarse[c].intersects(&under))
                    .all(|c| parent_kept[c]);
                !accurate && nested
            })
            .collect();
        if here.is_empty() {
            break;
        }
        kept.push(here);
    }
    if kept.len() == levels.len()
        && kept
            .iter()
            .zip(levels)
            .all(|(k, l)| k.len() == l.patches().len())
    {
        return Ok(h.clone());
    }
    let desc = HierarchyDesc {
        origin: h.origin().to_string(),
        geometry: *h.geometry(),
        ratios: levels[..kept.len() - 1]
            .iter()
            .map(|l| l.ratio_to_next().expect("a finer level follows"))
            .collect(),
        patches: kept
            .iter()
            .enumerate()
            .map(|(l, ps)| ps.iter().map(|&p| levels[l].patches()[p].bx).collect())
            .collect(),
        fields: h.fields().to_vec(),
        centering: h.centering(),
        time: h.time(),
    };
    let source = IndexedSource {
        original: h.clone(),
        index: kept,
    };
    Hierarchy::new(desc, Arc::new(source))
}
