//! Blackbody radiation through a filter: the Planck function `B_ν(T)` in CGS units and
//! the filter fluxes `F_i(T) = ∫ τ_i(ν) B_ν(T) dν` (paper §5.1), computed in log space so
//! that every temperature from 1 K to 1e9 K gives finite, accurate colour ratios.
//!
//! The flux integral is taken over wavelength, where the transmission is tabulated:
//! with `ν = c/λ` and `dν = c/λ² dλ`, `F = ∫ τ(λ) B_λ(T) dλ` with
//! `B_λ = 2hc²/λ⁵ / (exp(hc/λkT) − 1)`. On each interval between the table's rows `τ` is
//! linear and `B_λ` smooth, so an 8-point Gauss–Legendre rule there is accurate to
//! rounding — provided the Wien factor `exp(−hc/λkT)` does not vary by more than `e²`
//! across it. Cold temperatures make it vary enormously (by `e^940` across R's last
//! interval at 1 K), so each interval is split until it varies by at most `e²` per piece.
//! The sum is accumulated as a log-sum-exp: at 1 K `B_λ` is `e^−50000` and underflows
//! f64, but `ln F` does not, and only ratios of fluxes matter for colour.

use super::Filter;

/// Planck's constant h in erg s (CODATA 2018, exact).
pub const PLANCK_H: f64 = 6.626_070_15e-27;
/// The speed of light c in cm/s (exact).
pub const SPEED_OF_LIGHT: f64 = 2.997_924_58e10;
/// Boltzmann's constant k in erg/K (CODATA 2018, exact).
pub const BOLTZMANN_K: f64 = 1.380_649e-16;

/// Centimetres per nanometre.
const CM_PER_NM: f64 = 1e-7;

/// Gauss–Legendre nodes on [−1, 1] (the positive half; the rule is symmetric) and weights.
const GL_NODES: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_WEIGHTS: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// The largest change of `hc/λkT` allowed across one quadrature piece.
const MAX_EXPONENT_STEP: f64 = 2.0;

/// `ln(eˣ − 1)` for `x > 0` without overflow (large `x`) or cancellation (small `x`).
fn ln_expm1(x: f64) -> f64 {
    if x > 30.0 {
        // eˣ − 1 = eˣ (1 − e⁻ˣ); the correction is below 1e-13 here.
        x + (-(-x).exp()).ln_1p()
    } else {
        x.exp_m1().ln()
    }
}

/// The Planck function `B_ν(T) = 2hν³/c² / (exp(hν/kT) − 1)` in
/// erg s⁻¹ cm⁻² Hz⁻¹ sr⁻¹, for frequency `nu_hz` (Hz) and temperature `t_kelvin` (K).
/// Underflows to 0 where `hν/kT` exceeds about 700; see [`ln_planck_nu`].
pub fn planck_nu(nu_hz: f64, t_kelvin: f64) -> f64 {
    ln_planck_nu(nu_hz, t_kelvin).exp()
}

/// `ln B_ν(T)`, finite for every positive frequency and temperature.
pub fn ln_planck_nu(nu_hz: f64, t_kelvin: f64) -> f64 {
    let x = PLANCK_H * nu_hz / (BOLTZMANN_K * t_kelvin);
    (2.0 * PLANCK_H / (SPEED_OF_LIGHT * SPEED_OF_LIGHT)).ln() + 3.0 * nu_hz.ln() - ln_expm1(x)
}

/// Running `ln Σ eˡ`: a maximum and the sum of `e^(l − max)`, so no term overflows.
#[derive(Clone, Copy)]
struct LogSum {
    max: f64,
    sum: f64,
}

impl LogSum {
    const EMPTY: LogSum = LogSum {
        max: f64::NEG_INFINITY,
        sum: 0.0,
    };

    fn add(&mut self, l: f64) {
        if l <= self.max {
            self.sum += (l - self.max).exp();
        } else {
            self.sum = self.sum * (self.max - l).exp() + 1.0;
            self.max = l;
        }
    }

    fn ln(self) -> f64 {
        if self.sum > 0.0 {
            self.max + self.sum.ln()
        } else {
            f64::NEG_INFINITY
        }
    }
}

