//! The FLASH reader on broken files, each made in the test from the fixture: a
//! truncated file, a variable of the wrong shape, a missing table, per-block tables
//! whose block counts disagree, and a block off its level's grid. Each must be its own
//! typed error naming the file and the problem, never a panic; an unchanged copy must
//! still read (so the copying itself is not what breaks them).

#[path = "common/hdf5_rewrite.rs"]
mod hdf5_rewrite;

use std::path::{Path, PathBuf};

use amray::Error;
use amray::io::flash;
use hdf5_rewrite::{Edit, check_cases, check_truncated, check_unchanged};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/flash/three_level/sedov_hdf5_plt_cnt_0002")
}

#[test]
fn an_unchanged_copy_reads() {
    let dir = tempfile::tempdir().unwrap();
    check_unchanged(
        &fixture(),
        &dir.path().join("same_hdf5_plt_cnt_0002"),
        open_and_read,
    );
}

#[test]
fn a_truncated_file_is_truncated() {
    let dir = tempfile::tempdir().unwrap();
    check_truncated(
        &fixture(),
        &dir.path().join("cut_hdf5_chk_0001"),
        open_and_read,
    );
}

/// Open and read every field of every block; the first error.
fn open_and_read(path: &Path) -> Result<(), Error> {
    flash::read(path)?.hierarchy.validate_data()
}

#[test]
fn each_corruption_says_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(&str, Edit, &[&str])> = vec![
        (
            "narrow_dens",
            Box::new(|mut o| {
                if o.path == "dens" {
                    o.shape[3] = 2;
                    o.raw.truncate(o.raw.len() / 2);
                }
                Some(o)
            }),
            &["/dens", "[18, 4, 4, 2]", "[18, 4, 4, 4]"],
        ),
        (
            "no_bounding_box",
            Box::new(|o| (o.path != "bounding box").then_some(o)),
            &["no dataset /bounding box", "refine level"],
        ),
        (
            "no_real_scalars",
            Box::new(|o| (o.path != "real scalars").then_some(o)),
            &["no dataset /real scalars"],
        ),
        (
            "short_node_type",
            Box::new(|mut o| {
                if o.path == "node type" {
                    o.shape = vec![17];
                    o.raw.truncate(17 * 4);
                }
                Some(o)
            }),
            &["/node type holds 17 blocks", "/refine level lists 18"],
        ),
        (
            "short_refine_level",
            Box::new(|mut o| {
                if o.path == "refine level" {
                    o.shape = vec![17];
                    o.raw.truncate(17 * 4);
                }
                Some(o)
            }),
            &["globalnumblocks is 18", "lists 17 blocks"],
        ),
        (
            "off_grid",
            // Block 3's lower x edge moved by a tenth of a cell.
            Box::new(|mut o| {
                if o.path == "bounding box" {
                    let at = 2 * 48;
                    let x = f64::from_le_bytes(o.raw[at..at + 8].try_into().unwrap());
                    o.raw[at..at + 8].copy_from_slice(&(x + 0.00625).to_le_bytes());
                }
                Some(o)
            }),
            &["/bounding box of block 3", "level 3"],
        ),
    ];
    check_cases(
        &fixture(),
        |n| dir.path().join(format!("{n}_hdf5_plt_cnt_0002")),
        open_and_read,
        cases,
    );
}
