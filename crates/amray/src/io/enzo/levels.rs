//! Enzo's grid tree turned into amray's levels. The levels are rebuilt from the
//! pointers, not from the order of the blocks: level 0 is the first grid and its
//! `NextGridThisLevel` chain; the children of a grid are the chain that starts at its
//! `NextGridNextLevel`, one level finer. Every grid must be reached exactly once.
//!
//! Index boxes come from the physical edges: level `l`'s spacing is `dx_0` divided by
//! the refinement ratios so far, each ratio being the ratio of spacings measured on the
//! level's first grid (Enzo's `RefineBy`, usually 2, is not trusted blindly). A grid's
//! edges must sit on its level's cell boundaries and span exactly its active cells.

use std::path::Path;

use super::hierarchy_file::{GridEntry, HierarchyFile, Link};
use super::params::Parameters;
use crate::{Error, IBox, Result};

/// A ratio or edge off its integer by less than this (in cells, or relative for
/// ratios) is printing precision; more is an inconsistent file.
const TOLERANCE: f64 = 1e-3;
/// No level's index space may be wider than this, so that box arithmetic cannot overflow.
const MAX_INDEX: f64 = (1u64 << 62) as f64;

/// The grids sorted into levels, with their boxes.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Layout {
    /// Per level, indices into [`HierarchyFile::grids`], in grid-number order.
    pub levels: Vec<Vec<usize>>,
    /// Per level, the boxes of those grids (same order).
    pub boxes: Vec<Vec<IBox>>,
    /// Refinement ratio from each level to the next.
    pub ratios: Vec<[i64; 3]>,
}

/// Rebuild the levels of `h` and the grids' index boxes.
pub(super) fn layout(h: &HierarchyFile, p: &Parameters, path: &Path) -> Result<Layout> {
    let levels = tree_levels(h, path)?;
    let dx0: [f64; 3] = [0, 1, 2].map(|a| (p.right[a] - p.left[a]) / p.top_dims[a] as f64);
    if dx0.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err(Error::format(
            path,
            format!(
                "DomainLeftEdge {:?} .. DomainRightEdge {:?} of the parameter file is not a box",
                p.left, p.right
            ),
        ));
    }
    let mut dx = dx0;
    let mut cells = p.top_dims.map(|n| n as f64);
    let mut ratios = Vec::new();
    let mut boxes = Vec::with_capacity(levels.len());
    for (l, grids) in levels.iter().enumerate() {
        if l > 0 {
            let r = ratio(&h.grids[grids[0]], dx, l, path)?;
            for a in 0..3 {
                dx[a] /= r[a] as f64;
                cells[a] *= r[a] as f64;
            }
            if cells.iter().any(|&c| c > MAX_INDEX) {
                return Err(Error::format(
                    path,
                    format!("level {l} would be more than 2^62 cells wide: too many levels"),
                ));
            }
            ratios.push(r);
        }
        let level_boxes = grids
            .iter()
            .map(|&g| grid_box(&h.grids[g], p, dx, l, path))
            .collect::<Result<Vec<_>>>()?;
        boxes.push(level_boxes);
    }
    Ok(Layout {
        levels,
        boxes,
        ratios,
    })
}

/// Level of every grid from the pointers; grids of a level in grid-number order.
fn tree_levels(h: &HierarchyFile, path: &Path) -> Result<Vec<Vec<usize>>> {
    let mut seen = vec![false; h.grids.len()];
    let mut levels: Vec<Vec<usize>> = Vec::new();
    let root = Link {
        to: h.grids[0].id,
        line: h.grids[0].line,
    };
    let mut current = chain(h, Some(root), &mut seen, path)?;
    while !current.is_empty() {
        let mut next = Vec::new();
        for &g in &current {
            next.extend(chain(h, h.links[g].next_level, &mut seen, path)?);
        }
        current.sort_by_key(|&g| h.grids[g].id);
        levels.push(std::mem::replace(&mut current, next));
    }
    if let Some(g) = seen.iter().position(|s| !s) {
        let e = &h.grids[g];
        return Err(Error::format(
            path,
            format!(
                "grid {} (line {}) is not linked into the grid tree: no NextGridThisLevel or \
                 NextGridNextLevel pointer leads to it from grid {}",
                e.id, e.line, h.grids[0].id
            ),
        ));
    }
    Ok(levels)
}

/// The grids of the `NextGridThisLevel` chain starting at `head`.
fn chain(
    h: &HierarchyFile,
    head: Option<Link>,
    seen: &mut [bool],
    path: &Path,
) -> Result<Vec<usize>> {
    let mut out = Vec::new();
    let mut link = head;
    while let Some(Link { to, line }) = link {
        // Pointer targets were checked against the blocks when the file was parsed.
        let g = h.index[&to];
        if std::mem::replace(&mut seen[g], true) {
            return Err(Error::format(
                path,
                format!(
                    "line {line}: the pointer leads to grid {to} a second time; the grids must \
                     form a tree"
                ),
            ));
        }
        out.push(g);
        link = h.links[g].this_level;
    }
    Ok(out)
}

