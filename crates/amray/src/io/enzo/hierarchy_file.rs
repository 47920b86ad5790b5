//! The `<base>.hierarchy` text file: one block per grid, opened by `Grid = N` and ended
//! by a blank line, giving the grid's index range (with ghost zones), physical edges and
//! data file, and `Pointer: Grid[N]->NextGridThisLevel = M` / `NextGridNextLevel = M`
//! lines that link the grids into Enzo's tree (written after the block, or after the
//! blocks of the grids they lead to). Anything outside a grid block (the boundary and
//! particle summary Enzo appends) is skipped.
//!
//! Every number is checked here: ranks, index ranges inside the grid dimension,
//! dimensions below [`MAX_DIM`], finite edges, `NumberOfBaryonFields` (given, at least
//! 1), pointer targets, and that every grid has both pointers; a value that is not a
//! number, or a key without a value, is a `Parse` error naming the line, the key and
//! the grid (a missing line: the grid's `Grid = N` line).

use std::collections::HashMap;

use super::keyvalue::{Line, Value, parse_line};
use super::params::{MAX_DIM, MAX_LABELS};
use crate::io::text::Fail;

/// One grid block of the hierarchy file, checked.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct GridEntry {
    /// Enzo's grid number (`Grid = N`; the HDF5 group is `/Grid%08d`).
    pub id: u64,
    /// Line of `Grid = N`.
    pub line: usize,
    /// `GridDimension`: cells per axis including ghost zones.
    pub dimension: [i64; 3],
    /// `GridStartIndex`: first active cell, 0-based within `dimension`.
    pub start: [i64; 3],
    /// `GridEndIndex`: last active cell (inclusive).
    pub end: [i64; 3],
    /// `GridLeftEdge` (code length), and its line.
    pub left: [f64; 3],
    /// `GridRightEdge`.
    pub right: [f64; 3],
    /// Line of `GridLeftEdge`, for geometry errors.
    pub edge_line: usize,
    /// `BaryonFileName` and its line.
    pub file: Option<(String, usize)>,
    /// `NumberOfBaryonFields`, at least 1: a grid without fields has nothing to render.
    pub baryon_fields: i64,
}

/// A checked, non-null pointer: the grid it leads to and the line that says so.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Link {
    /// The grid pointed to.
    pub to: u64,
    /// The `Pointer:` line.
    pub line: usize,
}

/// A grid's two pointers: `NextGridThisLevel` (the next sibling, under the same parent)
/// and `NextGridNextLevel` (the first child). `None` where the file says 0 or nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct Links {
    /// The next grid with the same parent.
    pub this_level: Option<Link>,
    /// The first child.
    pub next_level: Option<Link>,
}

impl GridEntry {
    /// Active cells per axis: `end - start + 1`.
    pub fn active(&self) -> [i64; 3] {
        [0, 1, 2].map(|a| self.end[a] - self.start[a] + 1)
    }
}

/// The grids of a hierarchy file in file order, with pointers resolved to ids.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct HierarchyFile {
    /// The grid blocks, in file order (Enzo writes ids 1, 2, 3, ...).
    pub grids: Vec<GridEntry>,
    /// Index in `grids` of each grid id.
    pub index: HashMap<u64, usize>,
    /// Per grid (same order): the next sibling and the first child.
    pub links: Vec<Links>,
}

/// Keys of one block, collected before they are checked.
struct Block<'a> {
    id: u64,
    line: usize,
    keys: HashMap<&'a str, Value<'a>>,
}

impl<'a> Block<'a> {
    fn fail(&self, v: Option<&Value>, what: String) -> Fail {
        Fail {
            line: v.map_or(self.line, |v| v.line),
            what: format!("grid {}: {what}", self.id),
        }
    }

