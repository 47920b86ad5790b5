//! The physical optical model (docs/design.md §6) against independent computations: filter fluxes
//! by a brute-force trapezoid over frequency, the colour trends a blackbody must show
//! (hotter is bluer, the Rayleigh–Jeans limit, red cold gas), the Rayleigh absorption
//! ratios, linearity in density, and finiteness over the whole temperature and density
//! range.

use amray::integrator::RayState;
use amray::optics::physical::{
    DEFAULT_FILTERS, FILTERS, Filter, PhysicalOptics, PhysicalTf, ln_filter_flux, normalised_fluxes,
};

const H: f64 = 6.626_070_15e-27;
const C: f64 = 2.997_924_58e10;
const K: f64 = 1.380_649e-16;

/// The filter's rows, parsed here rather than through the library.
fn rows(filter: &str) -> (Vec<f64>, Vec<f64>) {
    include_str!("../data/bessell1990_ubvri.csv")
        .lines()
        .filter_map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c.len() == 3 && c[0] == filter)
                .then(|| (c[1].parse::<f64>().unwrap(), c[2].parse::<f64>().unwrap()))
        })
        .unzip()
}

fn interp(x: &[f64], y: &[f64], v: f64) -> f64 {
    if v < x[0] || v > x[x.len() - 1] {
        return 0.0;
    }
    let i = (1..x.len()).find(|&i| x[i] >= v).unwrap_or(x.len() - 1);
    y[i - 1] + (v - x[i - 1]) / (x[i] - x[i - 1]) * (y[i] - y[i - 1])
}

/// `ln ∫ τ(ν) w(ν) dν` by the trapezoid rule with `n` points uniform in ν over the
/// filter's range, where `ln_w` gives `ln w(ν)`; summed relative to its largest term so
/// that cold temperatures do not underflow.
fn ln_trapezoid_nu(filter: Filter, n: usize, ln_w: impl Fn(f64) -> f64) -> f64 {
    let (l, t) = rows(filter.name());
    let (nu_lo, nu_hi) = (C / (l[l.len() - 1] * 1e-7), C / (l[0] * 1e-7));
    let h = (nu_hi - nu_lo) / (n - 1) as f64;
    let terms: Vec<f64> = (0..n)
        .map(|i| {
            let nu = nu_lo + i as f64 * h;
            let tau = interp(&l, &t, C / nu * 1e7);
            let end = if i == 0 || i == n - 1 { 0.5 } else { 1.0 };
            (end * h * tau).ln() + ln_w(nu)
        })
        .collect();
    let max = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    max + terms.iter().map(|l| (l - max).exp()).sum::<f64>().ln()
}

/// `ln B_ν(T)` written out independently of the library.
fn ln_planck(nu: f64, t: f64) -> f64 {
    let x = H * nu / (K * t);
    let ln_denominator = if x > 50.0 { x } else { x.exp_m1().ln() };
    (2.0 * H * nu * nu * nu / (C * C)).ln() - ln_denominator
}

#[test]
fn filter_fluxes_match_a_brute_force_trapezoid_over_frequency() {
    let mut worst: f64 = 0.0;
    for f in FILTERS {
        for t in [100.0, 300.0, 1e3, 3e3, 5800.0, 1e4, 1e5, 1e6, 1e7, 1e9] {
            let reference = ln_trapezoid_nu(f, 1_000_001, |nu| ln_planck(nu, t));
            let got = ln_filter_flux(f, t);
            // A difference of logarithms is the relative error of the flux.
            let rel = (got - reference).abs();
            worst = worst.max(rel);
            assert!(rel < 1e-6, "{f} at {t} K: ln F {got} vs {reference}");
        }
    }
    eprintln!("largest relative flux error against the trapezoid: {worst:e}");
}

#[test]
fn effective_wavelengths_are_the_mean_wavelengths() {
    // ∫λT dλ / ∫T dλ by a 2e5-point trapezoid in Python, and the textbook values.
    let hand = [
        (Filter::U, 360.5071, 360.0),
        (Filter::B, 441.3084, 440.0),
        (Filter::V, 551.2104, 550.0),
        (Filter::R, 659.4720, 650.0),
        (Filter::I, 805.9882, 800.0),
    ];
    for (f, mean, rough) in hand {
        let l = f.effective_wavelength_nm();
        assert!((l - mean).abs() < 1e-3, "{f}: {l}");
        assert!((l - rough).abs() < 10.0, "{f}: {l}");
    }
}

