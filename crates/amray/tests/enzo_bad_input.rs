//! The Enzo reader on broken outputs: each corruption of `common/bad_enzo.rs` (made in
//! a temporary copy of a fixture) and a few written with `hdf5-writer` (a dataset of the
//! wrong shape, integer data, a missing dataset) must give its own typed error naming
//! the grid and the file — never a panic, never an allocation sized by the file. The
//! same writer also checks what must work: ghost zones cut away, float64 data.

#[path = "common/bad_enzo.rs"]
mod bad_enzo;

use std::path::{Path, PathBuf};

use amray::io::enzo;
use amray::{Error, FieldArray, Hierarchy};
use bad_enzo::Broken;
use hdf5_writer::{DatasetBuilder, Hdf5Builder, WriteOptions};

fn enzo_data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/enzo")
}

/// Open and read every field of every grid; the first error.
fn open_and_read(dir: &Path) -> Result<Hierarchy, Error> {
    let h = enzo::read(dir)?;
    h.validate_data()?;
    Ok(h)
}

#[test]
fn every_corruption_is_its_own_typed_error_naming_grid_and_file() {
    let tmp = tempfile::tempdir().unwrap();
    for kind in Broken::ALL {
        let dir = kind.build(&enzo_data(), tmp.path());
        let opened = enzo::read(&dir);
        assert_eq!(
            opened.is_ok(),
            kind.is_lazy(),
            "{kind:?}: {:?}",
            opened.err()
        );
        let e = match opened {
            Ok(h) => h.validate_data().unwrap_err(),
            Err(e) => e,
        };
        let msg = e.to_string();
        assert!(msg.contains(kind.broken_file()), "{kind:?}: {msg}");
        assert!(
            msg.contains(&format!("grid {}", kind.grid())),
            "{kind:?}: {msg}"
        );
        let inner = match &e {
            Error::InPatch { name, cause, .. } => {
                assert_eq!(*name, format!("Enzo grid {}", kind.grid()), "{kind:?}");
                &**cause
            }
            other => other,
        };
        let ok = match kind {
            Broken::MissingCpuFile => matches!(inner, Error::Io { path, cause }
                if path.ends_with("DD0000.cpu0007") && cause.kind() == std::io::ErrorKind::NotFound),
            Broken::WrongShape => matches!(inner, Error::Inconsistent { path, other, .. }
                if path.ends_with("DD0000.cpu0000") && other.ends_with("DD0000.hierarchy")),
            Broken::TruncatedRootFile => matches!(inner, Error::Truncated { path, len, needed, .. }
                if path.ends_with("DD0000.cpu0000") && len < needed),
            Broken::TruncatedLaterFile => matches!(inner, Error::Truncated { path, .. }
                if path.ends_with("DD0003.cpu0001")),
            Broken::NonNumericValue => matches!(inner, Error::Parse { line: 30, what, .. }
                if what.contains("GridLeftEdge") && what.contains("\"quarter\"")),
            Broken::DanglingPointer => matches!(inner, Error::Parse { what, .. }
                if what.contains("grid 9")),
            Broken::HugeGrid => matches!(inner, Error::BoxTooLarge { .. }),
            Broken::NoBaryonFields
            | Broken::NegativeBaryonFields
            | Broken::ZeroBaryonFields
            | Broken::EmptyBaryonFields => matches!(inner, Error::Parse { line, what, .. }
                if *line == expected_line(&dir, kind) && what.contains("NumberOfBaryonFields")),
            Broken::MissingPointer => matches!(inner, Error::Parse { line, what, .. }
                if *line == expected_line(&dir, kind) && what.contains("NextGridNextLevel")),
            Broken::EmptyPointer => matches!(inner, Error::Parse { line, what, .. }
                if *line == expected_line(&dir, kind) && what.contains("NextGridThisLevel")),
        };
        assert!(ok, "{kind:?}: unexpected error {inner:?}");
        println!("{kind:?}: {msg}");
    }
}

