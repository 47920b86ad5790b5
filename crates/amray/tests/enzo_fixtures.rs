//! The Enzo reader against the fixtures in `tests/data/enzo/` (written by an independent
//! tool following enzo-dev's output code, checked with yt) and their `expected.json`:
//! levels rebuilt from the pointers, boxes, edges, dimensions, and per grid the sum,
//! first, second, last, min and max of every field; leaf cells per grid; the derived
//! temperature of `no_temperature` against the stored one of `two_level`.

use std::path::{Path, PathBuf};

use amray::io::enzo::{self, EnzoOutput};
use amray::io::{self as amray_io, Format};
use amray::{Error, FieldArray, IBox};
use serde_json::Value;

#[path = "common/expected_json.rs"]
mod expected_json;
use expected_json::{check_header, expected_in, floats3, ints3};
#[path = "common/grid_cover.rs"]
mod grid_cover;
use grid_cover::{patch_indices, uncovered};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/enzo")
        .join(name)
}

fn expected(name: &str) -> Value {
    expected_in(&fixture(name))
}

/// Sums of f32 values in f64 depend on the order of summation (the reference used
/// numpy's pairwise sum): agree to far better than f32 rounding, not bit for bit.
const SUM_TOLERANCE: f64 = 1e-12;

/// Values are f32 on disk; `expected.json` prints them widened, with 16 significant
/// digits, which is more than enough to give back the f32 exactly, but not the f64
/// widening bit for bit. So single values are compared exactly as f32.
fn f32_of(v: f64) -> f32 {
    v as f32
}

