//! The FLASH reader against `tests/data/flash/` (written by `tests/data/make_flash.py`
//! and checked there with yt 4.4.3): 18 PARAMESH blocks on three levels placed from
//! their bounding boxes, per-block sums and values, leaf sums, `dens`/`temp` named as
//! the optical model expects, detection through the registry, the z projection against
//! yt's, and CPU renders with a colormap and with the physical model.

#[path = "common/expected_json.rs"]
mod expected_json;
#[path = "common/hdf5_fixture.rs"]
mod hdf5_fixture;

use std::path::{Path, PathBuf};

use amray::camera::Camera;
use amray::io::{self as amray_io, Format, flash};
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, TransferFunction};
use amray::render::{CpuRenderer, RenderOptions};
use expected_json::expected_in;
use hdf5_fixture::{check_grids, projection, projection_error, same_f32};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/flash/three_level")
}

fn file() -> PathBuf {
    let e = expected_in(&fixture());
    fixture().join(e["file"].as_str().unwrap())
}

#[test]
fn three_level_matches_expected() {
    let e = expected_in(&fixture());
    let out = flash::read(&file()).unwrap();
    let h = &out.hierarchy;
    assert_eq!(h.fields(), ["density", "temperature"]);
    assert_eq!(out.variables, ["dens", "temp"]);
    check_grids(
        h,
        &e,
        &[("dens", "density"), ("temp", "temperature")],
        same_f32,
    );
    for f in 0..2 {
        assert!(matches!(
            h.read_field_native(0, 0, f).unwrap(),
            amray::FieldArray::F32(_)
        ));
    }
    assert_eq!(out.notes.len(), 2, "{:?}", out.notes);
}

#[test]
fn the_registry_detects_and_opens_it() {
    assert_eq!(amray_io::detect(&file()).unwrap(), Format::Flash);
    let ds = amray_io::open_dataset(&file()).unwrap();
    assert_eq!(ds.format_name(), "FLASH (PARAMESH HDF5)");
    assert_eq!(ds.hierarchy.num_patches(), 18);
    assert!(ds.notes.iter().any(|n| n.contains("dens is named density")));
}

/// amray's nearest z projection of density against yt's `ds.proj` of `dens`, every
/// pixel of it at one pixel per finest cell.
#[test]
fn projection_matches_yt() {
    let e = expected_in(&fixture());
    let h = flash::read(&file()).unwrap().hierarchy;
    let p = &e["projection"];
    let shape = [0, 1].map(|i| p["shape"][i].as_u64().unwrap() as usize);
    let ours = projection(&h, "density", shape);
    let err = projection_error(&ours, p);
    println!("FLASH z projection vs yt: max difference {err:.2e} of the max");
    assert!(err <= 1e-5, "{err:e}");
}

#[test]
fn renders_with_a_colormap_and_the_physical_model() {
    let h = flash::read(&file()).unwrap().hierarchy;
    let r = CpuRenderer::new(&h, "density").unwrap();
    let cam = Camera::overview(h.geometry(), 40.0);
    for tf in [
        TransferFunction::Colormap(ColormapTf::default()),
        TransferFunction::Physical(PhysicalTf::default()),
    ] {
        let optics = r.optics(&tf).unwrap();
        let (img, _) = r
            .render(&cam, 24, 12, &optics, &RenderOptions::default())
            .unwrap();
        let lit = img
            .radiance()
            .iter()
            .filter(|p| p.iter().any(|&c| c > 0.0))
            .count();
        // The overview frames the bounding sphere: the 2:1:1 domain fills a fifth.
        assert!(lit * 10 > 24 * 12, "{tf:?}: {lit} lit pixels");
        assert!(img.radiance().iter().flatten().all(|c| c.is_finite()));
    }
}
