//! Reading a fixture's `expected.json` (written by the independent tools that made the
//! fixtures, checked with yt), for the reader tests of every format.

use std::path::Path;

use serde_json::Value;

/// The parsed `expected.json` of the fixture directory `dir`.
pub fn expected_in(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("expected.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// A JSON array of three integers.
pub fn ints3(v: &Value) -> [i64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_i64().unwrap())
}

/// A JSON array of three numbers.
pub fn floats3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_f64().unwrap())
}
