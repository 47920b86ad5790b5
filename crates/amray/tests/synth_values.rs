//! Field values of the synthetic hierarchy: exact point samples of the analytic model
//! at the documented sample positions, for both centerings, and the physics they show
//! (hot bubble, cold far gas, a wide density range).

use amray::synth::{Model, Preset, SynthOptions, T_COLD, T_HOT, sample_position};
use amray::{Centering, Hierarchy};

/// Every sample of patch `p` on level `l`, with its physical position.
fn samples(h: &Hierarchy, l: usize, p: usize, field: &str) -> Vec<([f64; 3], f32)> {
    let lev = &h.levels()[l];
    let bx = lev.patches()[p].bx;
    let dims = h.centering().sample_dims(&bx);
    let values = h.read_field(l, p, field).unwrap();
    assert_eq!(values.len() as i64, dims.iter().product::<i64>());
    let mut out = Vec::with_capacity(values.len());
    let mut n = 0;
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                let idx = [bx.lo[0] + i, bx.lo[1] + j, bx.lo[2] + k];
                let pos = sample_position(h.geometry().prob_lo, lev.dx(), h.centering(), idx);
                out.push((pos, values[n]));
                n += 1;
            }
        }
    }
    out
}

fn check_exact(centering: Centering) {
    let opts = SynthOptions {
        centering,
        ..SynthOptions::default()
    };
    let h = Preset::Data1.generate(&opts).unwrap();
    let model = Model::new(opts.seed);
    for (l, lev) in h.levels().iter().enumerate() {
        let n = lev.patches().len();
        for p in [0, n / 2, n - 1] {
            for (pos, v) in samples(&h, l, p, "density") {
                assert_eq!(
                    v,
                    model.density(pos) as f32,
                    "level {l} patch {p} at {pos:?}"
                );
            }
            for (pos, v) in samples(&h, l, p, "temperature") {
                assert_eq!(
                    v,
                    model.temperature(pos) as f32,
                    "level {l} patch {p} at {pos:?}"
                );
            }
            assert!(
                h.read_field(l, p, "level")
                    .unwrap()
                    .iter()
                    .all(|&v| v == l as f32)
            );
        }
    }
}

#[test]
fn cell_values_are_the_model_at_cell_centres() {
    check_exact(Centering::Cell);
    // The documented position formula, written out once.
    let h = Preset::Data1.generate(&SynthOptions::default()).unwrap();
    let dx = h.levels()[2].dx();
    assert_eq!(dx, [1.0 / 128.0; 3]);
    let p = sample_position([0.0; 3], dx, Centering::Cell, [3, 4, 5]);
    assert_eq!(p, [3.5 / 128.0, 4.5 / 128.0, 5.5 / 128.0]);
}

#[test]
fn vertex_values_are_the_model_at_cell_corners() {
    check_exact(Centering::Vertex);
    let opts = SynthOptions {
        centering: Centering::Vertex,
        ..SynthOptions::default()
    };
    let h = Preset::Data1.generate(&opts).unwrap();
    let root = h.read_field(0, 0, "density").unwrap();
    assert_eq!(root.len(), 33 * 33 * 33);
    // The first sample is the domain's corner itself.
    assert_eq!(root[0], Model::new(opts.seed).density([0.0; 3]) as f32);
}

#[test]
fn hot_bubble_cold_far_gas() {
    let opts = SynthOptions::default();
    let h = Preset::Data1.generate(&opts).unwrap();
    let model = Model::new(opts.seed);
    let c = model.centre();
    let r_bubble = model.bubble_radius();
    let (mut inside, mut far) = (0, 0);
    for (l, lev) in h.levels().iter().enumerate() {
        for p in 0..lev.patches().len() {
            for (pos, t) in samples(&h, l, p, "temperature") {
                let r = (0..3).map(|a| (pos[a] - c[a]).powi(2)).sum::<f64>().sqrt();
                // The front ripples and lags in the filaments' shadows: well inside
                // is within a third of its mean radius.
                if r < 0.33 * r_bubble {
                    inside += 1;
                    assert!((t as f64 / T_HOT - 1.0).abs() < 0.01, "{t} K at r = {r}");
                } else if r > 2.0 * r_bubble {
                    far += 1;
                    assert!((t as f64 / T_COLD - 1.0).abs() < 0.01, "{t} K at r = {r}");
                }
            }
        }
    }
    assert!(inside > 500 && far > 10_000, "{inside} {far}");
}

#[test]
fn fields_are_finite_with_a_wide_density_range() {
    let h = Preset::Data2.generate(&SynthOptions::default()).unwrap();
    h.validate_data().unwrap();
    let rho = h.field_stats(h.field_index("density").unwrap()).unwrap();
    assert!(rho.min > 0.0 && rho.max / rho.min > 1e5, "{rho:?}");
    let t = h
        .field_stats(h.field_index("temperature").unwrap())
        .unwrap();
    assert!(t.min >= T_COLD * 0.999 && t.max <= T_HOT * 1.001, "{t:?}");
    assert!(t.max > 0.99 * T_HOT);
    let level = h.field_stats(h.field_index("level").unwrap()).unwrap();
    assert_eq!((level.min, level.max), (0.0, (h.levels().len() - 1) as f64));
}

#[test]
fn the_shell_is_dense_and_warm() {
    // Along a ray from the star the temperature falls from the bubble's to the cold
    // gas's, and just outside the front the shell is denser than on either side.
    let model = Model::new(SynthOptions::default().seed);
    let c = model.centre();
    let dir = [0.6, -0.48, 0.64];
    let at = |r: f64| [0, 1, 2].map(|a| c[a] + r * dir[a]);
    let rs: Vec<f64> = (0..400).map(|i| 0.05 + i as f64 * 0.0005).collect();
    let t: Vec<f64> = rs.iter().map(|&r| model.temperature(at(r))).collect();
    let front = rs[t.iter().position(|&t| t < 0.5 * (T_HOT + T_COLD)).unwrap()];
    let rho_peak = rs
        .iter()
        .filter(|&&r| r > front && r < front + 0.04)
        .map(|&r| model.density(at(r)))
        .fold(0.0, f64::max);
    let rho_out = model.density(at(front + 0.06));
    assert!(rho_peak > 2.0 * rho_out, "{rho_peak} {rho_out}");
    let t_shell = model.temperature(at(front + 0.012));
    assert!(t_shell > 5.0 * T_COLD && t_shell < T_HOT, "{t_shell}");
}