    fn need(&self, key: &str) -> Result<Value<'a>, Fail> {
        self.keys
            .get(key)
            .copied()
            .ok_or_else(|| self.fail(None, format!("no {key} line in the grid's block")))
    }

    /// A failure from a value parser, with the grid named.
    fn named(&self, f: Fail) -> Fail {
        Fail {
            line: f.line,
            what: format!("grid {}: {}", self.id, f.what),
        }
    }

    fn check(self) -> Result<GridEntry, Fail> {
        let rank_v = self.need("GridRank")?;
        let rank = rank_v.int("GridRank").map_err(|f| self.named(f))?;
        if rank != 3 {
            return Err(self.fail(
                Some(&rank_v),
                format!("GridRank is {rank}: only 3-D grids can be read"),
            ));
        }
        let ints = |key: &str| {
            let v = self.need(key)?;
            v.ints3(key).map(|x| (x, v)).map_err(|f| self.named(f))
        };
        let floats = |key: &str| {
            let v = self.need(key)?;
            v.floats3(key).map(|x| (x, v)).map_err(|f| self.named(f))
        };
        let (dimension, dim_v) = ints("GridDimension")?;
        let (start, start_v) = ints("GridStartIndex")?;
        let (end, end_v) = ints("GridEndIndex")?;
        let (left, left_v) = floats("GridLeftEdge")?;
        let (right, right_v) = floats("GridRightEdge")?;
        if dimension.iter().any(|d| !(1..=MAX_DIM).contains(d)) {
            return Err(self.fail(
                Some(&dim_v),
                format!("GridDimension {dimension:?} must be between 1 and {MAX_DIM}"),
            ));
        }
        for a in 0..3 {
            if !(0 <= start[a] && start[a] <= end[a] && end[a] < dimension[a]) {
                let v = if start[a] < 0 { start_v } else { end_v };
                return Err(self.fail(
                    Some(&v),
                    format!(
                        "GridStartIndex {start:?} .. GridEndIndex {end:?} is not a range of \
                         cells inside GridDimension {dimension:?} on axis {a}"
                    ),
                ));
            }
            if !(left[a].is_finite() && right[a].is_finite() && left[a] < right[a]) {
                return Err(self.fail(
                    Some(&right_v),
                    format!(
                        "GridLeftEdge {left:?} .. GridRightEdge {right:?} needs finite \
                         left < right on axis {a}"
                    ),
                ));
            }
        }
        let fields_v = self.need("NumberOfBaryonFields")?;
        let baryon_fields = fields_v
            .int("NumberOfBaryonFields")
            .map_err(|f| self.named(f))?;
        if !(1..=MAX_LABELS as i64).contains(&baryon_fields) {
            return Err(self.fail(
                Some(&fields_v),
                format!(
                    "NumberOfBaryonFields is {baryon_fields}: a grid to read has between 1 \
                     and {MAX_LABELS} fields"
                ),
            ));
        }
        let file = match self.keys.get("BaryonFileName") {
            Some(v) if v.word().is_empty() => {
                return Err(self.fail(Some(v), "BaryonFileName has no value".into()));
            }
            Some(v) => Some((v.word().to_string(), v.line)),
            None => None,
        };
        Ok(GridEntry {
            id: self.id,
            line: self.line,
            dimension,
            start,
            end,
            left,
            right,
            edge_line: left_v.line,
            file,
            baryon_fields,
        })
    }
}

/// Which pointer a `Pointer:` key sets, and of which grid.
fn pointer_key(key: &str) -> Option<(&str, bool)> {
    let rest = key.strip_prefix("Pointer:")?.trim().strip_prefix("Grid[")?;
    let (id, field) = rest.split_once("]->")?;
    match field.trim() {
        "NextGridThisLevel" => Some((id, true)),
        "NextGridNextLevel" => Some((id, false)),
        _ => None,
    }
}