#[test]
fn hotter_is_bluer() {
    let mut last = 0.0;
    for i in 0..=600 {
        let t = 10f64.powf(2.0 + i as f64 * 0.01);
        let [r, _, b] = normalised_fluxes(DEFAULT_FILTERS, t);
        let ratio = b / r;
        assert!(ratio > last, "F_B/F_R {ratio} at {t} K after {last}");
        last = ratio;
    }
    // The compiled table follows (within its f32 interpolation).
    let o = PhysicalOptics::compile(&PhysicalTf::default(), 1.0, 1.0).unwrap();
    let mut last = 0.0;
    for i in 0..=600 {
        let c = o.colours().lookup(2.0 + i as f32 * 0.01);
        let ratio = c[2] / c[0];
        assert!(
            ratio >= last,
            "table F_B/F_R {ratio} at 10^{} K",
            2.0 + i as f32 * 0.01
        );
        last = ratio;
    }
}

#[test]
fn the_hot_limit_is_rayleigh_jeans() {
    // B_ν → 2ν²kT/c²: the ratios approach those of ∫τ ν² dν.
    let ln_rj: Vec<f64> = FILTERS
        .iter()
        .map(|&f| ln_trapezoid_nu(f, 200_001, |nu| 2.0 * nu.ln()))
        .collect();
    let error_at = |t: f64| {
        let ln_f: Vec<f64> = FILTERS.iter().map(|&f| ln_filter_flux(f, t)).collect();
        (0..5)
            .map(|i| ((ln_f[i] - ln_f[1]) - (ln_rj[i] - ln_rj[1])).abs())
            .fold(0.0, f64::max)
    };
    let (e7, e9) = (error_at(1e7), error_at(1e9));
    assert!(e9 < 1e-3, "ratio error at 1e9 K: {e9}");
    assert!(e9 < e7 / 10.0, "approach: {e7} at 1e7 K, {e9} at 1e9 K");
}

#[test]
fn cold_gas_is_red() {
    for i in 0..=330 {
        let t = 10f64.powf(i as f64 * 0.01);
        let [r, v, b] = [Filter::R, Filter::V, Filter::B].map(|f| ln_filter_flux(f, t));
        assert!(b < v && v < r, "{t} K: ln F B {b} V {v} R {r}");
        let n = normalised_fluxes(DEFAULT_FILTERS, t);
        assert_eq!(n[0], 1.0, "{t} K");
        // Below ~20 K the ratios underflow f64 to exactly 0 (e^-700); above, strict.
        if t >= 20.0 {
            assert!(n[2] < n[1] && n[1] < n[0], "{t} K: {n:?}");
        }
    }
}

#[test]
fn extinction_ratios_are_rayleigh() {
    for filters in [DEFAULT_FILTERS, [Filter::I, Filter::U, Filter::V]] {
        let tf = PhysicalTf {
            filters,
            absorption_scale: 2.0,
            table_size: 16,
            ..PhysicalTf::default()
        };
        let o = PhysicalOptics::compile(&tf, 4.0, 1.0).unwrap();
        let s = o.eval(3.0, 4.0);
        // κ_i at ρ = ρ_ref, L = 1 is absorption_scale (λ_B/λ_i)⁴, mean wavelengths from above.
        let lambda = |f: Filter| -> f64 {
            match f {
                Filter::U => 360.5071,
                Filter::B => 441.3084,
                Filter::V => 551.2104,
                Filter::R => 659.4720,
                Filter::I => 805.9882,
            }
        };
        for c in 0..3 {
            let expect = 2.0 * (lambda(Filter::B) / lambda(filters[c])).powi(4);
            let got = s.extinction[c] as f64;
            assert!(
                (got / expect - 1.0).abs() < 1e-5,
                "{filters:?} {c}: {got} vs {expect}"
            );
        }
    }
}

