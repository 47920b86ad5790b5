//! `amray info` on Enzo outputs: the format is named and a derived Temperature is noted;
//! on every broken output of the library's Enzo bad-input corpus
//! (`crates/amray/tests/common/bad_enzo.rs`), a non-zero exit with a message naming the
//! grid and the broken file, and no panic.

#[path = "../../amray/tests/common/bad_enzo.rs"]
mod bad_enzo;

use std::path::{Path, PathBuf};
use std::process::Output;

use bad_enzo::Broken;

fn enzo_data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../amray/tests/data/enzo")
}

fn info(path: &Path) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_amray"))
        .arg("info")
        .arg(path)
        .output()
        .expect("the amray binary runs")
}

#[test]
fn info_names_the_format_and_the_derived_field() {
    let out = info(&enzo_data().join("no_temperature/DD0000"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("format: Enzo (packed HDF5)"), "{stdout}");
    assert!(stdout.contains("note: Temperature derived"), "{stdout}");
    assert!(stdout.contains("Temperature "), "{stdout}");
    let out = info(&enzo_data().join("three_level/DD0003/DD0003"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(stdout.contains("format: Enzo (packed HDF5)"), "{stdout}");
    assert!(!stdout.contains("note:"), "{stdout}");
}

#[test]
fn info_fails_cleanly_on_every_broken_enzo_output() {
    let tmp = tempfile::tempdir().unwrap();
    for kind in Broken::ALL {
        let dir = kind.build(&enzo_data(), tmp.path());
        let out = info(&dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{kind:?}: info succeeded");
        assert!(!stderr.contains("panicked"), "{kind:?}: {stderr}");
        assert!(stderr.contains(kind.broken_file()), "{kind:?}: {stderr}");
        assert!(
            stderr.contains(&format!("grid {}", kind.grid())),
            "{kind:?}: {stderr}"
        );
    }
}

#[test]
fn render_reads_enzo_and_names_the_format() {
    let tmp = tempfile::tempdir().unwrap();
    let image = tmp.path().join("t.png");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_amray"))
        .arg("render")
        .arg(enzo_data().join("no_temperature/DD0000/DD0000"))
        .args([
            "--field",
            "Temperature",
            "--view",
            "z",
            "--width",
            "32",
            "-o",
        ])
        .arg(&image)
        .output()
        .expect("the amray binary runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("format: Enzo (packed HDF5)"), "{stdout}");
    assert!(stdout.contains("note: Temperature derived"), "{stdout}");
    assert!(image.is_file());
}
