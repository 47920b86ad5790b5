//! The Chombo reader against `tests/data/chombo/` (written by `tests/data/make_chombo.py`
//! and checked there with yt 4.4.3): boxes on three levels, ghost cells cut, per-box sums
//! and values, leaf sums, the temperature derived from pressure and density, detection
//! through the registry, the z projection against yt's, and CPU renders with a colormap
//! and with the physical model.

#[path = "common/expected_json.rs"]
mod expected_json;
#[path = "common/grid_cover.rs"]
mod grid_cover;
#[path = "common/hdf5_fixture.rs"]
mod hdf5_fixture;

use std::path::PathBuf;

use amray::io::enzo::temperature::{K_B, M_H};
use amray::io::{self as amray_io, Format, chombo};
use expected_json::expected_in;
use hdf5_fixture::{check_grids, fixture_file, projection_vs_yt};

fn fixture() -> (PathBuf, PathBuf) {
    fixture_file("chombo/three_level")
}

#[test]
fn three_level_matches_expected() {
    let (dir, file) = fixture();
    let out = chombo::read(&file).unwrap();
    let h = &out.hierarchy;
    assert_eq!(h.fields(), ["density", "pressure", "temperature"]);
    let fields = [("density", "density"), ("pressure", "pressure")];
    check_grids(h, &expected_in(&dir), &fields, false);
    assert_eq!(out.notes.len(), 1);
    assert!(
        out.notes[0].starts_with("temperature derived"),
        "{:?}",
        out.notes
    );
}

#[test]
fn temperature_is_derived_from_pressure_and_density() {
    let h = chombo::read(&fixture().1).unwrap().hierarchy;
    for (l, lev) in h.levels().iter().enumerate() {
        for p in 0..lev.patches().len() {
            let rho = h.read_field_native(l, p, 0).unwrap();
            let prs = h.read_field_native(l, p, 1).unwrap();
            let t = h.read_field_native(l, p, 2).unwrap();
            for i in 0..t.len() {
                let want = 0.6 * M_H * prs.get(i) / (rho.get(i) * K_B);
                assert!((t.get(i) - want).abs() <= 1e-12 * want, "{l} {p} {i}");
                assert!(t.get(i) > 1e3 && t.get(i) < 1e5);
            }
        }
    }
}

#[test]
fn the_registry_detects_and_opens_it() {
    let file = fixture().1;
    assert_eq!(amray_io::detect(&file).unwrap(), Format::Chombo);
    let ds = amray_io::open_dataset(&file).unwrap();
    assert_eq!(ds.format_name(), "Chombo HDF5");
    assert_eq!(ds.hierarchy.num_patches(), 5);
    assert_eq!(ds.time(), 0.25);
}

/// amray's nearest z projection of density against yt's `ds.proj` at one pixel per
/// finest cell (sums of rows and columns, the total and 48 pixels); measured 1.1e-7 of
/// the max, f32 rounding.
#[test]
fn projection_matches_yt() {
    let (dir, file) = fixture();
    let h = chombo::read(&file).unwrap().hierarchy;
    let err = projection_vs_yt(&h, "density", &dir, "Chombo");
    assert!(err <= 1e-5, "{err:e}");
}

#[test]
fn renders_with_a_colormap_and_the_physical_model() {
    let h = chombo::read(&fixture().1).unwrap().hierarchy;
    hdf5_fixture::renders_with_a_colormap_and_the_physical_model(&h, 24, 18);
}
