//! Broken Enzo outputs for tests: each [`Broken`] kind copies a good fixture from
//! `crates/amray/tests/data/enzo/` into a fresh directory and breaks it in one way, so
//! that a test can check that the reader (or the CLI on top of it) fails with the right
//! error, naming the grid and the file, and never panics.
//!
//! Only `std` is used, so another test crate can include this file with
//! `#[path = "../../amray/tests/common/bad_enzo.rs"] mod bad_enzo;`.
//!
//! | kind | fixture | what is broken | error |
//! | --- | --- | --- | --- |
//! | `MissingCpuFile` | two_level | grid 2's `BaryonFileName` is `DD0000.cpu0007` | `InPatch` > `Io` |
//! | `WrongShape` | two_level | grid 2 is two cells narrower in the hierarchy than its datasets | `InPatch` > `Inconsistent` (lazy) |
//! | `TruncatedRootFile` | two_level | `DD0000.cpu0000` cut to half | `InPatch` > `Truncated` |
//! | `TruncatedLaterFile` | three_level | `DD0003.cpu0001` (grids 3, 5) cut short by 100 bytes | `InPatch` > `Truncated` (lazy) |
//! | `NonNumericValue` | two_level | grid 2's `GridLeftEdge` holds `quarter` | `Parse` at its line |
//! | `DanglingPointer` | three_level | grid 2's `NextGridThisLevel` names grid 9 | `Parse` |
//! | `HugeGrid` | two_level | grid 2's `GridDimension` is 2^30 per axis | `InPatch` > `BoxTooLarge` |
//! | `NoBaryonFields` | two_level | grid 2 has no `NumberOfBaryonFields` line | `Parse` at `Grid = 2` |
//! | `NegativeBaryonFields` | two_level | grid 2's `NumberOfBaryonFields` is -1 | `Parse` at its line |
//! | `ZeroBaryonFields` | two_level | grid 2's `NumberOfBaryonFields` is 0 | `Parse` at its line |
//! | `EmptyBaryonFields` | two_level | grid 2's `NumberOfBaryonFields` has no value | `Parse` at its line |
//! | `MissingPointer` | three_level | grid 2 has no `NextGridNextLevel` pointer | `Parse` at `Grid = 2` |
//! | `EmptyPointer` | three_level | grid 2's `NextGridThisLevel` has no value | `Parse` at its line |
#![allow(dead_code)]

use std::fs;
use std::path::{Path, PathBuf};

/// The ways an Enzo output is broken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Broken {
    /// The hierarchy names a `.cpu` file that does not exist.
    MissingCpuFile,
    /// A grid's datasets do not have the shape the hierarchy gives.
    WrongShape,
    /// The HDF5 file of the root grid is cut to half its length.
    TruncatedRootFile,
    /// An HDF5 file holding only finer grids is cut short.
    TruncatedLaterFile,
    /// A hierarchy value that must be a number is a word.
    NonNumericValue,
    /// A pointer names a grid that has no block.
    DanglingPointer,
    /// A grid's dimension is far too large to allocate.
    HugeGrid,
    /// A grid's block lacks `NumberOfBaryonFields`.
    NoBaryonFields,
    /// A grid's `NumberOfBaryonFields` is negative.
    NegativeBaryonFields,
    /// A grid's `NumberOfBaryonFields` is 0.
    ZeroBaryonFields,
    /// A grid's `NumberOfBaryonFields` line has no value.
    EmptyBaryonFields,
    /// A grid lacks its `NextGridNextLevel` pointer line.
    MissingPointer,
    /// A grid's `NextGridThisLevel` pointer line has no value.
    EmptyPointer,
}

impl Broken {
    /// Every kind.
    pub const ALL: [Broken; 13] = [
        Broken::MissingCpuFile,
        Broken::WrongShape,
        Broken::TruncatedRootFile,
        Broken::TruncatedLaterFile,
        Broken::NonNumericValue,
        Broken::DanglingPointer,
        Broken::HugeGrid,
        Broken::NoBaryonFields,
        Broken::NegativeBaryonFields,
        Broken::ZeroBaryonFields,
        Broken::EmptyBaryonFields,
        Broken::MissingPointer,
        Broken::EmptyPointer,
    ];

