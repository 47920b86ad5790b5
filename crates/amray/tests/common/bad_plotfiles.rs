//! Broken plotfiles for tests: each [`Broken`] kind copies a good fixture from
//! `crates/amray/tests/data/` and breaks it in one way, so that a test can check the
//! reader (or the CLI on top of it) fails with the right error and never panics.
//!
//! Only `std` is used, so another test crate can include this file with
//! `#[path = "../../amray/tests/common/bad_plotfiles.rs"] mod bad_plotfiles;` and pass
//! the fixture directory to [`Broken::build`].
//!
//! | kind | fixture | what is broken | error (lazy: on field read) |
//! | --- | --- | --- | --- |
//! | `TruncatedFab` | two_level_f64 | `Level_1/Cell_D_00000` cut to half | `Truncated` (lazy) |
//! | `WrongBoxCount` | three_level | `Level_1/Cell_H` lists 1 box, Header 2 grids | `Inconsistent` |
//! | `NonNumericHeader` | two_level_f64 | `Header` line 13 holds `zero` | `Parse` at line 13 |
//! | `MissingLevelDir` | two_level_f64 | `Level_1/` removed | `Io` (not found) |
//! | `HugeBox` | two_level_f64 | a `Cell_H` box of 2^40 cells | `BoxTooLarge` |
//! | `FabBoxMismatch` | two_level_f64 | the FAB header box differs from `Cell_H` | `Inconsistent` (lazy) |
//! | `TwoBytePerReal` | three_level | a FAB says 2 bytes per real | `Format` (lazy) |
//! | `WeirdByteOrder` | three_level | a FAB's byte order is `(2 1 4 3)` | `Format` (lazy) |
//! | `NanTime` | two_level_f64 | the `Header`'s time (line 6) is `nan` | `Parse` at line 6 |
#![allow(dead_code)]

use std::fs;
use std::path::{Path, PathBuf};

/// The ways a plotfile is broken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Broken {
    /// A FAB data file is shorter than its FAB.
    TruncatedFab,
    /// `Cell_H` has a different number of boxes than the Header's grid count.
    WrongBoxCount,
    /// A number in the Header is not a number.
    NonNumericHeader,
    /// A `Level_N` directory the Header names is missing.
    MissingLevelDir,
    /// A patch box of 2^40 cells.
    HugeBox,
    /// A FAB header's box disagrees with the box in `Cell_H`.
    FabBoxMismatch,
    /// A FAB's real descriptor says 2 bytes per real.
    TwoBytePerReal,
    /// A FAB's byte order is neither big- nor little-endian.
    WeirdByteOrder,
    /// The Header's time is NaN.
    NanTime,
}

impl Broken {
    /// Every kind.
    pub const ALL: [Broken; 9] = [
        Broken::TruncatedFab,
        Broken::WrongBoxCount,
        Broken::NonNumericHeader,
        Broken::MissingLevelDir,
        Broken::HugeBox,
        Broken::FabBoxMismatch,
        Broken::TwoBytePerReal,
        Broken::WeirdByteOrder,
        Broken::NanTime,
    ];

    /// The fixture it starts from.
    pub fn fixture(self) -> &'static str {
        match self {
            Broken::WrongBoxCount | Broken::TwoBytePerReal | Broken::WeirdByteOrder => {
                "three_level_mixed_f32_be"
            }
            _ => "two_level_f64",
        }
    }

    /// The file that is broken (or missing), relative to the plotfile.
    pub fn broken_file(self) -> &'static str {
        match self {
            Broken::TruncatedFab | Broken::FabBoxMismatch => "Level_1/Cell_D_00000",
            Broken::WrongBoxCount | Broken::HugeBox | Broken::MissingLevelDir => "Level_1/Cell_H",
            Broken::NonNumericHeader | Broken::NanTime => "Header",
            Broken::TwoBytePerReal | Broken::WeirdByteOrder => "Level_2/Cell_D_00001",
        }
    }

    /// True when the error shows only once field data are read.
    pub fn is_lazy(self) -> bool {
        matches!(
            self,
            Broken::TruncatedFab
                | Broken::FabBoxMismatch
                | Broken::TwoBytePerReal
                | Broken::WeirdByteOrder
        )
    }

    /// Copy the fixture from `fixtures` into `dest/<kind>`, break it, return its path.
    pub fn build(self, fixtures: &Path, dest: &Path) -> PathBuf {
        let dir = dest.join(format!("{self:?}"));
        copy_dir(&fixtures.join(self.fixture()), &dir);
        let file = dir.join(self.broken_file());
        match self {
            Broken::TruncatedFab => {
                let bytes = fs::read(&file).unwrap();
                fs::write(&file, &bytes[..bytes.len() / 2]).unwrap();
            }
            Broken::WrongBoxCount => {
                // A Cell_H that is consistent in itself: one box, one FAB, one min/max
                // row each; only the Header's grid count (2) disagrees.
                let mut text = fs::read_to_string(&file).unwrap();
                for (from, to) in [
                    ("(2 0\n", "(1 0\n"),
                    ("((10,12,16) (13,19,27) (0,0,0))\n", ""),
                    (")\n2\n", ")\n1\n"),
                    ("FabOnDisk: Cell_D_00001 0\n", ""),
                    ("2,2\n", "1,2\n"),
                    ("1.50119135033913409e+00,1.32250000000000000e+04,\n", ""),
                    ("2,2\n", "1,2\n"),
                    ("7.53833916187170985e+01,1.69750000000000000e+04,\n", ""),
                ] {
                    assert!(text.contains(from), "{from:?} not in {}", file.display());
                    text = text.replacen(from, to, 1);
                }
                fs::write(&file, text).unwrap();
            }
            Broken::NonNumericHeader => {
                replace(&file, b"0.0625 0.0625 0.0625", b"0.0625 zero 0.0625");
            }
            Broken::MissingLevelDir => fs::remove_dir_all(dir.join("Level_1")).unwrap(),
            Broken::HugeBox => replace(
                &file,
                b"((8,8,8) (23,23,23) (0,0,0))",
                b"((0,0,0) (1048575,1048575,0) (0,0,0))",
            ),
            // Same length, so the data after the header stay where they were.
            Broken::FabBoxMismatch => replace(
                &file,
                b"((8,8,8) (23,23,23) (0,0,0))",
                b"((8,8,8) (23,23,22) (0,0,0))",
            ),
            Broken::TwoBytePerReal => replace(&file, b"((4, (32 8 23", b"((2, (32 8 23"),
            Broken::WeirdByteOrder => replace(&file, b"(4, (1 2 3 4))", b"(4, (2 1 4 3))"),
            Broken::NanTime => replace(&file, b"\n3\n0.5\n", b"\n3\nnan\n"),
        }
        dir
    }
}

/// Copy the directory tree at `from` to `to`.
pub fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for entry in fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// Replace the first `from` in the file with `to`.
fn replace(file: &Path, from: &[u8], to: &[u8]) {
    let bytes = fs::read(file).unwrap();
    let at = bytes
        .windows(from.len())
        .position(|w| w == from)
        .unwrap_or_else(|| panic!("{} does not contain {:?}", file.display(), from));
    let mut out = bytes[..at].to_vec();
    out.extend_from_slice(to);
    out.extend_from_slice(&bytes[at + from.len()..]);
    fs::write(file, out).unwrap();
}