/// Check one output (an object of `expected.json`) against the reader.
fn check_output(dir: &Path, e: &Value, derived: &[&str]) -> EnzoOutput {
    let param = dir.join(e["parameter_file"].as_str().unwrap());
    let out = enzo::read_with(&param, &Default::default()).unwrap();
    let h = &out.hierarchy;
    let mut fields: Vec<&str> = e["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    fields.extend(derived);
    assert_eq!(h.fields(), fields, "{}", param.display());
    let names: Vec<&str> = out
        .derived_fields()
        .iter()
        .map(|d| d.name.as_str())
        .collect();
    assert_eq!(names, derived);
    check_header(h, e);
    let g = h.geometry();
    let grids = e["grids"].as_array().unwrap();
    let stored = e["fields"].as_array().unwrap().len();
    let mut leaf_cells = 0;
    let mut leaf_sum = vec![0.0; stored];
    for (eg, (l, p)) in grids.iter().zip(patch_indices(grids)) {
        let id = eg["id"].as_u64().unwrap();
        let at = format!("{} grid {id} (level {l} patch {p})", param.display());
        let lev = &h.levels()[l];
        let bx = lev.patches()[p].bx;
        assert_eq!(
            bx,
            IBox::from_inclusive(ints3(&eg["start_index"]), ints3(&eg["end_index"])),
            "{at}"
        );
        assert_eq!(bx.size(), ints3(&eg["dims"]), "{at}");
        let dx = lev.dx();
        let (want_lo, want_hi) = (floats3(&eg["left_edge"]), floats3(&eg["right_edge"]));
        for (a, d) in dx.iter().enumerate() {
            let left = g.prob_lo[a] + bx.lo[a] as f64 * d;
            let right = g.prob_lo[a] + bx.hi[a] as f64 * d;
            assert!((left - want_lo[a]).abs() <= 1e-12, "{at}");
            assert!((right - want_hi[a]).abs() <= 1e-12, "{at}");
        }
        let leaf = uncovered(h, l, p);
        let n_leaf = leaf.iter().filter(|&&u| u).count() as u64;
        assert_eq!(n_leaf, eg["uncovered_cells"].as_u64().unwrap(), "{at}");
        leaf_cells += n_leaf;
        for (f, name) in fields.iter().enumerate().take(stored) {
            let data = h.read_field_native(l, p, f).unwrap();
            assert!(
                matches!(data, FieldArray::F32(_)),
                "{at} {name}: stored as >f4"
            );
            let n = data.len();
            let sum = eg["sum"][name].as_f64().unwrap();
            assert!(
                (data.sum() - sum).abs() <= SUM_TOLERANCE * sum.abs().max(1.0),
                "{at} {name}: sum {} != {sum}",
                data.sum()
            );
            for (key, i) in [("first", 0), ("second", 1), ("last", n - 1)] {
                assert_eq!(
                    f32_of(data.get(i)),
                    f32_of(eg[key][name].as_f64().unwrap()),
                    "{at} {name} {key}"
                );
            }
            let s = amray::hierarchy::FieldStats::of(&data);
            assert_eq!(
                f32_of(s.min),
                f32_of(eg["min"][name].as_f64().unwrap()),
                "{at} {name}"
            );
            assert_eq!(
                f32_of(s.max),
                f32_of(eg["max"][name].as_f64().unwrap()),
                "{at} {name}"
            );
            leaf_sum[f] += (0..n)
                .filter(|&i| leaf[i])
                .map(|i| data.get(i))
                .sum::<f64>();
        }
    }
    assert_eq!(leaf_cells, e["leaf_cells"].as_u64().unwrap());
    for (f, name) in fields.iter().enumerate().take(stored) {
        let want = e["leaf_sum"][name].as_f64().unwrap();
        assert!(
            (leaf_sum[f] - want).abs() <= SUM_TOLERANCE * want.abs().max(1.0),
            "{name}: leaf sum {} != {want}",
            leaf_sum[f]
        );
    }
    out
}

#[test]
fn two_level_matches_expected() {
    let out = check_output(&fixture("two_level"), &expected("two_level"), &[]);
    assert!(out.derived_fields().is_empty());
}

#[test]
fn three_level_matches_expected() {
    check_output(&fixture("three_level"), &expected("three_level"), &[]);
}

#[test]
fn no_temperature_matches_expected() {
    check_output(
        &fixture("no_temperature"),
        &expected("no_temperature"),
        &["Temperature"],
    );
}

#[test]
fn series_outputs_match_expected() {
    let e = expected("series");
    let outputs = e["outputs"].as_array().unwrap();
    assert_eq!(outputs.len(), 3);
    for o in outputs {
        check_output(&fixture("series"), o, &[]);
    }
}

/// Largest relative difference between the temperature derived from `no_temperature`'s
/// energies (the file's Gamma = 1.66667, mu = 0.6) and `two_level`'s stored Temperature:
/// measured 8.4e-8, i.e. f32 rounding of the stored energies and temperatures.
#[test]
fn derived_temperature_matches_the_stored_one() {
    let stored = enzo::read(&fixture("two_level/DD0000/DD0000")).unwrap();
    let derived = enzo::read_with(
        &fixture("no_temperature/DD0000/DD0000"),
        &Default::default(),
    )
    .unwrap();
    let note = &derived.derived_fields()[0].how;
    assert!(
        note.contains("GasEnergy") && note.contains("mu = 0.6"),
        "{note}"
    );
    let d = &derived.hierarchy;
    let mut worst: f64 = 0.0;
    for (l, lev) in stored.levels().iter().enumerate() {
        for p in 0..lev.patches().len() {
            let want = stored.read_field(l, p, "Temperature").unwrap();
            let got = d.read_field(l, p, "Temperature").unwrap();
            assert_eq!(want.len(), got.len());
            for (w, g) in want.iter().zip(&got) {
                worst = worst.max(((*g as f64) - (*w as f64)).abs() / (*w as f64));
            }
        }
    }
    println!("derived vs stored Temperature: max relative difference {worst:.3e}");
    assert!(worst < 2e-7, "max relative difference {worst:e}");
}

#[test]
fn mu_is_an_option() {
    let path = fixture("no_temperature/DD0000/DD0000");
    let base = enzo::read(&path).unwrap();
    let opts = enzo::EnzoOptions { mu: Some(1.2) };
    let doubled = enzo::read_with(&path, &opts).unwrap().hierarchy;
    let a = base.read_field(1, 0, "Temperature").unwrap();
    let b = doubled.read_field(1, 0, "Temperature").unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert!((y / x - 2.0).abs() < 1e-6, "{x} {y}");
    }
}

