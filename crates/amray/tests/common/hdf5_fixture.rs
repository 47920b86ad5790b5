//! Checks shared by the Chombo and FLASH fixture tests: a hierarchy against the grids
//! of its `expected.json` (boxes, edges, coverage, per-grid sums and single values,
//! leaf sums, written by the fixture scripts and checked there with yt), amray's
//! nearest-sample z projection against yt's on the same pixels, and CPU renders.

use std::path::{Path, PathBuf};

use amray::camera::{Axis, Camera};
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, TransferFunction};
use amray::render::{CpuRenderer, Interpolation, RenderOptions};
use amray::{Hierarchy, IBox};
use serde_json::Value;

use super::expected_json::{check_header, expected_in, floats3, ints3};
use super::grid_cover::{patch_indices, uncovered};

/// Sums in f64 depend on the order of summation (the scripts used numpy's pairwise
/// sum): agree to far better than the stored precision, not bit for bit.
const SUM_TOLERANCE: f64 = 1e-12;

/// Single values of f32 data: equal once rounded to f32 (the JSON has enough digits).
fn same_f32(a: f64, b: f64) -> bool {
    a as f32 == b as f32
}

/// Single values of f64 data: equal but for the last bit, since serde_json's parsing
/// of a float is not always correctly rounded.
fn same_f64(a: f64, b: f64) -> bool {
    (a - b).abs() <= 2.0 * f64::EPSILON * b.abs()
}

/// Check `h` against `e`; `fields` pairs each expected field with the hierarchy's name
/// for it. Single values must agree as [`same_f32`] says for f32 data, else as
/// [`same_f64`] says.
pub fn check_grids(h: &Hierarchy, e: &Value, fields: &[(&str, &str)], f32_data: bool) {
    let same = if f32_data { same_f32 } else { same_f64 };
    check_header(h, e);
    let g = h.geometry();
    let grids = e["grids"].as_array().unwrap();
    let mut leaf_cells = 0;
    let mut leaf_sum = vec![0.0; fields.len()];
    for (n, (eg, (l, p))) in grids.iter().zip(patch_indices(grids)).enumerate() {
        let at = format!("grid {n} (level {l} patch {p})");
        let lev = &h.levels()[l];
        let bx = lev.patches()[p].bx;
        let want = IBox::from_inclusive(ints3(&eg["start_index"]), ints3(&eg["end_index"]));
        assert_eq!(bx, want, "{at}");
        assert_eq!(bx.size(), ints3(&eg["dims"]), "{at}");
        let (want_lo, want_hi) = (floats3(&eg["left_edge"]), floats3(&eg["right_edge"]));
        for (a, d) in lev.dx().iter().enumerate() {
            let left = g.prob_lo[a] + bx.lo[a] as f64 * d;
            let right = g.prob_lo[a] + bx.hi[a] as f64 * d;
            assert!((left - want_lo[a]).abs() <= 1e-12, "{at}");
            assert!((right - want_hi[a]).abs() <= 1e-12, "{at}");
        }
        let leaf = uncovered(h, l, p);
        let n_leaf = leaf.iter().filter(|&&u| u).count() as u64;
        assert_eq!(n_leaf, eg["uncovered_cells"].as_u64().unwrap(), "{at}");
        leaf_cells += n_leaf;
        for (f, (name, ours)) in fields.iter().enumerate() {
            let index = h.field_index(ours).unwrap();
            let data = h.read_field_native(l, p, index).unwrap();
            let n = data.len();
            let sum = eg["sum"][name].as_f64().unwrap();
            assert!(
                (data.sum() - sum).abs() <= SUM_TOLERANCE * sum.abs(),
                "{at} {name}: sum {} != {sum}",
                data.sum()
            );
            let s = amray::hierarchy::FieldStats::of(&data);
            let got = [data.get(0), data.get(1), data.get(n - 1), s.min, s.max];
            for (key, v) in ["first", "second", "last", "min", "max"].iter().zip(got) {
                let want = eg[key][name].as_f64().unwrap();
                assert!(same(v, want), "{at} {name} {key}: {v:e} != {want:e}");
            }
            leaf_sum[f] += (0..n)
                .filter(|&i| leaf[i])
                .map(|i| data.get(i))
                .sum::<f64>();
        }
    }
    assert_eq!(leaf_cells, e["leaf_cells"].as_u64().unwrap());
    for (f, (name, _)) in fields.iter().enumerate() {
        let want = e["leaf_sum"][name].as_f64().unwrap();
        assert!(
            (leaf_sum[f] - want).abs() <= SUM_TOLERANCE * want.abs(),
            "{name}: leaf sum {} != {want}",
            leaf_sum[f]
        );
    }
}