/// `ln F` for filter `filter` at temperature `t_kelvin` (K), with
/// `F = ∫ τ(ν) B_ν(T) dν` in erg s⁻¹ cm⁻² sr⁻¹ (τ is the relative transmission, peak 1).
/// Finite for every temperature in (0, ∞); `−∞` for `T ≤ 0` or NaN (no emission).
pub fn ln_filter_flux(filter: Filter, t_kelvin: f64) -> f64 {
    if t_kelvin.is_nan() || t_kelvin <= 0.0 {
        return f64::NEG_INFINITY;
    }
    let curve = filter.curve();
    // x(λ) = hc/(λkT) = x_scale / λ_nm.
    let x_scale = PLANCK_H * SPEED_OF_LIGHT / (BOLTZMANN_K * t_kelvin * CM_PER_NM);
    let ln_2hc2 = (2.0 * PLANCK_H * SPEED_OF_LIGHT * SPEED_OF_LIGHT).ln();
    let mut total = LogSum::EMPTY;
    let (l, tau) = (&curve.lambda_nm, &curve.transmission);
    for i in 0..l.len() - 1 {
        let (a, b, ta, tb) = (l[i], l[i + 1], tau[i], tau[i + 1]);
        if ta == 0.0 && tb == 0.0 {
            continue;
        }
        let dx = x_scale * (1.0 / a - 1.0 / b);
        let pieces = (dx / MAX_EXPONENT_STEP).ceil().clamp(1.0, 1e9) as usize;
        let h = (b - a) / pieces as f64;
        for p in 0..pieces {
            let mid = a + (p as f64 + 0.5) * h;
            let half = 0.5 * h;
            for (node, w) in GL_NODES.iter().zip(GL_WEIGHTS) {
                for lambda in [mid - half * node, mid + half * node] {
                    let t = ta + (lambda - a) / (b - a) * (tb - ta);
                    if t <= 0.0 {
                        continue;
                    }
                    // ln(w h τ B_λ dλ/dλ_nm), B_λ per cm of wavelength: dλ_cm = 1e-7 dλ_nm.
                    let lambda_cm = lambda * CM_PER_NM;
                    let ln_b = ln_2hc2 - 5.0 * lambda_cm.ln() - ln_expm1(x_scale / lambda);
                    total.add((w * half * CM_PER_NM * t).ln() + ln_b);
                }
            }
        }
    }
    total.ln()
}

/// The flux `F` of [`ln_filter_flux`] itself; underflows to 0 below about 300 K in U.
pub fn filter_flux(filter: Filter, t_kelvin: f64) -> f64 {
    ln_filter_flux(filter, t_kelvin).exp()
}

/// The normalised fluxes `F̂_i = F_i / max_j F_j` of three filters at `t_kelvin`: the
/// largest is exactly 1, none is NaN; all are 0 for `T ≤ 0` or NaN.
pub fn normalised_fluxes(filters: [Filter; 3], t_kelvin: f64) -> [f64; 3] {
    let ln_f = filters.map(|f| ln_filter_flux(f, t_kelvin));
    let max = ln_f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if max == f64::NEG_INFINITY {
        return [0.0; 3];
    }
    ln_f.map(|l| (l - max).exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ln_expm1_is_continuous_and_accurate() {
        for x in [1e-300, 1e-12, 1e-3, 1.0, 29.999, 30.001, 700.0, 1e6] {
            let v = ln_expm1(x);
            assert!(v.is_finite(), "{x}");
            if x < 700.0 {
                let direct = x.exp_m1().ln();
                assert!((v - direct).abs() <= 1e-13 * direct.abs().max(1.0), "{x}");
            }
        }
        assert_eq!(ln_expm1(1e6), 1e6);
    }

    #[test]
    fn planck_peaks_where_wien_says() {
        // B_ν peaks at hν/kT = 2.821439...: compare neighbours.
        let t = 5800.0;
        let nu = 2.821_439_372_122_078_9 * BOLTZMANN_K * t / PLANCK_H;
        let b = planck_nu(nu, t);
        assert!(b > planck_nu(nu * 1.001, t) && b > planck_nu(nu * 0.999, t));
        // Rayleigh–Jeans: B_ν → 2ν²kT/c² as hν ≪ kT.
        let (nu, t) = (1e9, 1e6);
        let rj = 2.0 * nu * nu * BOLTZMANN_K * t / (SPEED_OF_LIGHT * SPEED_OF_LIGHT);
        assert!((planck_nu(nu, t) / rj - 1.0).abs() < 1e-6);
    }

    #[test]
    fn log_sum_matches_a_direct_sum() {
        let mut s = LogSum::EMPTY;
        for l in [0.5f64, -3.0, 2.0, 1.0] {
            s.add(l);
        }
        let direct = [0.5f64, -3.0, 2.0, 1.0]
            .iter()
            .map(|l| l.exp())
            .sum::<f64>();
        assert!((s.ln() - direct.ln()).abs() < 1e-14);
        assert_eq!(LogSum::EMPTY.ln(), f64::NEG_INFINITY);
    }

    #[test]
    fn bad_temperatures_emit_nothing() {
        assert_eq!(ln_filter_flux(Filter::V, 0.0), f64::NEG_INFINITY);
        assert_eq!(normalised_fluxes([Filter::R; 3], f64::NAN), [0.0; 3]);
        assert_eq!(normalised_fluxes([Filter::R; 3], -5.0), [0.0; 3]);
    }
}