#[test]
fn emission_and_extinction_are_linear_in_density() {
    let tf = PhysicalTf {
        emission_scale: 5.0,
        absorption_scale: 0.3,
        ..PhysicalTf::default()
    };
    let o = PhysicalOptics::compile(&tf, 100.0, 2.0).unwrap();
    for log_t in [1.0, 3.5, 4.0, 6.2] {
        let base = o.eval(log_t, 1.0);
        for rho in [0.0f32, 0.25, 3.0, 100.0, 1e6] {
            let s = o.eval(log_t, rho);
            for c in 0..3 {
                let (e, k) = (base.emission[c] * rho, base.extinction[c] * rho);
                assert!((s.emission[c] - e).abs() <= 1e-6 * e, "{log_t} {rho}");
                assert!((s.extinction[c] - k).abs() <= 1e-6 * k, "{log_t} {rho}");
            }
        }
        // ε at ρ_ref is emission_scale F̂ / L, F̂ from the table (the interpolation costs
        // under 1e-4 with the default 1024 entries over nine decades).
        let at_ref = o.eval(log_t, 100.0);
        let table = o.colours().lookup(log_t);
        let exact = normalised_fluxes(DEFAULT_FILTERS, 10f64.powf(log_t as f64));
        for c in 0..3 {
            assert!(
                (at_ref.emission[c] - 2.5 * table[c]).abs() < 1e-6,
                "{log_t} {c}"
            );
            assert!((table[c] as f64 - exact[c]).abs() < 1e-4, "{log_t} {c}");
        }
    }
}

#[test]
fn nothing_is_nan_or_infinite() {
    for i in 0..=900 {
        let t = 10f64.powf(i as f64 * 0.01);
        let n = normalised_fluxes(DEFAULT_FILTERS, t);
        assert!(n.iter().all(|v| (0.0..=1.0).contains(v)), "{t} K: {n:?}");
        assert_eq!(n.iter().copied().fold(0.0, f64::max), 1.0, "{t} K");
        for f in FILTERS {
            assert!(ln_filter_flux(f, t).is_finite(), "{f} at {t} K");
        }
    }
    let settings = [
        PhysicalTf::default(),
        PhysicalTf {
            emission_scale: 1e6,
            absorption_scale: 1e6,
            density_ref: Some(1e-20),
            ..PhysicalTf::default()
        },
        PhysicalTf {
            emission_scale: 0.0,
            absorption_scale: 0.0,
            density_ref: Some(1e30),
            ..PhysicalTf::default()
        },
    ];
    let temperatures = [f32::NAN, -1.0, 0.0, 0.5, 1.0, 2.0, 4.2, 6.0, 8.9, 9.0, 12.0];
    let densities = [
        0.0f32,
        1e-30,
        1e-3,
        1.0,
        1e10,
        1e20,
        1e30,
        f32::MAX,
        f32::INFINITY,
    ];
    for tf in &settings {
        let o = PhysicalOptics::compile(tf, 1.0, 1.0).unwrap();
        for &log_t in &temperatures {
            for &rho in &densities {
                let s = o.eval(log_t, rho);
                assert!(
                    s.emission
                        .iter()
                        .chain(&s.extinction)
                        .all(|v| v.is_finite() && *v >= 0.0),
                    "{tf:?} 10^{log_t} K, rho {rho}: {s:?}"
                );
                // And a ray through a hundred such segments stays finite.
                let mut ray = RayState::default();
                for _ in 0..100 {
                    ray.segment(&s, 0.01);
                }
                assert!(
                    ray.radiance
                        .iter()
                        .chain(&ray.transmittance)
                        .all(|v| v.is_finite()),
                    "{tf:?} 10^{log_t} K, rho {rho}: {ray:?}"
                );
            }
        }
    }
}

#[test]
fn zero_absorption_is_transparent_and_absorption_reddens() {
    // A slab of cold absorbing gas in front of white light: the B channel loses most.
    let tf = |absorption_scale| PhysicalTf {
        emission_scale: 0.0,
        absorption_scale,
        ..PhysicalTf::default()
    };
    let mut last = 1.0;
    for a in [0.0, 0.5, 1.0, 2.0, 4.0] {
        let o = PhysicalOptics::compile(&tf(a), 1.0, 1.0).unwrap();
        let mut ray = RayState::default();
        ray.segment(&o.eval(2.0, 1.0), 1.0);
        let [r, _, b] = ray.transmittance;
        if a == 0.0 {
            assert_eq!(ray.transmittance, [1.0; 3]);
        }
        // T_i = exp(-κ_i L) with κ_B = a.
        assert!((b - (-a as f32).exp()).abs() < 1e-6, "{a}: {b}");
        assert!(b / r <= last, "{a}: B/R {} after {last}", b / r);
        last = b / r;
    }
    assert!(last < 0.1, "{last}");
}
