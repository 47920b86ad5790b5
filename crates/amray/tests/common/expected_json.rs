//! Reading a fixture's `expected.json` (written by the independent tools that made the
//! fixtures, checked with yt), for the reader tests of every format.

use std::path::Path;

use amray::{Hierarchy, IBox};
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

/// Check what `e` says of the whole hierarchy: time, domain box and edges, the number of
/// levels and the refinement ratio between them, and the number of grids. (Not every
/// test crate that includes this module uses it.)
#[allow(dead_code)]
pub fn check_header(h: &Hierarchy, e: &Value) {
    assert_eq!(h.time(), e["time"].as_f64().unwrap());
    let g = h.geometry();
    assert_eq!(g.domain, IBox::new([0; 3], ints3(&e["domain"])));
    assert_eq!(g.prob_lo, floats3(&e["domain_left_edge"]));
    assert_eq!(g.prob_hi, floats3(&e["domain_right_edge"]));
    let max_level = e["max_level"].as_u64().unwrap() as usize;
    assert_eq!(h.levels().len(), max_level + 1);
    let r = e["refine_by"].as_i64().unwrap();
    for lev in &h.levels()[..max_level] {
        assert_eq!(lev.ratio_to_next(), Some([r; 3]));
    }
    assert_eq!(h.num_patches() as u64, e["num_grids"].as_u64().unwrap());
}
