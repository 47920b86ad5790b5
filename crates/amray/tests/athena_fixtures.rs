//! The Athena++ reader against `tests/data/athena/three_level/` (written by
//! `tests/data/make_athena.py` with h5py after the layout yt's `athena_pp` frontend
//! reads, checked with yt 4.4.3) and its `expected.json`: every stored meshblock's
//! values, the levels rebuilt by averaging down (boxes, sums, the derived temperature),
//! and the projection along z against yt's on one pixel per finest cell.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use amray::io::{self as amray_io, Format};
use amray::{
    Axis, Camera, CpuRenderer, FieldArray, Hierarchy, IBox, Interpolation, RenderOptions,
    TransferFunction,
};
use serde_json::Value;

#[path = "common/expected_json.rs"]
mod expected_json;
use expected_json::{expected_in, floats3, ints3};

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/athena/three_level")
}

fn open() -> (amray::io::Dataset, Value) {
    let dir = fixture();
    let e = expected_in(&dir);
    let path = dir.join(e["file"].as_str().unwrap());
    (amray_io::open_dataset(&path).unwrap(), e)
}

/// Patch index by box, per level.
fn by_box(h: &Hierarchy) -> Vec<HashMap<IBox, usize>> {
    h.levels()
        .iter()
        .map(|l| {
            l.patches()
                .iter()
                .enumerate()
                .map(|(i, p)| (p.bx, i))
                .collect()
        })
        .collect()
}

fn read(h: &Hierarchy, l: usize, p: usize, name: &str) -> FieldArray {
    h.read_field_native(l, p, h.field_index(name).unwrap())
        .unwrap()
}

/// Sums in f64 of f32 values differ from numpy's pairwise sums in the last bits only.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn detection_by_extension_and_geometry() {
    let (ds, e) = open();
    assert_eq!(ds.format, Some(Format::Athena));
    let path = fixture().join(e["file"].as_str().unwrap());
    assert_eq!(amray_io::detect(&path).unwrap(), Format::Athena);
    // The directory is no dataset: only the file is.
    assert!(amray_io::detect(&fixture()).is_err());
    let h = &ds.hierarchy;
    let g = h.geometry();
    assert_eq!(g.prob_lo, floats3(&e["domain_left_edge"]));
    assert_eq!(g.prob_hi, floats3(&e["domain_right_edge"]));
    assert_eq!(g.domain, IBox::new([0; 3], ints3(&e["root_grid_size"])));
    assert_eq!(h.time(), e["time"].as_f64().unwrap());
    let mut want: Vec<String> = e["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap().to_string())
        .collect();
    want.extend(["density".into(), "temperature".into()]);
    assert_eq!(h.fields(), want.as_slice());
    assert!(
        ds.notes.iter().any(|n| n.contains("temperature derived")),
        "{:?}",
        ds.notes
    );
    for l in 0..h.levels().len() - 1 {
        assert_eq!(h.levels()[l].ratio_to_next(), Some([2, 2, 2]));
    }
}

#[test]
fn every_meshblock_holds_its_stored_values() {
    let (ds, e) = open();
    let h = &ds.hierarchy;
    let index = by_box(h);
    let mbs = ints3(&e["meshblock_size"]);
    let blocks = e["meshblocks"].as_array().unwrap();
    assert_eq!(blocks.len(), 37);
    for b in blocks {
        let l = b["level"].as_u64().unwrap() as usize;
        let loc = ints3(&b["logical_location"]);
        let lo = [0, 1, 2].map(|a| loc[a] * mbs[a]);
        let bx = IBox::new(lo, [0, 1, 2].map(|a| lo[a] + mbs[a]));
        let p = index[l][&bx];
        let dx = h.levels()[l].dx();
        let left = [0, 1, 2].map(|a| h.geometry().prob_lo[a] + lo[a] as f64 * dx[a]);
        for (a, want) in floats3(&b["left_edge"]).iter().enumerate() {
            assert!((left[a] - want).abs() < 1e-6, "block {b}: left edge");
        }
        for (name, s) in b["fields"].as_object().unwrap() {
            let v = read(h, l, p, name);
            let FieldArray::F32(values) = &v else {
                panic!("{name}: stored float32, read as {v:?}")
            };
            let f = |k: &str| s[k].as_f64().unwrap() as f32;
            assert_eq!(values[0], f("first"), "{name} of block {}", b["index"]);
            assert_eq!(values[1], f("second"), "{name}");
            assert_eq!(*values.last().unwrap(), f("last"), "{name}");
            let min = values.iter().copied().fold(f32::INFINITY, f32::min);
            let max = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            assert_eq!((min, max), (f("min"), f("max")), "{name}");
            assert!(close(v.sum(), s["sum"].as_f64().unwrap()), "{name} sum");
        }
        // `density` is `rho` itself.
        assert_eq!(read(h, l, p, "density"), read(h, l, p, "rho"));
    }
}