/// The 1-based line of the broken hierarchy of `kind` (built in `dir`) that the error
/// must name: the first that starts as [`Broken::line_start`] says, from grid 2 on.
fn expected_line(dir: &Path, kind: Broken) -> usize {
    let text = std::fs::read_to_string(dir.join(kind.broken_file())).unwrap();
    let start = kind.line_start().unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let grid = lines.iter().position(|l| l.trim() == "Grid = 2").unwrap();
    grid + 1
        + lines[grid..]
            .iter()
            .position(|l| l.starts_with(start))
            .unwrap()
}

/// `InitialTime = nan` (as C's printf writes NaN) is refused at its line.
#[test]
fn a_time_of_nan_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_two_level(tmp.path(), "nan_time");
    let param = dir.join("DD0000");
    let text = std::fs::read_to_string(&param).unwrap();
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with("InitialTime"))
        .unwrap();
    let broken = text.replace("InitialTime         = 0\n", "InitialTime         = nan\n");
    assert_ne!(broken, text);
    std::fs::write(&param, broken).unwrap();
    let e = enzo::read(&dir).unwrap_err();
    assert!(
        matches!(&e, Error::Parse { path, line: l, what }
            if path == &param && *l == line && what.contains("InitialTime is NaN")),
        "{e:?}"
    );
}

#[test]
fn lazy_errors_leave_the_other_grids_readable() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = Broken::TruncatedLaterFile.build(&enzo_data(), tmp.path());
    let h = enzo::read(&dir).unwrap();
    // Grids 1, 2 and 4 live in the whole DD0003.cpu0000.
    h.read_field(0, 0, "Density").unwrap();
    h.read_field(1, 0, "Density").unwrap();
    let e = h.read_field(1, 1, "Density").unwrap_err();
    assert!(
        matches!(
            &e,
            Error::InPatch {
                level: 1,
                patch: 1,
                ..
            }
        ),
        "{e}"
    );
}

/// Cut files of every length from the root grid's data file: always an error, never a
/// panic, and always naming the file.
#[test]
fn every_truncation_of_an_hdf5_file_is_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = Broken::MissingCpuFile.build(&enzo_data(), tmp.path());
    let good = enzo_data().join("two_level/DD0000/DD0000.cpu0000");
    let bytes = std::fs::read(good).unwrap();
    // Keep the hierarchy intact for this test: both grids in DD0000.cpu0000.
    std::fs::copy(
        enzo_data().join("two_level/DD0000/DD0000.hierarchy"),
        dir.join("DD0000.hierarchy"),
    )
    .unwrap();
    for len in (0..bytes.len()).step_by(997).chain([bytes.len() - 1]) {
        std::fs::write(dir.join("DD0000.cpu0000"), &bytes[..len]).unwrap();
        let e = open_and_read(&dir).unwrap_err().to_string();
        assert!(
            e.contains("DD0000.cpu0000") && e.contains("grid 1"),
            "{len}: {e}"
        );
    }
}

/// The grids of `two_level`, each field as `f(grid, name, active values)` says, written
/// to a new `DD0000.cpu0000` (little-endian, as a modern writer would).
fn rewrite_two_level(dir: &Path, f: impl Fn(u64, &str, Vec<f32>) -> Option<DatasetBuilder>) {
    let h = enzo::read(&enzo_data().join("two_level/DD0000")).unwrap();
    let mut b = Hdf5Builder::new();
    for (l, id) in [(0, 1u64), (1, 2)] {
        for name in ["Density", "Temperature"] {
            let values = h.read_field(l, 0, name).unwrap();
            if let Some(ds) = f(id, name, values) {
                b = b.dataset(ds);
            }
        }
    }
    let bytes = b
        .into_plan()
        .unwrap()
        .encode(WriteOptions::default())
        .unwrap();
    std::fs::write(dir.join("DD0000.cpu0000"), bytes).unwrap();
}

