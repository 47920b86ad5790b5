//! `amray info` on the Chombo and FLASH fixtures: the format, levels, fields (the
//! derived and renamed ones included) and the notes that say how.

use crate::util::{fixture, info_json};

fn field_names(v: &serde_json::Value) -> Vec<&str> {
    v["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap())
        .collect()
}

#[test]
fn json_describes_the_chombo_fixture() {
    let path = fixture("chombo/three_level/plot.0010.3d.hdf5");
    let v = info_json(&[path.to_str().unwrap()]);
    assert_eq!(v["format"], "Chombo HDF5");
    assert_eq!(v["domain"], serde_json::json!([16, 12, 8]));
    let levels = v["levels"].as_array().unwrap();
    let patches: Vec<u64> = levels
        .iter()
        .map(|l| l["patches"].as_u64().unwrap())
        .collect();
    assert_eq!(patches, [2, 2, 1]);
    assert_eq!(field_names(&v), ["density", "pressure", "temperature"]);
    // density = 1e-24 (1 + x + 2y + 3z): the smallest at level 0's first cell centre.
    let min = v["fields"][0]["min"].as_f64().unwrap();
    assert!((min - 1e-24 * (1.0 + 6.0 / 32.0)).abs() < 1e-36, "{min:e}");
    let text = v.to_string();
    assert!(text.contains("temperature derived"), "{text}");
}

#[test]
fn json_describes_the_flash_fixture() {
    let path = fixture("flash/three_level/sedov_hdf5_plt_cnt_0002");
    let v = info_json(&[path.to_str().unwrap()]);
    assert_eq!(v["format"], "FLASH (PARAMESH HDF5)");
    assert_eq!(v["domain"], serde_json::json!([8, 4, 4]));
    let levels = v["levels"].as_array().unwrap();
    let patches: Vec<u64> = levels
        .iter()
        .map(|l| l["patches"].as_u64().unwrap())
        .collect();
    assert_eq!(patches, [2, 8, 8]);
    assert_eq!(field_names(&v), ["density", "temperature"]);
    assert!(v.to_string().contains("dens is named density"), "{v}");
}
