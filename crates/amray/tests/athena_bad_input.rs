//! The Athena++ reader on broken `.athdf` files: each is a small valid file (two levels:
//! one root block refined into eight, written here with `hdf5-writer`) with one thing
//! broken, or the fixture cut short. Each must be its own typed error naming the file
//! and the problem — never a panic, never an allocation sized by the file. The valid
//! file itself opens and reads, so each failure is the corruption's.

use std::path::{Path, PathBuf};

use amray::Error;
use amray::io::athena;
use hdf5_writer::{AttributeBuilder, DatasetBuilder, Hdf5Builder, WriteOptions};

/// What to break in the small file.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Broken {
    Nothing,
    /// A root attribute left out.
    MissingAttribute(&'static str),
    /// `/prim` one cell short on x.
    WrongShape,
    /// `NumMeshBlocks` one more than the blocks stored.
    BlockCount,
    /// `NumVariables` adding up to more than `VariableNames` lists.
    VariableCount,
    /// A stretched mesh (`RootGridX1` ratio 1.05).
    Stretched,
    /// Spherical-polar coordinates.
    Spherical,
    /// Seven of the eight children: the root block partly refined.
    MissingChild,
    /// Two blocks at one place.
    Duplicate,
}

const MBS: i64 = 4;

/// Write the small file for `broken` into `dir`.
fn write(dir: &Path, broken: Broken) -> PathBuf {
    let mut blocks: Vec<[i64; 3]> = (0..8)
        .map(|c| [c & 1, (c >> 1) & 1, (c >> 2) & 1])
        .collect();
    match broken {
        Broken::MissingChild => {
            blocks.pop();
        }
        Broken::Duplicate => blocks[7] = blocks[6],
        _ => {}
    }
    let n = blocks.len();
    let stored = if broken == Broken::BlockCount {
        n + 1
    } else {
        n
    };
    let dx = 1.0 / (2 * MBS) as f64;
    let cells = (MBS * MBS * MBS) as usize;
    let mut b = Hdf5Builder::new();
    let coords = if broken == Broken::Spherical {
        "spherical_polar"
    } else {
        "cartesian"
    };
    let ratio = if broken == Broken::Stretched {
        1.05
    } else {
        1.0
    };
    let nvar = if broken == Broken::VariableCount {
        3
    } else {
        2
    };
    let mut attrs = vec![
        AttributeBuilder::fixed_string("Coordinates", coords),
        AttributeBuilder::vector("RootGridX1", &[0.0f64, 1.0, ratio]).unwrap(),
        AttributeBuilder::vector("RootGridX2", &[0.0f64, 1.0, 1.0]).unwrap(),
        AttributeBuilder::vector("RootGridX3", &[0.0f64, 1.0, 1.0]).unwrap(),
        AttributeBuilder::vector("RootGridSize", &[4i32, 4, 4]).unwrap(),
        AttributeBuilder::vector("MeshBlockSize", &[4i32, 4, 4]).unwrap(),
        AttributeBuilder::scalar("NumMeshBlocks", stored as i32).unwrap(),
        AttributeBuilder::scalar("MaxLevel", 1i32).unwrap(),
        AttributeBuilder::scalar("Time", 1.5f64).unwrap(),
        AttributeBuilder::fixed_string_vector("DatasetNames", &["prim"]).unwrap(),
        AttributeBuilder::vector("NumVariables", &[nvar]).unwrap(),
        AttributeBuilder::fixed_string_vector("VariableNames", &["rho", "press"]).unwrap(),
    ];
    if let Broken::MissingAttribute(name) = broken {
        attrs.retain(|a| a.name() != name);
    }
    for a in attrs {
        b = b.attribute(a);
    }
    let levels = vec![1i32; n];
    let locations: Vec<i64> = blocks.iter().flatten().copied().collect();
    b = b
        .dataset(DatasetBuilder::typed_data::<i32>("Levels", [n as u64], &levels).unwrap())
        .dataset(
            DatasetBuilder::typed_data::<i64>("LogicalLocations", [n as u64, 3], &locations)
                .unwrap(),
        );
    for a in 0..3 {
        let faces: Vec<f32> = blocks
            .iter()
            .flat_map(|loc| (0..=MBS).map(move |i| ((loc[a] * MBS + i) as f64 * dx) as f32))
            .collect();
        let shape = [n as u64, MBS as u64 + 1];
        b = b.dataset(
            DatasetBuilder::typed_data::<f32>(format!("x{}f", a + 1), shape, &faces).unwrap(),
        );
    }
    let nx = if broken == Broken::WrongShape { 3 } else { 4 };
    let values: Vec<f32> = (0..2 * n * cells * nx / 4)
        .map(|i| 1.0 + i as f32)
        .collect();
    let shape = [2, n as u64, 4, 4, nx as u64];
    b = b.dataset(DatasetBuilder::typed_data::<f32>("prim", shape, &values).unwrap());
    let bytes = b
        .into_plan()
        .unwrap()
        .encode(WriteOptions::default())
        .unwrap();
    let path = dir.join(format!("{broken:?}.out1.00000.athdf").replace(['(', ')', '"'], "_"));
    std::fs::write(&path, bytes).unwrap();
    path
}

