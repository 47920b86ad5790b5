//! Exact references for the CPU renderer (docs/design.md §9), on random hierarchies with mixed
//! refinement ratios: column integrals, seamless constant fields, exp(−κL), exact
//! trilinear integration of linear fields across patch and level boundaries, and
//! convergence as the step shrinks.

use std::sync::Arc;

use amray::brick::Bricks;
use amray::camera::{Axis, Camera, Lens};
use amray::optics::{ColormapTf, Opacity, Optics, Scale, TransferFunction};
use amray::partition::{Partition, clip_ray_to_box};
use amray::render::cpu::{self, Volume};
use amray::render::{Interpolation, RenderOptions};
use amray::synth::{Preset, SynthOptions};
use amray::testing::{AnalyticFn, SplitMix, analytic_hierarchy, random_desc};
use amray::{Centering, Hierarchy};

fn hierarchy(seed: u64, centering: Centering, f: AnalyticFn) -> Hierarchy {
    let mut d = random_desc(seed, 4, centering);
    d.fields = vec!["f".into()];
    analytic_hierarchy(d, vec![f]).unwrap()
}

struct Setup {
    part: Partition,
    bricks: Bricks,
    optics: Optics,
}

impl Setup {
    fn new(h: &Hierarchy, tf: &TransferFunction, interp: Interpolation) -> Setup {
        let part = Partition::build(h);
        let ghost = if interp == Interpolation::Nearest {
            0
        } else {
            1
        };
        let bricks = Bricks::build(h, &part, 0, ghost).unwrap();
        let stats = h.field_stats(0).unwrap();
        let len = h.geometry().extent().into_iter().fold(0.0, f64::max);
        let optics = Optics::compile(tf, [stats.min, stats.max], len).unwrap();
        let bricks = bricks.mapped(optics.value_space());
        Setup {
            part,
            bricks,
            optics,
        }
    }

    fn volume(&self) -> Volume<'_> {
        Volume::new(&self.part, &self.bricks, &self.optics)
    }
}

fn opts(interp: Interpolation, step: f64) -> RenderOptions {
    RenderOptions {
        step,
        interpolation: interp,
        termination: 1.0,
        skip_empty: true,
        ..RenderOptions::default()
    }
}

/// The line integral along `axis` through the point `p`, over the finest covering cells.
fn column_integral(h: &Hierarchy, axis: usize, p: [f64; 3]) -> f64 {
    let g = h.geometry();
    let mut total = 0.0;
    for (l, lev) in h.levels().iter().enumerate() {
        let dx = lev.dx();
        let finer: Vec<amray::IBox> = match (lev.ratio_to_next(), h.levels().get(l + 1)) {
            (Some(r), Some(next)) => next.patches().iter().map(|q| q.bx.coarsen(r)).collect(),
            _ => vec![],
        };
        for (pi, patch) in lev.patches().iter().enumerate() {
            let values = h.read_field(l, pi, "f").unwrap();
            let bx = patch.bx;
            // Cell indices of the column on the two other axes.
            let idx: [i64; 3] = [0, 1, 2].map(|a| ((p[a] - g.prob_lo[a]) / dx[a]).floor() as i64);
            let inside = (0..3).all(|a| a == axis || (bx.lo[a] <= idx[a] && idx[a] < bx.hi[a]));
            if !inside {
                continue;
            }
            for k in bx.lo[axis]..bx.hi[axis] {
                let mut c = idx;
                c[axis] = k;
                if finer.iter().any(|f| f.contains(c)) {
                    continue;
                }
                total += values[bx.linear_index(c)] as f64 * dx[axis];
            }
        }
    }
    total
}

/// True when `p` lies (to rounding) on a cell face of the finest level across an axis
/// other than `axis`.
fn on_cell_face(h: &Hierarchy, axis: usize, p: [f64; 3]) -> bool {
    let g = h.geometry();
    let dx = h.levels().last().unwrap().dx();
    (0..3).any(|a| {
        let u = (p[a] - g.prob_lo[a]) / dx[a];
        a != axis && (u - u.round()).abs() < 1e-9 * u.abs().max(1.0)
    })
}

fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-30)
}

#[test]
fn projection_nearest_axis_views_equal_column_integrals() {
    for seed in 0..12u64 {
        let f: AnalyticFn = Arc::new(move |x, l| {
            1.0 + (seed as f64 + 3.0 * x[0]).sin().abs() + x[1] * x[1] + 0.5 * l as f64 + x[2].cos()
        });
        let h = hierarchy(seed, Centering::Cell, f);
        let s = Setup::new(&h, &TransferFunction::Projection, Interpolation::Nearest);
        for axis in [Axis::X, Axis::Y, Axis::Z] {
            let g = h.geometry();
            let width = 37;
            let height = Camera::axis_view_height(axis, g, width);
            let frame = Camera::axis_view(axis, g).frame(width, height).unwrap();
            let (img, _) = cpu::render(&s.volume(), &frame, &opts(Interpolation::Nearest, 0.5));
            let (v, _, _) = axis.axes();
            let mut ties = 0;
            for y in 0..height {
                for x in 0..width {
                    let (o, _) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
                    let (lo, hi) = s.part.domain_bounds();
                    let outside = (0..3).any(|a| a != v && (o[a] <= lo[a] || o[a] >= hi[a]));
                    if on_cell_face(&h, v, o) {
                        // Which cell a ray along a face belongs to is a matter of rounding.
                        ties += 1;
                        continue;
                    }
                    let want = if outside {
                        0.0
                    } else {
                        column_integral(&h, v, o)
                    };
                    let got = img.pixel(x, y)[0] as f64;
                    if want == 0.0 {
                        assert_eq!(got, 0.0, "seed {seed} {axis:?} pixel ({x},{y})");
                    } else {
                        let e = rel_err(got, want);
                        assert!(
                            e <= 1e-5,
                            "seed {seed} {axis:?} pixel ({x},{y}): {got} vs {want} (err {e:e})"
                        );
                    }
                }
            }
            assert!(
                ties * 2 < width * height,
                "seed {seed} {axis:?}: {ties} pixels on cell faces"
            );
        }
    }
}

fn random_cameras(seed: u64, h: &Hierarchy) -> Vec<Camera> {
    let g = h.geometry();
    let mut rng = SplitMix::new(seed);
    let c = [0, 1, 2].map(|a| 0.5 * (g.prob_lo[a] + g.prob_hi[a]));
    let ext = g.extent();
    let r = ext.iter().map(|e| e * e).sum::<f64>().sqrt();
    let mut cams = vec![Camera::overview(g, 40.0)];
    for _ in 0..3 {
        let dir = [rng.unit() - 0.5, rng.unit() - 0.5, rng.unit() - 0.5];
        let inside = rng.unit() < 0.3;
        let dist = if inside { 0.0 } else { 1.5 * r };
        let pos = [0, 1, 2].map(|a| {
            c[a] + dist * dir[a]
                + if inside {
                    0.2 * ext[a] * (rng.unit() - 0.5)
                } else {
                    0.0
                }
        });
        let look = [0, 1, 2].map(|a| if inside { pos[a] + dir[a] } else { c[a] });
        let lens = if rng.unit() < 0.5 {
            Lens::Perspective { fov_y: 50.0 }
        } else {
            Lens::Orthographic { width: r }
        };
        cams.push(Camera {
            position: pos,
            look_at: look,
            up: [0.0, 0.0, 1.0],
            lens,
        });
    }
    cams
}

/// Path length of a camera ray inside the domain, as `cpu::cast` integrates it.
fn path_length(h: &Hierarchy, frame: &amray::camera::Frame, o: [f64; 3], d: [f64; 3]) -> f64 {
    let g = h.geometry();
    match clip_ray_to_box(o, d, g.prob_lo, g.prob_hi) {
        Some((t0, t1)) => {
            let t0 = if frame.is_perspective() {
                t0.max(0.0)
            } else {
                t0
            };
            (t1 - t0).max(0.0)
        }
        None => 0.0,
    }
}

