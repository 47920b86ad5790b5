//! The physical transfer function through the CPU renderer (docs/design.md §6): zero absorption
//! gives exactly the emission-only image (the density's line integral coloured by the
//! blackbody), absorption reddens transmitted light monotonically, and a uniform slab
//! transmits exp(-κ_i L) in every channel.

use std::sync::Arc;

use amray::camera::{Axis, Camera};
use amray::optics::physical::{DEFAULT_FILTERS, PhysicalTf, normalised_fluxes, rayleigh_weights};
use amray::optics::{Optics, TransferFunction};
use amray::render::{CpuRenderer, Interpolation, RenderOptions};
use amray::testing::{AnalyticFn, analytic_hierarchy, random_desc};
use amray::{Centering, Hierarchy};

/// A random hierarchy (mixed ratios) with a density and a temperature field.
fn hierarchy(seed: u64, density: AnalyticFn, temperature: AnalyticFn) -> Hierarchy {
    let mut d = random_desc(seed, 3, Centering::Cell);
    d.fields = vec!["density".into(), "temperature".into()];
    analytic_hierarchy(d, vec![density, temperature]).unwrap()
}

fn physical(emission_scale: f64, absorption_scale: f64) -> TransferFunction {
    TransferFunction::Physical(PhysicalTf {
        emission_scale,
        absorption_scale,
        density_ref: Some(2.0),
        ..PhysicalTf::default()
    })
}

fn opts(interpolation: Interpolation) -> RenderOptions {
    RenderOptions {
        interpolation,
        termination: 1.0,
        ..RenderOptions::default()
    }
}

#[test]
fn zero_absorption_is_the_coloured_line_integral_of_density() {
    // Constant temperature: every channel is F̂_i(T) E/(ρ_ref L) times the projection,
    // with F̂ as the optics tabulate it (the table itself is tested against the exact
    // fluxes in optics_physical.rs; here it must agree with them to its own accuracy).
    let t = 5800.0;
    let exact = normalised_fluxes(DEFAULT_FILTERS, t);
    for seed in 0..4u64 {
        let h = hierarchy(
            seed,
            Arc::new(|x, _| 1.0 + x[0] + 0.5 * x[1]),
            Arc::new(move |_, _| t),
        );
        let len = h.geometry().extent().into_iter().fold(0.0, f64::max);
        let r = CpuRenderer::new(&h, "density").unwrap();
        for interp in [Interpolation::Nearest, Interpolation::Trilinear] {
            let cam = Camera::overview(h.geometry(), 40.0);
            let phys = r.optics(&physical(3.0, 0.0)).unwrap();
            let Optics::Physical(p) = &phys else {
                panic!("physical optics expected")
            };
            let colour = p.colours().lookup((t as f32).log10()).map(f64::from);
            for c in 0..3 {
                assert!(
                    (colour[c] - exact[c]).abs() < 1e-4,
                    "{colour:?} vs {exact:?}"
                );
            }
            let proj = r.optics(&TransferFunction::Projection).unwrap();
            let (img, _) = r.render(&cam, 24, 24, &phys, &opts(interp)).unwrap();
            let (line, _) = r.render(&cam, 24, 24, &proj, &opts(interp)).unwrap();
            for (p, l) in img.radiance().iter().zip(line.radiance()) {
                for c in 0..3 {
                    let want = colour[c] * 3.0 / (2.0 * len) * l[c] as f64;
                    let got = p[c] as f64;
                    assert!(
                        (got - want).abs() <= 2e-5 * want.abs().max(1e-3),
                        "seed {seed} {interp:?} channel {c}: {got} vs {want}"
                    );
                }
            }
            assert!(img.transmittance().iter().all(|t| *t == [1.0; 3]));
        }
    }
}

#[test]
fn a_uniform_slab_transmits_exp_minus_kappa_length_per_channel() {
    let w = rayleigh_weights(DEFAULT_FILTERS);
    for seed in 0..4u64 {
        let h = hierarchy(seed, Arc::new(|_, _| 2.0), Arc::new(|_, _| 100.0));
        let g = h.geometry();
        let len = g.extent().into_iter().fold(0.0, f64::max);
        let depth = g.extent()[2];
        let r = CpuRenderer::new(&h, "density").unwrap();
        let a = 1.5;
        let optics = r.optics(&physical(0.0, a)).unwrap();
        let cam = Camera::axis_view(Axis::Z, g);
        let height = Camera::axis_view_height(Axis::Z, g, 16);
        for step in [0.3, 0.5, 1.7] {
            let o = RenderOptions {
                step,
                ..opts(Interpolation::Trilinear)
            };
            let (img, _) = r.render(&cam, 16, height, &optics, &o).unwrap();
            for t in img.transmittance() {
                for c in 0..3 {
                    // κ_i = a w_i (ρ/ρ_ref) / L with ρ = ρ_ref.
                    let want = (-a * w[c] / len * depth).exp();
                    assert!(
                        (t[c] as f64 - want).abs() <= 1e-5,
                        "seed {seed} step {step} channel {c}: {} vs {want}",
                        t[c]
                    );
                }
            }
        }
    }
}

#[test]
fn more_absorption_reddens_the_background_monotonically() {
    let h = hierarchy(
        3,
        Arc::new(|x, _| 0.5 + x[0] * x[1]),
        Arc::new(|x, _| 300.0 + 1e4 * x[2]),
    );
    let r = CpuRenderer::new(&h, "density").unwrap();
    let cam = Camera::overview(h.geometry(), 30.0);
    let mut last = 1.0f64;
    for a in [0.25, 0.5, 1.0, 2.0, 4.0] {
        let optics = r.optics(&physical(1.0, a)).unwrap();
        let (img, _) = r
            .render(&cam, 8, 8, &optics, &opts(Interpolation::Trilinear))
            .unwrap();
        // The centre pixel's ray crosses the domain: background seen through it.
        let t = img.pixel_transmittance(4, 4);
        let blue_over_red = t[2] as f64 / t[0] as f64;
        assert!(
            blue_over_red < last,
            "scale {a}: B/R {blue_over_red} after {last}"
        );
        last = blue_over_red;
    }
}

#[test]
fn a_missing_field_lists_the_fields_that_exist() {
    let h = hierarchy(1, Arc::new(|_, _| 1.0), Arc::new(|_, _| 1.0));
    let r = CpuRenderer::new(&h, "density").unwrap();
    let tf = TransferFunction::Physical(PhysicalTf {
        temperature_field: "Temperature".into(),
        ..PhysicalTf::default()
    });
    let e = r.optics(&tf).unwrap_err().to_string();
    assert!(
        e.contains("Temperature") && e.contains("density") && e.contains("temperature"),
        "{e}"
    );
}