/// The no_temperature output made comoving (ComovingCoordinates = 1 and a cosmology in
/// its parameter file): Temperature is derived with the cosmology's velocity unit, Enzo's
/// `VelocityUnits`, in place of LengthUnits/TimeUnits, so every value scales by the
/// square of their ratio; without the cosmology there is no Temperature.
#[test]
fn a_comoving_output_derives_temperature_in_cosmology_units() {
    let src = fixture("no_temperature/DD0000");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("DD0000");
    std::fs::create_dir(&out).unwrap();
    for entry in std::fs::read_dir(&src).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, out.join(path.file_name().unwrap())).unwrap();
    }
    let param = out.join("DD0000");
    let text = std::fs::read_to_string(&param).unwrap();
    assert!(text.contains("ComovingCoordinates                   = 0"));
    let comoving = text.replace(
        "ComovingCoordinates                   = 0",
        "ComovingCoordinates                   = 1",
    );
    std::fs::write(&param, &comoving).unwrap();
    let without = amray_io::open_dataset(&param).unwrap();
    assert!(without.hierarchy.read_field(0, 0, "Temperature").is_err());
    let why = without.notes.join("\n");
    assert!(
        why.contains("no Temperature") && why.contains("CosmologyCurrentRedshift"),
        "{why}"
    );

    let cosmology = "CosmologyHubbleConstantNow = 0.7\nCosmologyOmegaMatterNow = 0.3\n\
        CosmologyComovingBoxSize = 0.3\nCosmologyInitialRedshift = 99\n\
        CosmologyCurrentRedshift = 15\n";
    std::fs::write(&param, format!("{comoving}{cosmology}")).unwrap();
    let base = enzo::read(&fixture("no_temperature/DD0000/DD0000")).unwrap();
    let cosmic = enzo::read_with(&param, &Default::default()).unwrap();
    assert!(cosmic.derived_fields()[0].how.contains("cosmology"));
    assert!(
        cosmic.notes[0].contains("redshift 15"),
        "{:?}",
        cosmic.notes
    );
    assert_eq!(cosmic.redshift, Some(15.0));
    assert_eq!(amray_io::open_dataset(&param).unwrap().redshift, Some(15.0));
    assert_eq!(without.redshift, None);
    let file_velocity = 3.0857e21 / 31556952000000.0;
    let cosmic_velocity = 1.22475e7 * 0.3 * 0.3f64.sqrt() * 100.0f64.sqrt();
    let scale = (cosmic_velocity / file_velocity).powi(2);
    let a = base.read_field(1, 0, "Temperature").unwrap();
    let b = cosmic.hierarchy.read_field(1, 0, "Temperature").unwrap();
    assert!(!a.is_empty() && a.len() == b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((y / x / scale as f32 - 1.0).abs() < 1e-5, "{x} {y} {scale}");
    }
}

#[test]
fn a_field_that_exists_neither_way_lists_the_fields() {
    let h = enzo::read(&fixture("no_temperature/DD0000")).unwrap();
    let e = h.read_field(0, 0, "Pressure").unwrap_err();
    let Error::UnknownField {
        name, available, ..
    } = &e
    else {
        panic!("{e}");
    };
    assert_eq!(name, "Pressure");
    assert!(available.iter().any(|f| f == "Temperature"), "{e}");
    assert!(available.iter().any(|f| f == "GasEnergy"), "{e}");
}

#[test]
fn detect_and_open_recognise_every_way_of_naming_an_output() {
    let dir = fixture("three_level/DD0003");
    for p in [
        dir.clone(),
        dir.join("DD0003"),
        dir.join("DD0003.hierarchy"),
    ] {
        assert_eq!(
            amray_io::detect(&p).unwrap(),
            Format::Enzo,
            "{}",
            p.display()
        );
        let ds = amray_io::open_dataset(&p).unwrap();
        assert_eq!(ds.format_name(), "Enzo (packed HDF5)");
        assert_eq!(ds.hierarchy.num_patches(), 5);
        assert!(ds.notes.is_empty());
    }
    let ds = amray_io::open_dataset(&fixture("no_temperature/DD0000")).unwrap();
    assert_eq!(ds.notes.len(), 1);
    assert!(
        ds.notes[0].starts_with("Temperature derived"),
        "{:?}",
        ds.notes
    );
    // A data file alone is not an output.
    assert!(amray_io::detect(&dir.join("DD0003.cpu0000")).is_err());
}