#[test]
fn constant_field_has_no_seams_for_any_camera() {
    for seed in 0..8u64 {
        let h = hierarchy(seed, Centering::Cell, Arc::new(|_, _| 2.0));
        for interp in [Interpolation::Nearest, Interpolation::Trilinear] {
            let s = Setup::new(&h, &TransferFunction::Projection, interp);
            for cam in random_cameras(seed, &h) {
                let frame = cam.frame(24, 20).unwrap();
                let (img, _) = cpu::render(&s.volume(), &frame, &opts(interp, 0.5));
                for y in 0..20 {
                    for x in 0..24 {
                        let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
                        let want = 2.0 * path_length(&h, &frame, o, d);
                        let got = img.pixel(x, y)[0] as f64;
                        assert!(
                            (got - want).abs() <= 1e-5 * want.max(1e-3),
                            "seed {seed} {interp:?} ({x},{y}): {got} vs {want}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn constant_absorption_transmits_exp_minus_kappa_length() {
    let tf = TransferFunction::Colormap(ColormapTf {
        opacity: Opacity::Linear {
            points: vec![[0.0, 1.0]],
        },
        opacity_scale: 3.0,
        ..ColormapTf::default()
    });
    for seed in 0..6u64 {
        let h = hierarchy(seed, Centering::Cell, Arc::new(|_, _| 5.0));
        let len = h.geometry().extent().into_iter().fold(0.0, f64::max);
        let kappa = 3.0 / len;
        for step in [0.3, 0.5, 1.7] {
            let s = Setup::new(&h, &tf, Interpolation::Trilinear);
            for cam in random_cameras(seed + 100, &h) {
                let frame = cam.frame(16, 16).unwrap();
                let (img, _) =
                    cpu::render(&s.volume(), &frame, &opts(Interpolation::Trilinear, step));
                for y in 0..16 {
                    for x in 0..16 {
                        let (o, d) = frame.ray(x as f64 + 0.5, y as f64 + 0.5);
                        let want = (-kappa * path_length(&h, &frame, o, d)).exp();
                        let got = img.pixel_transmittance(x, y);
                        for c in got {
                            assert!(
                                (c as f64 - want).abs() <= 1e-5,
                                "seed {seed} step {step}: {c} vs {want}"
                            );
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn linear_field_integrates_exactly_across_patches_and_levels() {
    // Ghost values are clamped at the domain boundary, so rays keep half a root cell
    // away from it; inside, trilinear reconstruction of a linear field is exact.
    for centering in [Centering::Cell, Centering::Vertex] {
        for seed in 0..16u64 {
            let a = [0.7, -1.3, 2.1];
            let f: AnalyticFn =
                Arc::new(move |x, _| 10.0 + a[0] * x[0] + a[1] * x[1] + a[2] * x[2]);
            let h = hierarchy(seed, centering, f.clone());
            let s = Setup::new(&h, &TransferFunction::Projection, Interpolation::Trilinear);
            let g = h.geometry();
            let dx0 = g.dx0();
            let lo = [0, 1, 2].map(|i| g.prob_lo[i] + 0.5 * dx0[i]);
            let hi = [0, 1, 2].map(|i| g.prob_hi[i] - 0.5 * dx0[i]);
            let mut rng = SplitMix::new(seed);
            for _ in 0..200 {
                let p = [0, 1, 2].map(|i| lo[i] + rng.unit() * (hi[i] - lo[i]));
                let q = [0, 1, 2].map(|i| lo[i] + rng.unit() * (hi[i] - lo[i]));
                let len = (0..3).map(|i| (q[i] - p[i]).powi(2)).sum::<f64>().sqrt();
                let d = [0, 1, 2].map(|i| (q[i] - p[i]) / len);
                for step in [0.5, 0.37] {
                    let mut counters = (0, 0);
                    let ray = cpu::integrate_ray(
                        &s.volume(),
                        &opts(Interpolation::Trilinear, step),
                        p,
                        d,
                        0.0,
                        len,
                        &mut counters,
                    );
                    let mid = [0, 1, 2].map(|i| 0.5 * (p[i] + q[i]));
                    let want = f(mid, 0) * len;
                    let got = ray.radiance[0] as f64;
                    assert!(
                        rel_err(got, want) <= 1e-5,
                        "{centering:?} seed {seed} step {step}: {got} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn halving_the_step_converges_to_a_fine_reference() {
    let tf = TransferFunction::Colormap(ColormapTf {
        opacity: Opacity::Linear {
            points: vec![[0.0, 0.0], [0.4, 0.1], [0.7, 1.0], [1.0, 0.3]],
        },
        opacity_scale: 8.0,
        ..ColormapTf::default()
    });
    for seed in 0..4u64 {
        let f: AnalyticFn = Arc::new(|x, _| (3.0 * x[0]).sin() * (2.0 * x[1]).cos() + x[2]);
        let h = hierarchy(seed, Centering::Cell, f);
        let s = Setup::new(&h, &tf, Interpolation::Trilinear);
        let frame = Camera::overview(h.geometry(), 40.0).frame(24, 24).unwrap();
        let render =
            |step| cpu::render(&s.volume(), &frame, &opts(Interpolation::Trilinear, step)).0;
        let reference = render(1.0 / 64.0);
        let err = |step: f64| -> f64 {
            let img = render(step);
            img.radiance()
                .iter()
                .zip(reference.radiance())
                .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs() as f64).sum::<f64>())
                .sum()
        };
        let errors: Vec<f64> = [2.0, 1.0, 0.5, 0.25].into_iter().map(err).collect();
        for w in errors.windows(2) {
            assert!(
                w[1] < w[0],
                "seed {seed}: errors {errors:?} must shrink with the step"
            );
        }
    }
}

#[test]
fn empty_space_skipping_does_not_change_the_image() {
    let tf = TransferFunction::Colormap(ColormapTf {
        opacity: Opacity::Linear {
            points: vec![[0.0, 0.0], [0.6, 0.0], [0.8, 1.0]],
        },
        opacity_scale: 5.0,
        ..ColormapTf::default()
    });
    // For the synthetic density: log-mapped, the thin half of the decades invisible.
    let log_tf = TransferFunction::Colormap(ColormapTf {
        scale: Scale::Log,
        opacity: Opacity::Linear {
            points: vec![[0.0, 0.0], [0.45, 0.0], [0.46, 1.0]],
        },
        opacity_scale: 5.0,
        ..ColormapTf::default()
    });
    let (mut skipped, mut taken, mut taken_without) = (0, 0, 0);
    // Random small hierarchies (whole blocks invisible), and the synthetic data1 preset
    // at both centerings, whose 32^3 root holds invisible runs inside visible blocks.
    let mut cases: Vec<(String, Hierarchy, &TransferFunction)> = (0..6u64)
        .map(|seed| {
            let f: AnalyticFn = Arc::new(|x, _| x[0] + 0.3 * x[1]);
            (
                format!("seed {seed}"),
                hierarchy(seed, Centering::Cell, f),
                &tf,
            )
        })
        .collect();
    for centering in [Centering::Cell, Centering::Vertex] {
        let synth = SynthOptions {
            centering,
            max_levels: Some(2),
            ..SynthOptions::default()
        };
        let h = Preset::Data1.generate(&synth).unwrap();
        cases.push((format!("data1 {centering:?}"), h, &log_tf));
    }
    for (name, h, tf) in &cases {
        let s = Setup::new(h, tf, Interpolation::Trilinear);
        let frame = Camera::overview(h.geometry(), 40.0).frame(20, 20).unwrap();
        let mut o = opts(Interpolation::Trilinear, 0.5);
        let (with, stats) = cpu::render(&s.volume(), &frame, &o);
        o.skip_empty = false;
        let (without, stats_without) = cpu::render(&s.volume(), &frame, &o);
        assert_eq!(with, without, "{name}");
        skipped += stats.skipped;
        taken += stats.samples;
        taken_without += stats_without.samples;
    }
    assert!(
        skipped > 0,
        "some runs inside blocks are invisible and skipped"
    );
    assert!(
        taken < taken_without,
        "skipping takes fewer samples: {taken} vs {taken_without}"
    );
}