#[test]
fn coarse_levels_are_the_averages_of_their_children() {
    let (ds, e) = open();
    let h = &ds.hierarchy;
    let levels = e["levels"].as_array().unwrap();
    assert_eq!(h.levels().len(), levels.len());
    let mut refined = 0;
    for (l, rows) in levels.iter().enumerate() {
        let rows = rows.as_array().unwrap();
        let patches = h.levels()[l].patches();
        assert_eq!(patches.len(), rows.len(), "level {l}");
        for (p, row) in rows.iter().enumerate() {
            let bx = IBox::new(ints3(&row["lo"]), ints3(&row["hi"]));
            // Patches come in (z, y, x) order of their location, as the script lists them.
            assert_eq!(patches[p].bx, bx, "level {l} patch {p}");
            let rho = read(h, l, p, "rho");
            let leaf = row["leaf"].as_bool().unwrap();
            assert_eq!(
                matches!(rho, FieldArray::F32(_)),
                leaf,
                "level {l} patch {p}"
            );
            refined += usize::from(!leaf);
            assert!(
                close(rho.sum(), row["rho_sum"].as_f64().unwrap()),
                "{l} {p}"
            );
            assert!(
                ((rho.get(0) - row["rho_first"].as_f64().unwrap()).abs()) < 1e-12,
                "{l} {p}"
            );
            let t = read(h, l, p, "temperature").sum();
            let want = row["temperature_sum"].as_f64().unwrap();
            assert!((t - want).abs() <= 1e-12 * want, "{l} {p}: {t} vs {want}");
        }
    }
    assert_eq!(refined, 3);
    assert_eq!(h.num_patches(), 37 + 3);
    // Level 0 covers the domain: the refined blocks are patches like the others.
    assert_eq!(h.covered_fraction(0), 1.0);
}

#[test]
fn projection_along_z_equals_yts_on_one_pixel_per_finest_cell() {
    let (ds, _) = open();
    let h = &ds.hierarchy;
    let text = std::fs::read_to_string(fixture().join("yt_proj_rho.json")).unwrap();
    let yt: Value = serde_json::from_str(&text).unwrap();
    let rows: Vec<Vec<f64>> = yt["image"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            r.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .collect()
        })
        .collect();
    let (height, width) = (rows.len() as u32, rows[0].len() as u32);
    let g = h.geometry();
    assert_eq!(Camera::axis_view_height(Axis::Z, g, width), height);
    let camera = Camera::axis_view(Axis::Z, g);
    let r = CpuRenderer::new(h, "rho").unwrap();
    let optics = r.optics(&TransferFunction::Projection).unwrap();
    let opts = RenderOptions {
        interpolation: Interpolation::Nearest,
        ..RenderOptions::default()
    };
    let (image, _) = r.render(&camera, width, height, &optics, &opts).unwrap();
    let max = rows.iter().flatten().fold(0.0f64, |m, &v| m.max(v));
    assert!(max > 1.0);
    let mut worst = 0.0f64;
    for y in 0..height {
        // amray's row 0 is the top of the image; yt's buffer's row 0 is the lowest y.
        let want = &rows[(height - 1 - y) as usize];
        for x in 0..width {
            let got = image.pixel(x, y)[0] as f64;
            worst = worst.max((got - want[x as usize]).abs() / max);
        }
    }
    assert!(
        worst <= 1e-5,
        "largest difference {worst:e} of the maximum {max}"
    );
}
