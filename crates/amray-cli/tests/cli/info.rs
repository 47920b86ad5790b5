//! `amray info` on fixtures, synthetic presets and broken input.

use crate::util::{amray, fixture, info_json};

#[test]
fn json_describes_the_two_level_fixture() {
    let path = fixture("two_level_f64");
    let v = info_json(&[path.to_str().unwrap()]);
    assert_eq!(v["domain"], serde_json::json!([16, 16, 16]));
    let levels = v["levels"].as_array().unwrap();
    assert_eq!(levels.len(), 2);
    assert_eq!(levels[0]["ratio_to_next"], 2);
    assert_eq!(levels[0]["patches"], 1);
    assert_eq!(levels[0]["cells"], 4096);
    assert_eq!(levels[1]["ratio_to_next"], serde_json::Value::Null);
    assert_eq!(levels[1]["cells"], 4096);
    assert_eq!(levels[1]["covered_fraction"], 4096.0 / 32768.0);
    let density = &v["fields"][0];
    assert_eq!(density["name"], "density");
    // density = 1 + x + 2y + 3z at cell centres: extremes at the first and last cell.
    assert_eq!(density["min"], 1.0 + 6.0 * 0.03125);
    assert_eq!(density["max"], 1.0 + 6.0 * (1.0 - 0.03125));
    assert_eq!(v["field_bytes"], 2 * 2 * 4096 * 4);
}

#[test]
fn text_lists_levels_and_fields() {
    let path = fixture("three_level_mixed_f32_be");
    let out = crate::util::amray_ok(&["info", path.to_str().unwrap()]);
    assert!(out.contains("temperature"), "{out}");
    assert!(out.contains("8 x 12 x 16 cells"), "{out}");
    let lines: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with('2'))
        .collect();
    assert!(!lines.is_empty(), "{out}");
}

#[test]
fn synth_preset_json_has_levels_and_fields() {
    let v = info_json(&["--synth", "data1"]);
    assert_eq!(v["domain"], serde_json::json!([32, 32, 32]));
    let levels = v["levels"].as_array().unwrap();
    assert!(levels.len() >= 2);
    let total: u64 = levels.iter().map(|l| l["patches"].as_u64().unwrap()).sum();
    assert_eq!(total, v["patches"].as_u64().unwrap());
    let names: Vec<&str> = v["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect();
    assert!(
        names.contains(&"density") && names.contains(&"temperature"),
        "{names:?}"
    );
}

#[test]
fn unknown_preset_and_missing_path_fail_clearly() {
    let out = amray(&["info", "--synth", "data9"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("data9") && err.contains("data1"), "{err}");

    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nothing_here");
    let out = amray(&["info", missing.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nothing_here"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
