//! `amray convert`: a synthetic preset written as a plotfile reads back the same.

use crate::util::{amray_ok, info_json};

#[test]
fn synth_round_trips_through_a_plotfile() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("data1.plt");
    amray_ok(&["convert", "--synth", "data1", "-o", out.to_str().unwrap()]);
    let original = info_json(&["--synth", "data1"]);
    let converted = info_json(&[out.to_str().unwrap()]);
    assert_eq!(original["levels"], converted["levels"]);
    assert_eq!(original["fields"], converted["fields"]);
    assert_eq!(original["domain"], converted["domain"]);
    // Only the finished plotfile is left: no temporary directory beside it.
    let entries: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(entries.len(), 1);
}