    /// The fixture output it starts from, relative to `tests/data/enzo`.
    pub fn fixture(self) -> &'static str {
        match self {
            Broken::TruncatedLaterFile
            | Broken::DanglingPointer
            | Broken::MissingPointer
            | Broken::EmptyPointer => "three_level/DD0003",
            _ => "two_level/DD0000",
        }
    }

    /// The file that is broken (or missing), relative to the output directory.
    pub fn broken_file(self) -> &'static str {
        match self {
            Broken::MissingCpuFile => "DD0000.cpu0007",
            Broken::WrongShape | Broken::TruncatedRootFile => "DD0000.cpu0000",
            Broken::TruncatedLaterFile => "DD0003.cpu0001",
            Broken::NonNumericValue
            | Broken::HugeGrid
            | Broken::NoBaryonFields
            | Broken::NegativeBaryonFields
            | Broken::ZeroBaryonFields
            | Broken::EmptyBaryonFields => "DD0000.hierarchy",
            Broken::DanglingPointer | Broken::MissingPointer | Broken::EmptyPointer => {
                "DD0003.hierarchy"
            }
        }
    }

    /// The grid the error must name.
    pub fn grid(self) -> u64 {
        match self {
            Broken::TruncatedRootFile => 1,
            Broken::TruncatedLaterFile => 3,
            _ => 2,
        }
    }

    /// For a broken hierarchy line: how the line the error must point at starts (the
    /// grid's `Grid = 2` line where a line is missing), searched from grid 2's block on.
    pub fn line_start(self) -> Option<&'static str> {
        match self {
            Broken::NoBaryonFields | Broken::MissingPointer => Some("Grid = 2"),
            Broken::NegativeBaryonFields | Broken::ZeroBaryonFields | Broken::EmptyBaryonFields => {
                Some("NumberOfBaryonFields")
            }
            Broken::EmptyPointer => Some("Pointer: Grid[2]->NextGridThisLevel"),
            _ => None,
        }
    }

    /// True when opening succeeds and the error shows only once field data are read.
    pub fn is_lazy(self) -> bool {
        matches!(self, Broken::WrongShape | Broken::TruncatedLaterFile)
    }

    /// Copy the fixture into `into/<kind>/` and break it; returns the output directory.
    pub fn build(self, enzo_data: &Path, into: &Path) -> PathBuf {
        let src = enzo_data.join(self.fixture());
        let name = src.file_name().unwrap().to_owned();
        let dir = into.join(format!("{self:?}")).join(&name);
        fs::create_dir_all(&dir).unwrap();
        for entry in fs::read_dir(&src).unwrap() {
            let entry = entry.unwrap();
            fs::copy(entry.path(), dir.join(entry.file_name())).unwrap();
        }
        let base = name.to_str().unwrap();
        let hierarchy = dir.join(format!("{base}.hierarchy"));
        match self {
            Broken::MissingCpuFile => edit_grid(&hierarchy, 2, |l| {
                l.replace("DD0000.cpu0000", "DD0000.cpu0007")
            }),
            // 14 active cells in x instead of 16: end index and right edge agree, and the
            // box stays aligned to the coarse cells.
            Broken::WrongShape => edit_grid(&hierarchy, 2, |l| {
                l.replace(
                    "GridEndIndex      = 18 18 18",
                    "GridEndIndex      = 16 18 18",
                )
                .replace(
                    "GridRightEdge     = 0.75 0.75 0.75",
                    "GridRightEdge     = 0.6875 0.75 0.75",
                )
            }),
            Broken::TruncatedRootFile => truncate(&dir.join("DD0000.cpu0000"), |n| n / 2),
            Broken::TruncatedLaterFile => truncate(&dir.join("DD0003.cpu0001"), |n| n - 100),
            Broken::NonNumericValue => edit_grid(&hierarchy, 2, |l| {
                l.replace(
                    "GridLeftEdge      = 0.25 0.25 0.25",
                    "GridLeftEdge      = 0.25 quarter 0.25",
                )
            }),
            Broken::DanglingPointer => edit_grid(&hierarchy, 2, |l| {
                l.replace("NextGridThisLevel = 3", "NextGridThisLevel = 9")
            }),
            Broken::HugeGrid => edit_grid(&hierarchy, 2, |l| {
                l.replace(
                    "GridDimension     = 22 22 22",
                    "GridDimension     = 1073741824 1073741824 1073741824",
                )
            }),
            Broken::NoBaryonFields => rewrite_grid(&hierarchy, 2, |l| {
                (!l.starts_with("NumberOfBaryonFields")).then(|| l.to_string())
            }),
            Broken::NegativeBaryonFields => edit_grid(&hierarchy, 2, |l| {
                l.replace("NumberOfBaryonFields = 1", "NumberOfBaryonFields = -1")
            }),
            Broken::ZeroBaryonFields => edit_grid(&hierarchy, 2, |l| {
                l.replace("NumberOfBaryonFields = 1", "NumberOfBaryonFields = 0")
            }),
            Broken::EmptyBaryonFields => edit_grid(&hierarchy, 2, |l| {
                l.replace("NumberOfBaryonFields = 1", "NumberOfBaryonFields = ")
            }),
            Broken::MissingPointer => rewrite_grid(&hierarchy, 2, |l| {
                (!l.starts_with("Pointer: Grid[2]->NextGridNextLevel")).then(|| l.to_string())
            }),
            Broken::EmptyPointer => edit_grid(&hierarchy, 2, |l| {
                l.replace("NextGridThisLevel = 3", "NextGridThisLevel =")
            }),
        }
        dir
    }
}

/// Apply `f` to the lines of grid `id`'s block (from `Grid = id` to the next blank
/// line), asserting that it changed something.
fn edit_grid(path: &Path, id: u64, f: impl Fn(&str) -> String) {
    rewrite_grid(path, id, |l| Some(f(l)));
}

/// As [`edit_grid`], where `f` returning `None` removes the line.
fn rewrite_grid(path: &Path, id: u64, f: impl Fn(&str) -> Option<String>) {
    let text = fs::read_to_string(path).unwrap();
    let mut out = String::new();
    let mut inside = false;
    let mut changed = false;
    for line in text.lines() {
        if line.trim() == format!("Grid = {id}") {
            inside = true;
        } else if line.trim().is_empty() {
            inside = false;
        }
        let line = if inside || line.contains(&format!("Grid[{id}]")) {
            let new = f(line);
            changed |= new.as_deref() != Some(line);
            new
        } else {
            Some(line.to_string())
        };
        if let Some(line) = line {
            out.push_str(&line);
            out.push('\n');
        }
    }
    assert!(changed, "{}: nothing to edit in grid {id}", path.display());
    fs::write(path, out).unwrap();
}

fn truncate(path: &Path, new_len: impl Fn(u64) -> u64) {
    let len = fs::metadata(path).unwrap().len();
    let f = fs::OpenOptions::new().write(true).open(path).unwrap();
    f.set_len(new_len(len)).unwrap();
}