/// Refinement ratio into level `l` measured on its first grid, whose coarser spacing is `dx`.
fn ratio(g: &GridEntry, dx: [f64; 3], l: usize, path: &Path) -> Result<[i64; 3]> {
    let n = g.active();
    let mut r = [0; 3];
    for a in 0..3 {
        let fine = (g.right[a] - g.left[a]) / n[a] as f64;
        let q = dx[a] / fine;
        let rounded = q.round();
        if !(1.0..=64.0).contains(&rounded) || (q - rounded).abs() > TOLERANCE * rounded {
            return Err(Error::format(
                path,
                format!(
                    "grid {} (line {}) on level {l} has spacing {fine:e} on axis {a}, {q} times \
                     finer than level {}: the refinement ratio must be an integer from 1 to 64",
                    g.id,
                    g.edge_line,
                    l - 1
                ),
            ));
        }
        r[a] = rounded as i64;
    }
    Ok(r)
}

/// The index box of grid `g` on level `l` (spacing `dx`), checked against its edges.
fn grid_box(g: &GridEntry, p: &Parameters, dx: [f64; 3], l: usize, path: &Path) -> Result<IBox> {
    let n = g.active();
    let mut lo = [0; 3];
    for a in 0..3 {
        let at = |x: f64| (x - p.left[a]) / dx[a];
        let (l_idx, r_idx) = (at(g.left[a]), at(g.right[a]));
        let on_cells = l_idx.abs() <= MAX_INDEX
            && (l_idx - l_idx.round()).abs() <= TOLERANCE
            && (r_idx - l_idx - n[a] as f64).abs() <= TOLERANCE;
        if !on_cells {
            return Err(Error::format(
                path,
                format!(
                    "grid {} (line {}): GridLeftEdge {:?} .. GridRightEdge {:?} on axis {a} \
                     spans cells {l_idx} .. {r_idx} of level {l} (dx = {:e}), which is not \
                     the {} active cells of GridStartIndex .. GridEndIndex on cell boundaries",
                    g.id, g.edge_line, g.left, g.right, dx[a], n[a]
                ),
            ));
        }
        lo[a] = l_idx.round() as i64;
    }
    Ok(IBox::new(lo, [0, 1, 2].map(|a| lo[a] + n[a])))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(id: u64, left: f64, right: f64, this: u64, next: u64) -> String {
        format!(
            "Grid = {id}\nGridRank = 3\nGridDimension = 14 14 14\n\
             GridStartIndex = 3 3 3\nGridEndIndex = 10 10 10\nGridLeftEdge = {left} {left} {left}\n\
             GridRightEdge = {right} {right} {right}\nNumberOfBaryonFields = 1\n\
             BaryonFileName = a.cpu0000\n\
             Pointer: Grid[{id}]->NextGridThisLevel = {this}\n\
             Pointer: Grid[{id}]->NextGridNextLevel = {next}\n\n"
        )
    }

    fn params() -> Parameters {
        let text = "InitialTime = 0\nTopGridDimensions = 8 8 8\nDomainLeftEdge = 0 0 0\n\
                    DomainRightEdge = 1 1 1\n";
        Parameters::parse(text).unwrap()
    }

    #[test]
    fn levels_follow_the_pointers() {
        // Grid 2 and 3 are siblings under 1; 4 is a child of 3, written before 3's
        // NextGridNextLevel pointer would suggest.
        let text = block(1, 0.0, 1.0, 0, 2)
            + &block(2, 0.0, 0.5, 3, 0)
            + &block(3, 0.5, 1.0, 0, 4)
            + &block(4, 0.5, 0.75, 0, 0);
        let h = HierarchyFile::parse(&text).unwrap();
        let lay = layout(&h, &params(), Path::new("x.hierarchy")).unwrap();
        assert_eq!(lay.levels, [vec![0], vec![1, 2], vec![3]]);
        assert_eq!(lay.ratios, [[2; 3], [2; 3]]);
        assert_eq!(lay.boxes[1][1], IBox::new([8; 3], [16; 3]));
        assert_eq!(lay.boxes[2][0], IBox::new([16; 3], [24; 3]));
    }

    #[test]
    fn cycles_orphans_and_off_grid_edges_are_refused() {
        let h =
            HierarchyFile::parse(&(block(1, 0.0, 1.0, 0, 2) + &block(2, 0.0, 0.5, 2, 0))).unwrap();
        let e = layout(&h, &params(), Path::new("x"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("second time"), "{e}");
        let h =
            HierarchyFile::parse(&(block(1, 0.0, 1.0, 0, 0) + &block(2, 0.0, 0.5, 0, 0))).unwrap();
        let e = layout(&h, &params(), Path::new("x"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("grid 2") && e.contains("not linked"), "{e}");
        let h = HierarchyFile::parse(&(block(1, 0.0, 1.0, 0, 2) + &block(2, 0.01, 0.51, 0, 0)))
            .unwrap();
        let e = layout(&h, &params(), Path::new("x"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("grid 2") && e.contains("cell boundaries"), "{e}");
        let h =
            HierarchyFile::parse(&(block(1, 0.0, 1.0, 0, 2) + &block(2, 0.0, 0.4, 0, 0))).unwrap();
        let e = layout(&h, &params(), Path::new("x"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("refinement ratio"), "{e}");
    }
}
