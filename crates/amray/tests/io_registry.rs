//! The reader registry: every fixture is recognised by exactly one registered reader,
//! and `detect` / `open_dataset` are what that reader says; a path that is no dataset
//! gets a message listing every registered format. Errors print each cause once, even
//! when a reporter walks their source chain as `anyhow`'s `{:#}` does.

#[path = "common/bad_enzo.rs"]
mod bad_enzo;
mod common;

use std::path::{Path, PathBuf};

use amray::Error;
use amray::io::{self, Format, READERS};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// Every way the fixtures can be named: plotfile directories, and each Enzo output as
/// its directory, its parameter file and its hierarchy file; with the format and the
/// canonical path expected.
fn fixtures() -> Vec<(PathBuf, Format, PathBuf)> {
    let mut out = Vec::new();
    for name in ["two_level_f64", "three_level_mixed_f32_be"] {
        let dir = data().join(name);
        out.push((dir.clone(), Format::Plotfile, dir));
    }
    for output in [
        "two_level/DD0000",
        "three_level/DD0003",
        "no_temperature/DD0000",
        "series/DD0001",
    ] {
        let dir = data().join("enzo").join(output);
        let param = dir.join(dir.file_name().unwrap());
        let hierarchy = param.with_extension("hierarchy");
        for p in [dir, param.clone(), hierarchy] {
            out.push((p, Format::Enzo, param.clone()));
        }
    }
    out
}

#[test]
fn the_registry_is_what_detect_and_open_use() {
    assert_eq!(READERS.len(), Format::ALL.len());
    for (reader, format) in READERS.iter().zip(Format::ALL) {
        assert_eq!(reader.name(), format.name());
        assert_eq!(format.reader().name(), reader.name());
    }
    for (path, format, canonical) in fixtures() {
        let claims: Vec<&str> = READERS
            .iter()
            .filter(|r| r.detect(&path).is_some())
            .map(|r| r.name())
            .collect();
        assert_eq!(claims, [format.name()], "{}", path.display());
        let found = io::detect_dataset(&path).unwrap();
        assert_eq!(found.format, format, "{}", path.display());
        assert_eq!(found.path, canonical, "{}", path.display());
        assert_eq!(format.reader().detect(&path), Some(canonical.clone()));
        let ds = io::open_dataset(&path).unwrap();
        let direct = format.reader().open(&canonical).unwrap();
        assert_eq!(ds.format, Some(format));
        assert_eq!(ds.hierarchy.num_patches(), direct.hierarchy.num_patches());
        assert_eq!(ds.hierarchy.fields(), direct.hierarchy.fields());
        assert_eq!(ds.time(), direct.hierarchy.time());
        assert_eq!(ds.notes, direct.notes);
    }
}

#[test]
fn a_path_that_is_no_dataset_lists_every_format() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("notes.txt"), "hello").unwrap();
    for path in [tmp.path().to_path_buf(), tmp.path().join("notes.txt")] {
        let e = io::detect(&path).unwrap_err();
        assert!(matches!(e, Error::Format { .. }), "{e:?}");
        let msg = e.to_string();
        for r in READERS {
            assert!(msg.contains(r.name()) && msg.contains(r.expects()), "{msg}");
        }
    }
    let gone = tmp.path().join("gone");
    let e = io::open_dataset(&gone).unwrap_err();
    assert!(
        matches!(&e, Error::Io { path, cause } if path == &gone && cause.kind() == std::io::ErrorKind::NotFound),
        "{e:?}"
    );
}

/// No error both prints its cause and returns it as its source.
fn assert_cause_once(e: &Error) {
    let mut outer: &dyn std::error::Error = e;
    while let Some(inner) = outer.source() {
        let (o, i) = (outer.to_string(), inner.to_string());
        assert!(!o.contains(&i), "{o:?} prints its source {i:?} too");
        outer = inner;
    }
}

#[test]
fn messages_print_each_cause_once() {
    let tmp = tempfile::tempdir().unwrap();
    assert_cause_once(&io::open(&tmp.path().join("gone")).unwrap_err());
    for kind in bad_enzo::Broken::ALL {
        let dir = kind.build(&data().join("enzo"), tmp.path());
        let e = match io::open(&dir) {
            Ok(h) => h.validate_data().unwrap_err(),
            Err(e) => e,
        };
        assert_cause_once(&e);
    }
    for kind in common::bad_plotfiles::Broken::ALL {
        let dir = kind.build(&data(), &tmp.path().join("plotfiles"));
        let e = match io::open(&dir) {
            Ok(h) => h.validate_data().unwrap_err(),
            Err(e) => e,
        };
        assert_cause_once(&e);
    }
}