/// Open and read every field of every patch; the first error.
fn open_and_read(path: &Path) -> Result<(), Error> {
    let ds = athena::read(path)?;
    ds.hierarchy.validate_data()
}

#[test]
fn the_small_file_opens_with_a_refined_root_averaged_from_its_children() {
    let dir = tempfile::tempdir().unwrap();
    let path = write(dir.path(), Broken::Nothing);
    let ds = amray::io::open_dataset(&path).unwrap();
    let h = &ds.hierarchy;
    assert_eq!(h.levels().len(), 2);
    assert_eq!(h.levels()[0].patches().len(), 1);
    assert_eq!(h.levels()[1].patches().len(), 8);
    assert_eq!(h.time(), 1.5);
    // The root's cell 0 is the mean of the 2 x 2 x 2 first cells of child 0, which are
    // rho values 1 + (i + 4 j + 16 k) for i, j, k in {0, 1}: mean 1 + 10.5.
    let root = h.read_field(0, 0, "rho").unwrap();
    assert_eq!(root[0], 11.5);
    let total: f64 = (0..8)
        .map(|p| h.read_field_native(1, p, 0).unwrap().sum())
        .sum();
    let coarse = h.read_field_native(0, 0, 0).unwrap().sum();
    assert!((coarse * 8.0 - total).abs() < 1e-9 * total);
    open_and_read(&path).unwrap();
}

#[test]
fn every_corruption_is_a_typed_error_naming_the_file_and_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(Broken, &str); 9] = [
        (
            Broken::MissingAttribute("MeshBlockSize"),
            "no root attribute MeshBlockSize",
        ),
        (
            Broken::MissingAttribute("VariableNames"),
            "no root attribute VariableNames",
        ),
        (
            Broken::WrongShape,
            "dataset /prim has shape [2, 8, 4, 4, 3]",
        ),
        (
            Broken::BlockCount,
            "dataset /Levels has shape [8], not the [9]",
        ),
        (Broken::VariableCount, "NumVariables [3] adds up to 3"),
        (Broken::Stretched, "only uniform meshes"),
        (Broken::Spherical, "only Cartesian meshes"),
        (Broken::MissingChild, "must be refined whole"),
        (Broken::Duplicate, "as meshblock 6 is"),
    ];
    for (broken, what) in cases {
        let path = write(dir.path(), broken);
        let e = open_and_read(&path).unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::Format { .. }), "{broken:?}: {e:?}");
        assert!(
            msg.contains(&path.display().to_string()),
            "{broken:?}: {msg}"
        );
        assert!(msg.contains(what), "{broken:?}: {msg}");
    }
}

#[test]
fn a_truncated_file_is_truncated() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/athena/three_level/blast.out1.00003.athdf");
    let bytes = std::fs::read(&fixture).unwrap();
    let dir = tempfile::tempdir().unwrap();
    for keep in [bytes.len() / 2, bytes.len() - 1] {
        let path = dir.path().join("cut.athdf");
        std::fs::write(&path, &bytes[..keep]).unwrap();
        let e = open_and_read(&path).unwrap_err();
        assert!(
            matches!(&e, Error::Truncated { path: p, len, needed, .. } if p == &path && len < needed),
            "{keep} bytes: {e:?}"
        );
    }
}