fn copy_two_level(tmp: &Path, name: &str) -> PathBuf {
    let dir = tmp.join(name).join("DD0000");
    std::fs::create_dir_all(&dir).unwrap();
    for e in std::fs::read_dir(enzo_data().join("two_level/DD0000")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join(e.file_name())).unwrap();
    }
    dir
}

fn group(id: u64, name: &str) -> String {
    format!("Grid{id:08}/{name}")
}

#[test]
fn a_dataset_of_the_wrong_shape_is_inconsistent() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_two_level(tmp.path(), "shape");
    rewrite_two_level(&dir, |id, name, v| {
        let shape: Vec<u64> = if id == 2 && name == "Density" {
            vec![16, 32, 8]
        } else {
            vec![16, 16, 16]
        };
        Some(DatasetBuilder::typed_data::<f32>(group(id, name), shape, &v).unwrap())
    });
    let h = enzo::read(&dir).unwrap();
    h.read_field(1, 0, "Temperature").unwrap();
    let e = h.read_field(1, 0, "Density").unwrap_err();
    let msg = e.to_string();
    let Error::InPatch { cause, .. } = &e else {
        panic!("{e}")
    };
    assert!(matches!(**cause, Error::Inconsistent { .. }), "{e}");
    assert!(
        msg.contains("/Grid00000002/Density") && msg.contains("[16, 32, 8]"),
        "{msg}"
    );
    assert!(
        msg.contains("grid 2") && msg.contains("DD0000.cpu0000"),
        "{msg}"
    );
}

#[test]
fn integer_data_and_missing_datasets_are_format_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_two_level(tmp.path(), "types");
    rewrite_two_level(&dir, |id, name, v| match (id, name) {
        (2, "Density") => {
            let ints: Vec<i32> = v.iter().map(|&x| x as i32).collect();
            Some(DatasetBuilder::typed_data::<i32>(group(id, name), [16, 16, 16], &ints).unwrap())
        }
        (2, "Temperature") => None,
        _ => Some(DatasetBuilder::typed_data::<f32>(group(id, name), [16, 16, 16], &v).unwrap()),
    });
    let h = enzo::read(&dir).unwrap();
    let e = h.read_field(1, 0, "Density").unwrap_err().to_string();
    assert!(e.contains("grid 2") && e.contains("floats"), "{e}");
    let e = h.read_field(1, 0, "Temperature").unwrap_err().to_string();
    assert!(
        e.contains("no dataset /Grid00000002/Temperature") && e.contains("Density"),
        "{e}"
    );
}

#[test]
fn ghost_zones_are_cut_away_and_f64_stays_f64() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = copy_two_level(tmp.path(), "ghosts");
    // Every grid stored as 22^3 doubles: the 16^3 active values at offset 3, ghost
    // zones holding -1, as Enzo writes with WriteGhostZones = 1.
    rewrite_two_level(&dir, |id, name, v| {
        let mut full = vec![-1.0f64; 22 * 22 * 22];
        for k in 0..16 {
            for j in 0..16 {
                for i in 0..16 {
                    full[(i + 3) + 22 * ((j + 3) + 22 * (k + 3))] = v[i + 16 * (j + 16 * k)] as f64;
                }
            }
        }
        Some(DatasetBuilder::typed_data::<f64>(group(id, name), [22, 22, 22], &full).unwrap())
    });
    let param = dir.join("DD0000");
    let text = std::fs::read_to_string(&param).unwrap();
    std::fs::write(
        &param,
        text.replace(
            "WriteGhostZones                  = 0",
            "WriteGhostZones                  = 1",
        ),
    )
    .unwrap();
    let good = enzo::read(&enzo_data().join("two_level/DD0000")).unwrap();
    let h = enzo::read(&dir).unwrap();
    for (l, f) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        let got = h.read_field_native(l, 0, f).unwrap();
        let FieldArray::F64(got) = got else {
            panic!("f64 data read as f32")
        };
        let want = good.read_field(l, 0, &good.fields()[f]).unwrap();
        assert!(
            got.iter().zip(&want).all(|(g, w)| *g == *w as f64),
            "level {l} field {f}"
        );
    }
}