impl HierarchyFile {
    /// Parse the hierarchy file text; `Fail` carries the line.
    pub fn parse(text: &str) -> Result<HierarchyFile, Fail> {
        let mut blocks: Vec<Block> = Vec::new();
        let mut open = false;
        // (grid id text, this-level?, value); resolved once every block is known.
        let mut pointers: Vec<(&str, bool, Value)> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let entry = match parse_line(i + 1, raw) {
                Line::Blank => {
                    open = false;
                    continue;
                }
                Line::Other(_) => continue,
                Line::Entry(e) => e,
            };
            if let Some((id, this)) = pointer_key(entry.key) {
                pointers.push((id, this, entry.value));
            } else if entry.key == "Grid" {
                let id = entry.value.int("Grid")?;
                if id < 1 {
                    return Err(entry
                        .value
                        .fail(format!("Grid = {id}: grid numbers start at 1")));
                }
                blocks.push(Block {
                    id: id as u64,
                    line: entry.value.line,
                    keys: HashMap::new(),
                });
                open = true;
            } else if open
                && let Some(b) = blocks.last_mut()
                && b.keys.insert(entry.key, entry.value).is_some()
            {
                return Err(entry.value.fail(format!(
                    "grid {}: {} is given twice in the grid's block",
                    b.id, entry.key
                )));
            }
        }
        if blocks.is_empty() {
            return Err(Fail {
                line: 1,
                what: "no `Grid = N` block: this is not an Enzo hierarchy file".into(),
            });
        }
        let mut index = HashMap::with_capacity(blocks.len());
        for (i, b) in blocks.iter().enumerate() {
            if index.insert(b.id, i).is_some() {
                return Err(b.fail(None, "a second block with this grid number".into()));
            }
        }
        let grids = blocks
            .into_iter()
            .map(Block::check)
            .collect::<Result<Vec<_>, _>>()?;
        let mut links = vec![Links::default(); grids.len()];
        // Which pointers each grid was given, 0 or not: Enzo writes both for every grid,
        // so a missing one is a damaged file, not a grid without neighbours.
        let mut given = vec![[false; 2]; grids.len()];
        for (id_text, this, v) in pointers {
            let name = if this {
                "NextGridThisLevel"
            } else {
                "NextGridNextLevel"
            };
            let fail = |what: String| v.fail(format!("grid {id_text}: {name}: {what}"));
            let from = id_text
                .parse::<u64>()
                .ok()
                .and_then(|id| index.get(&id).copied())
                .ok_or_else(|| fail("no grid block has this number".into()))?;
            let to = v
                .int(name)
                .map_err(|f| v.fail(format!("grid {id_text}: {}", f.what)))?;
            let target = match to {
                0 => None,
                t if t > 0 && index.contains_key(&(t as u64)) => Some(Link {
                    to: t as u64,
                    line: v.line,
                }),
                t => return Err(fail(format!("points to grid {t}, which has no block"))),
            };
            let seen = &mut given[from][usize::from(!this)];
            if *seen {
                return Err(fail("given twice".into()));
            }
            *seen = true;
            let slot = if this {
                &mut links[from].this_level
            } else {
                &mut links[from].next_level
            };
            *slot = target;
        }
        for (g, seen) in grids.iter().zip(&given) {
            for (name, ok) in ["NextGridThisLevel", "NextGridNextLevel"].iter().zip(seen) {
                if !ok {
                    return Err(Fail {
                        line: g.line,
                        what: format!(
                            "grid {}: no `Pointer: Grid[{}]->{name}` line; Enzo writes both \
                             pointers of every grid",
                            g.id, g.id
                        ),
                    });
                }
            }
        }
        Ok(HierarchyFile {
            grids,
            index,
            links,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(id: u64, left: &str, this: u64, next: u64) -> String {
        format!(
            "Grid = {id}\nTask = 0\nGridRank = 3\nGridDimension = 14 14 14\n\
             GridStartIndex = 3 3 3\nGridEndIndex = 10 10 10\nGridLeftEdge = {left}\n\
             GridRightEdge = 1 1 1\nNumberOfBaryonFields = 1\nBaryonFileName = ./DD0000/DD0000.cpu0000\n\
             Pointer: Grid[{id}]->NextGridThisLevel = {this}\n\
             Pointer: Grid[{id}]->NextGridNextLevel = {next}\n\n"
        )
    }

    #[test]
    fn blocks_and_pointers() {
        let text = block(1, "0 0 0", 0, 2)
            + &block(2, "0.5 0.5 0.5", 0, 0)
            + "BaryonFileName = ./DD0000/DD0000.boundary.hdf\n";
        let h = HierarchyFile::parse(&text).unwrap();
        assert_eq!(h.grids.len(), 2);
        let child = Link { to: 2, line: 12 };
        assert_eq!(h.links[0].next_level, Some(child));
        assert_eq!(h.links[0].this_level, None);
        assert_eq!(h.links[1], Links::default());
        let g = &h.grids[1];
        assert_eq!(g.active(), [8; 3]);
        assert_eq!(g.left, [0.5; 3]);
        assert_eq!(g.file.as_ref().unwrap().0, "./DD0000/DD0000.cpu0000");
    }

    #[test]
    fn refuses_bad_numbers_ranges_and_pointers() {
        let text = block(1, "0 abc 0", 0, 0);
        let e = HierarchyFile::parse(&text).unwrap_err();
        assert_eq!(e.line, 7);
        assert!(
            e.what.contains("grid 1") && e.what.contains("GridLeftEdge"),
            "{}",
            e.what
        );
        let text = block(1, "0 0 0", 0, 7);
        let e = HierarchyFile::parse(&text).unwrap_err();
        assert!(e.what.contains("grid 7"), "{}", e.what);
        let text = block(1, "0 0 0", 0, 0).replace("GridEndIndex = 10", "GridEndIndex = 20");
        assert!(HierarchyFile::parse(&text).is_err());
        let text = block(1, "0 0 0", 0, 0) + &block(1, "0 0 0", 0, 0);
        assert!(HierarchyFile::parse(&text).is_err());
        assert!(HierarchyFile::parse("junk\n").is_err());
    }
}
