//! The plotfile reader against the fixtures in `tests/data/` and their `expected.json`,
//! and the writer by round trips through it.

use std::path::{Path, PathBuf};

use amray::io::plotfile::{self, Precision};
use amray::{FieldArray, Hierarchy, IBox};
use serde_json::Value;

#[path = "common/expected_json.rs"]
mod expected_json;
use expected_json::{expected_in, floats3, ints3};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn expected(name: &str) -> Value {
    expected_in(&fixture(name))
}

/// Compare everything `expected.json` says: sums exactly for f64 data and to 1e-6
/// (relative) for f32 data, first values exactly.
fn check(name: &str, want_f64: bool) {
    let h = plotfile::read(&fixture(name)).unwrap();
    let e = expected(name);
    let names: Vec<&str> = e["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(h.fields(), names);
    assert_eq!(h.time(), e["time"].as_f64().unwrap());
    let g = h.geometry();
    assert_eq!(g.prob_lo, floats3(&e["prob_lo"]));
    assert_eq!(g.prob_hi, floats3(&e["prob_hi"]));
    assert_eq!(g.domain, IBox::new([0; 3], ints3(&e["domain"])));
    let levels = e["levels"].as_array().unwrap();
    assert_eq!(h.levels().len(), levels.len());
    for (l, (lev, el)) in h.levels().iter().zip(levels).enumerate() {
        let ratio = el["ratio_to_next"].as_i64().map(|r| [r; 3]);
        assert_eq!(lev.ratio_to_next(), ratio, "level {l}");
        let patches = el["patches"].as_array().unwrap();
        assert_eq!(lev.patches().len(), patches.len(), "level {l}");
        for (p, (patch, ep)) in lev.patches().iter().zip(patches).enumerate() {
            let bx = IBox::from_inclusive(ints3(&ep["lo"]), ints3(&ep["hi"]));
            assert_eq!(patch.bx, bx, "level {l} patch {p}");
            for (f, name) in names.iter().enumerate() {
                let data = h.read_field_native(l, p, f).unwrap();
                assert_eq!(matches!(data, FieldArray::F64(_)), want_f64);
                let at = format!("level {l} patch {p} field {name}");
                let sum = ep["sum"][name].as_f64().unwrap();
                if want_f64 {
                    assert_eq!(data.sum(), sum, "{at}");
                } else {
                    let rel = (data.sum() - sum).abs() / sum.abs().max(1e-30);
                    assert!(rel <= 1e-6, "{at}: sum {} vs {sum}", data.sum());
                }
                let first = ep["first"][name].as_f64().unwrap();
                if want_f64 {
                    assert_eq!(data.get(0), first, "{at}");
                } else {
                    // serde_json's default float parser may miss by one f64 ulp, so an
                    // f32 value is compared exactly at f32 precision.
                    assert_eq!(data.get(0) as f32, first as f32, "{at}");
                }
            }
        }
    }
    h.validate_data().unwrap();
}

#[test]
fn two_level_f64_matches_expected() {
    check("two_level_f64", true);
}

#[test]
fn three_level_mixed_f32_be_matches_expected() {
    check("three_level_mixed_f32_be", false);
}

fn all_fields(h: &Hierarchy) -> Vec<FieldArray> {
    let mut out = Vec::new();
    for (l, lev) in h.levels().iter().enumerate() {
        for p in 0..lev.patches().len() {
            for f in 0..h.fields().len() {
                out.push(h.read_field_native(l, p, f).unwrap());
            }
        }
    }
    out
}

fn assert_same(a: &Hierarchy, b: &Hierarchy) {
    assert_eq!(a.fields(), b.fields());
    assert_eq!(a.time(), b.time());
    assert_eq!(a.geometry(), b.geometry());
    assert_eq!(a.levels(), b.levels());
    assert_eq!(all_fields(a), all_fields(b));
}

#[test]
fn round_trip_keeps_every_value() {
    let out = tempfile::tempdir().unwrap();
    for (name, precision) in [
        ("two_level_f64", Precision::F64),
        ("three_level_mixed_f32_be", Precision::F32),
    ] {
        let h = plotfile::read(&fixture(name)).unwrap();
        let dir = out.path().join(name);
        plotfile::write(&h, &dir, precision).unwrap();
        let back = plotfile::read(&dir).unwrap();
        assert_same(&h, &back);
        // Writing over an existing plotfile replaces it.
        plotfile::write(&back, &dir, precision).unwrap();
        assert_same(&h, &plotfile::read(&dir).unwrap());
    }
}

#[test]
fn f32_data_written_as_f64_widen_exactly() {
    let out = tempfile::tempdir().unwrap();
    let h = plotfile::read(&fixture("three_level_mixed_f32_be")).unwrap();
    plotfile::write(&h, out.path(), Precision::F64).unwrap();
    let back = plotfile::read(out.path()).unwrap();
    for (a, b) in all_fields(&h).into_iter().zip(all_fields(&back)) {
        let FieldArray::F64(wide) = b else {
            panic!("expected f64 data")
        };
        let a: Vec<f64> = a.into_f32().into_iter().map(f64::from).collect();
        assert_eq!(a, wide);
    }
}
