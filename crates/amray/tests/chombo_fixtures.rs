//! The Chombo reader against `tests/data/chombo/` (written by `tests/data/make_chombo.py`
//! and checked there with yt 4.4.3): boxes on three levels, ghost cells cut, per-box sums
//! and values, leaf sums, the temperature derived from pressure and density, detection
//! through the registry, the z projection against yt's, and CPU renders with a colormap
//! and with the physical model.

#[path = "common/expected_json.rs"]
mod expected_json;
#[path = "common/hdf5_fixture.rs"]
mod hdf5_fixture;

use std::path::{Path, PathBuf};

use amray::camera::Camera;
use amray::io::enzo::temperature::{K_B, M_H};
use amray::io::{self as amray_io, Format, chombo};
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, TransferFunction};
use amray::render::{CpuRenderer, RenderOptions};
use expected_json::expected_in;
use hdf5_fixture::{check_grids, projection, projection_error, same_f64};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/chombo/three_level")
}

fn file() -> PathBuf {
    let e = expected_in(&fixture());
    fixture().join(e["file"].as_str().unwrap())
}

#[test]
fn three_level_matches_expected() {
    let e = expected_in(&fixture());
    let out = chombo::read(&file()).unwrap();
    let h = &out.hierarchy;
    assert_eq!(h.fields(), ["density", "pressure", "temperature"]);
    check_grids(
        h,
        &e,
        &[("density", "density"), ("pressure", "pressure")],
        same_f64,
    );
    assert_eq!(out.notes.len(), 1);
    assert!(
        out.notes[0].starts_with("temperature derived"),
        "{:?}",
        out.notes
    );
}

#[test]
fn temperature_is_derived_from_pressure_and_density() {
    let h = chombo::read(&file()).unwrap().hierarchy;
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
    assert_eq!(amray_io::detect(&file()).unwrap(), Format::Chombo);
    let ds = amray_io::open_dataset(&file()).unwrap();
    assert_eq!(ds.format_name(), "Chombo HDF5");
    assert_eq!(ds.hierarchy.num_patches(), 5);
    assert_eq!(ds.time(), 0.25);
}

/// amray's nearest z projection of density against yt's `ds.proj` at one pixel per
/// finest cell; measured 0 to f32 rounding (see the printed value).
#[test]
fn projection_matches_yt() {
    let e = expected_in(&fixture());
    let h = chombo::read(&file()).unwrap().hierarchy;
    let p = &e["projection"];
    let shape = [0, 1].map(|i| p["shape"][i].as_u64().unwrap() as usize);
    let ours = projection(&h, "density", shape);
    let err = projection_error(&ours, p);
    println!("Chombo z projection vs yt: max difference {err:.2e} of the max");
    assert!(err <= 1e-5, "{err:e}");
}

#[test]
fn renders_with_a_colormap_and_the_physical_model() {
    let h = chombo::read(&file()).unwrap().hierarchy;
    let r = CpuRenderer::new(&h, "density").unwrap();
    let cam = Camera::overview(h.geometry(), 40.0);
    for tf in [
        TransferFunction::Colormap(ColormapTf::default()),
        TransferFunction::Physical(PhysicalTf::default()),
    ] {
        let optics = r.optics(&tf).unwrap();
        let (img, _) = r
            .render(&cam, 24, 18, &optics, &RenderOptions::default())
            .unwrap();
        let lit = img
            .radiance()
            .iter()
            .filter(|p| p.iter().any(|&c| c > 0.0))
            .count();
        assert!(lit > 24 * 18 / 4, "{tf:?}: {lit} lit pixels");
        assert!(img.radiance().iter().flatten().all(|c| c.is_finite()));
    }
}