/// amray's z projection of `field` (`--tf projection --view z`, nearest samples) at one
/// pixel per finest cell: `image[row][col]` in yt's order (row 0 at the lowest y).
fn projection(h: &Hierarchy, field: &str, shape: [usize; 2]) -> Vec<Vec<f64>> {
    let [ny, nx] = shape;
    let g = h.geometry();
    assert_eq!(Camera::axis_view_height(Axis::Z, g, nx as u32), ny as u32);
    let r = CpuRenderer::new(h, field).unwrap();
    let optics = r.optics(&TransferFunction::Projection).unwrap();
    let opts = RenderOptions {
        interpolation: Interpolation::Nearest,
        ..RenderOptions::default()
    };
    let cam = Camera::axis_view(Axis::Z, g);
    let (img, _) = r
        .render(&cam, nx as u32, ny as u32, &optics, &opts)
        .unwrap();
    // amray's image rows run from the top (highest y) down.
    (0..ny)
        .map(|row| {
            (0..nx)
                .map(|col| img.pixel(col as u32, (ny - 1 - row) as u32)[0] as f64)
                .collect()
        })
        .collect()
}

/// The largest difference between `ours` and yt's projection (`e["projection"]`) over
/// the pixels it gives (the whole image, or row and column sums and samples), as a
/// fraction of yt's largest pixel.
fn projection_error(ours: &[Vec<f64>], p: &Value) -> f64 {
    let max = p["max"].as_f64().unwrap();
    let mut worst: f64 = 0.0;
    let mut compare = |a: f64, b: f64| worst = worst.max((a - b).abs() / max);
    if let Some(image) = p["image"].as_array() {
        for (row, want) in ours.iter().zip(image) {
            for (a, b) in row.iter().zip(want.as_array().unwrap()) {
                compare(*a, b.as_f64().unwrap());
            }
        }
    }
    if let Some(samples) = p["samples"].as_array() {
        for s in samples {
            let (x, y) = (
                s[0].as_u64().unwrap() as usize,
                s[1].as_u64().unwrap() as usize,
            );
            compare(ours[y][x], s[2].as_f64().unwrap());
        }
    }
    // Sums of n pixels: compared per pixel.
    if let Some(rows) = p["row_sums"].as_array() {
        let n = ours[0].len() as f64;
        for (row, want) in ours.iter().zip(rows) {
            compare(row.iter().sum::<f64>() / n, want.as_f64().unwrap() / n);
        }
    }
    if let Some(cols) = p["col_sums"].as_array() {
        let n = ours.len() as f64;
        for (c, want) in cols.iter().enumerate() {
            let s: f64 = ours.iter().map(|row| row[c]).sum();
            compare(s / n, want.as_f64().unwrap() / n);
        }
    }
    let total: f64 = ours.iter().flatten().sum();
    let n = (ours.len() * ours[0].len()) as f64;
    compare(total / n, p["sum"].as_f64().unwrap() / n);
    worst
}

/// The fixture directory `tests/data/{rel}` and its `expected.json`'s file in it.
pub fn fixture_file(rel: &str) -> (PathBuf, PathBuf) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(rel);
    let name = expected_in(&dir)["file"].as_str().unwrap().to_string();
    (dir.clone(), dir.join(name))
}

/// amray's projection of `field` against yt's in the fixture at `dir`, as a fraction of
/// yt's largest pixel (printed, with `what` naming the fixture).
pub fn projection_vs_yt(h: &Hierarchy, field: &str, dir: &Path, what: &str) -> f64 {
    let e = expected_in(dir);
    let p = &e["projection"];
    let shape = [0, 1].map(|i| p["shape"][i].as_u64().unwrap() as usize);
    let err = projection_error(&projection(h, field, shape), p);
    println!("{what} z projection vs yt: max difference {err:.2e} of the max");
    err
}

/// Render `h` (density; the physical model with its temperature) on the CPU, `w` x
/// `ht` from the overview camera, with a colormap and with the physical model: each
/// image must be finite and light at least a tenth of its pixels (the overview frames
/// the bounding sphere, so an elongated domain fills a fifth of it).
pub fn renders_with_a_colormap_and_the_physical_model(h: &Hierarchy, w: u32, ht: u32) {
    let r = CpuRenderer::new(h, "density").unwrap();
    let cam = Camera::overview(h.geometry(), 40.0);
    for tf in [
        TransferFunction::Colormap(ColormapTf::default()),
        TransferFunction::Physical(PhysicalTf::default()),
    ] {
        let optics = r.optics(&tf).unwrap();
        let (img, _) = r
            .render(&cam, w, ht, &optics, &RenderOptions::default())
            .unwrap();
        let lit = img
            .radiance()
            .iter()
            .filter(|p| p.iter().any(|&c| c > 0.0))
            .count();
        assert!(lit * 10 > (w * ht) as usize, "{tf:?}: {lit} lit pixels");
        assert!(img.radiance().iter().flatten().all(|c| c.is_finite()));
    }
}
