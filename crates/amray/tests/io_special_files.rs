//! Files that are not regular files where a reader expects one: a FIFO (which would
//! block the reader forever once opened) or a device, in the place of each file a
//! reader opens — plotfile `Header`, `Cell_H` and FAB file; Enzo parameter file,
//! `.hierarchy` and `.cpuNNNN` file. Each must be refused from its metadata, unopened,
//! with a `NotRegularFile` error naming the file, and never reported as missing.
#![cfg(unix)]

mod common;

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use amray::Error;
use common::bad_plotfiles::copy_dir;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// What takes the place of the file.
#[derive(Clone, Copy, Debug)]
enum Special {
    Fifo,
    /// A symbolic link to `/dev/null`, a character device.
    DevNull,
}

impl Special {
    fn kind(self) -> &'static str {
        match self {
            Special::Fifo => "FIFO",
            Special::DevNull => "character device",
        }
    }

    fn put(self, at: &Path) {
        std::fs::remove_file(at).unwrap();
        match self {
            Special::Fifo => {
                let ok = std::process::Command::new("mkfifo")
                    .arg(at)
                    .status()
                    .unwrap();
                assert!(ok.success(), "mkfifo {}", at.display());
            }
            Special::DevNull => std::os::unix::fs::symlink("/dev/null", at).unwrap(),
        }
    }
}

/// Copy `fixture` (under tests/data) into a temporary directory, replace `file` (relative
/// to it) by `special`, open the copy at `open` (relative to it) and read every field;
/// the error, which must come within a minute (a reader that opened a FIFO would
/// wait for a writer for ever).
fn open_with(fixture: &str, file: &str, open: &str, special: Special) -> (Error, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("copy");
    copy_dir(&data().join(fixture), &root);
    let broken = root.join(file);
    special.put(&broken);
    let path = root.join(open);
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let result = amray::io::open(&path).and_then(|h| h.validate_data().map(|_| ()));
        let _ = tx.send(result);
    });
    let result = rx
        .recv_timeout(Duration::from_secs(60))
        .unwrap_or_else(|_| panic!("{fixture}: {file} as {special:?}: the reader hangs"));
    let e = result.expect_err("a special file is refused");
    // Keep the directory until the reader is done with it.
    drop(tmp);
    (e, broken)
}

fn check(fixture: &str, file: &str, open: &str, special: Special) {
    let (e, broken) = open_with(fixture, file, open, special);
    let inner = match &e {
        Error::InPatch { cause, .. } => &**cause,
        other => other,
    };
    assert!(
        matches!(inner, Error::NotRegularFile { path, kind } if path == &broken && *kind == special.kind()),
        "{file} as {special:?}: {e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("not a regular file") && !msg.contains("missing"),
        "{msg}"
    );
}

#[test]
fn plotfile_header_cell_h_and_fab_files() {
    for special in [Special::Fifo, Special::DevNull] {
        let plotfile = "two_level_f64";
        for file in ["Header", "Level_1/Cell_H", "Level_1/Cell_D_00000"] {
            check(plotfile, file, "", special);
        }
    }
}

#[test]
fn enzo_parameter_hierarchy_and_data_files() {
    for special in [Special::Fifo, Special::DevNull] {
        for file in ["DD0000", "DD0000.hierarchy", "DD0000.cpu0000"] {
            // Through the directory, as a user names an output: detection must still
            // find it, so that reading can say what is wrong.
            check("enzo/two_level/DD0000", file, "", special);
        }
        check(
            "enzo/two_level/DD0000",
            "DD0000.cpu0000",
            "DD0000.hierarchy",
            special,
        );
    }
}
