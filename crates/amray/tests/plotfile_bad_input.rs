//! The plotfile reader on broken input: every corruption in
//! [`common/bad_plotfiles.rs`](common/bad_plotfiles.rs) must give its own typed error
//! that names the broken file and the problem — never a panic, never a huge allocation.

mod common;

use std::path::{Path, PathBuf};

use amray::Error;
use amray::io::plotfile;
use common::bad_plotfiles::Broken;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// Build `kind`, read it (and all its fields when the error is lazy), and check that
/// the error is the expected variant and that its message names the broken file and
/// holds every one of `words`.
fn check(kind: Broken, variant: fn(&Error) -> bool, words: &[&str]) -> Error {
    let tmp = tempfile::tempdir().unwrap();
    let dir = kind.build(&fixtures(), tmp.path());
    let result = plotfile::read(&dir);
    let e = if kind.is_lazy() {
        let h = result.unwrap_or_else(|e| panic!("{kind:?}: read should be lazy, got {e}"));
        h.validate_data().unwrap_err()
    } else {
        result.unwrap_err()
    };
    let msg = e.to_string();
    assert!(variant(&e), "{kind:?}: unexpected variant: {e:?}");
    for w in std::iter::once(&kind.broken_file()).chain(words) {
        assert!(msg.contains(w), "{kind:?}: message lacks {w:?}: {msg}");
    }
    e
}

#[test]
fn truncated_fab() {
    let e = check(
        Broken::TruncatedFab,
        |e| matches!(e, Error::Truncated { .. }),
        &["truncated", "needs 65536 bytes"],
    );
    if let Error::Truncated {
        offset,
        needed,
        len,
        ..
    } = e
    {
        assert!(len < offset + needed);
    }
}

#[test]
fn wrong_box_count_in_cell_h() {
    check(
        Broken::WrongBoxCount,
        |e| matches!(e, Error::Inconsistent { .. }),
        &["1 boxes", "2 grids", "Header"],
    );
}

#[test]
fn non_numeric_header_field() {
    check(
        Broken::NonNumericHeader,
        |e| matches!(e, Error::Parse { line: 13, .. }),
        &["\"zero\"", "cell size"],
    );
}

#[test]
fn missing_level_directory() {
    check(
        Broken::MissingLevelDir,
        |e| matches!(e, Error::Io { cause, .. } if cause.kind() == std::io::ErrorKind::NotFound),
        &["missing", "level 1", "Level_1/Cell"],
    );
}

#[test]
fn box_of_2_pow_40_cells() {
    check(
        Broken::HugeBox,
        |e| matches!(e, Error::BoxTooLarge { level: 1, patch: 0, cells, .. } if *cells == (1u64 << 40).to_string()),
        &["too many cells"],
    );
}

#[test]
fn fab_box_disagrees_with_cell_h() {
    check(
        Broken::FabBoxMismatch,
        |e| matches!(e, Error::Inconsistent { .. }),
        &["(23,23,22)", "Cell_H"],
    );
}

#[test]
fn two_bytes_per_real() {
    check(
        Broken::TwoBytePerReal,
        |e| matches!(e, Error::Format { .. }),
        &["2 bytes per real"],
    );
}

#[test]
fn weird_byte_order() {
    check(
        Broken::WeirdByteOrder,
        |e| matches!(e, Error::Format { .. }),
        &["byte order [2, 1, 4, 3]"],
    );
}

#[test]
fn a_time_of_nan() {
    check(
        Broken::NanTime,
        |e| matches!(e, Error::Parse { line: 6, .. }),
        &["the time is NaN", "finite"],
    );
}

#[test]
fn every_kind_gives_a_different_error() {
    let mut seen = Vec::new();
    for kind in Broken::ALL {
        let msg = check(kind, |_| true, &[]).to_string();
        // The temp directory differs per kind; compare what follows the file name.
        let tail = msg.rsplit(kind.broken_file()).next().unwrap().to_string();
        assert!(!seen.contains(&tail), "{kind:?} repeats {tail}");
        seen.push(tail);
    }
}
