//! The Chombo reader on broken files, each made in the test from the fixture: a
//! truncated file, a missing attribute, boxes and offsets that disagree, a data array
//! too short for its boxes, a missing component name, and a file that is not Chombo's.
//! Each must be its own typed error naming the file and the problem, never a panic; an
//! unchanged copy must still read (so the copying itself is not what breaks them).

#[path = "common/hdf5_rewrite.rs"]
mod hdf5_rewrite;

use std::path::{Path, PathBuf};

use amray::Error;
use amray::io::chombo;
use hdf5_rewrite::{Edit, check_cases, check_truncated, check_unchanged};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/chombo/three_level/plot.0010.3d.hdf5")
}

#[test]
fn an_unchanged_copy_reads() {
    let dir = tempfile::tempdir().unwrap();
    check_unchanged(&fixture(), &dir.path().join("same.3d.hdf5"), open_and_read);
}

#[test]
fn a_truncated_file_is_truncated() {
    let dir = tempfile::tempdir().unwrap();
    check_truncated(&fixture(), &dir.path().join("cut.3d.hdf5"), open_and_read);
}

/// Open and read every field of every box; the first error.
fn open_and_read(path: &Path) -> Result<(), Error> {
    chombo::read(path)?.hierarchy.validate_data()
}

#[test]
fn each_corruption_says_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        (
            "no_dx",
            Box::new(|o| (o.path != "level_1@dx").then_some(o)),
            &["/level_1", "no attribute \"dx\"", "ref_ratio"],
        ),
        (
            "one_box_fewer",
            // Level 1's last box dropped: its offsets now list one box too many.
            Box::new(|mut o| {
                if o.path == "level_1/boxes" {
                    o.shape = vec![1];
                    o.raw.truncate(24);
                }
                Some(o)
            }),
            &["data:offsets=0", "shape [3]", "lists 1 boxes"],
        ),
        (
            "short_data",
            Box::new(|mut o| {
                if o.path == "level_2/data:datatype=0" {
                    o.shape[0] -= 1;
                    o.raw.truncate(o.raw.len() - 8);
                }
                Some(o)
            }),
            &["/level_2/data:offsets=0", "box 0", "need"],
        ),
        (
            "no_component_name",
            Box::new(|o| (o.path != "@component_1").then_some(o)),
            &["num_components is 2", "component_1"],
        ),
        (
            "not_chombo",
            Box::new(|o| (!o.path.starts_with("Chombo_global")).then_some(o)),
            &["Chombo_global", "not a Chombo file"],
        ),
        (
            "bad_ghost",
            Box::new(|mut o| {
                if o.path == "level_0/data_attributes@outputGhost" {
                    o.raw[..4].copy_from_slice(&2i32.to_le_bytes());
                }
                Some(o)
            }),
            &["/level_0/data:offsets=0", "ghost [2, 1, 1]"],
        ),
    ];
    check_cases(
        &fixture(),
        |n| dir.path().join(format!("{n}.3d.hdf5")),
        open_and_read,
        cases,
    );
}
