//! The FLASH reader against `tests/data/flash/` (written by `tests/data/make_flash.py`
//! and checked there with yt 4.4.3): 18 PARAMESH blocks on three levels placed from
//! their bounding boxes, per-block sums and values, leaf sums, `dens`/`temp` named as
//! the optical model expects, detection through the registry, the z projection against
//! yt's, and CPU renders with a colormap and with the physical model.

#[path = "common/expected_json.rs"]
mod expected_json;
#[path = "common/grid_cover.rs"]
mod grid_cover;
#[path = "common/hdf5_fixture.rs"]
mod hdf5_fixture;

use std::path::PathBuf;

use amray::FieldArray;
use amray::io::{self as amray_io, Format, flash};
use expected_json::expected_in;
use hdf5_fixture::{check_grids, fixture_file, projection_vs_yt};

fn fixture() -> (PathBuf, PathBuf) {
    fixture_file("flash/three_level")
}

#[test]
fn three_level_matches_expected() {
    let (dir, file) = fixture();
    let out = flash::read(&file).unwrap();
    let h = &out.hierarchy;
    assert_eq!(h.fields(), ["density", "temperature"]);
    assert_eq!(out.variables, ["dens", "temp"]);
    let fields = [("dens", "density"), ("temp", "temperature")];
    check_grids(h, &expected_in(&dir), &fields, true);
    for f in 0..2 {
        let data = h.read_field_native(0, 0, f).unwrap();
        assert!(matches!(data, FieldArray::F32(_)), "stored as <f4");
    }
    assert_eq!(out.notes.len(), 2, "{:?}", out.notes);
}

#[test]
fn the_registry_detects_and_opens_it() {
    let file = fixture().1;
    assert_eq!(amray_io::detect(&file).unwrap(), Format::Flash);
    let ds = amray_io::open_dataset(&file).unwrap();
    assert_eq!(ds.format_name(), "FLASH (PARAMESH HDF5)");
    assert_eq!(ds.hierarchy.num_patches(), 18);
    assert!(ds.notes.iter().any(|n| n.contains("dens is named density")));
}

/// amray's nearest z projection of density against yt's `ds.proj` of `dens`, every
/// pixel at one pixel per finest cell; measured 1.4e-7 of the max, f32 rounding.
#[test]
fn projection_matches_yt() {
    let (dir, file) = fixture();
    let h = flash::read(&file).unwrap().hierarchy;
    let err = projection_vs_yt(&h, "density", &dir, "FLASH");
    assert!(err <= 1e-5, "{err:e}");
}

#[test]
fn renders_with_a_colormap_and_the_physical_model() {
    let h = flash::read(&fixture().1).unwrap().hierarchy;
    hdf5_fixture::renders_with_a_colormap_and_the_physical_model(&h, 24, 12);
}
