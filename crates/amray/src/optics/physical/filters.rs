//! The Johnson–Cousins UBVRI passbands of Bessell (1990, PASP 102, 1181, Table 2),
//! shipped inside the library as a CSV table, parsed once, and interpolated linearly in
//! wavelength (zero outside each filter's table).

use std::str::FromStr;
use std::sync::LazyLock;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The Bessell (1990) table: `filter,wavelength_nm,transmission` rows.
const BESSELL_1990_CSV: &str = include_str!("../../../data/bessell1990_ubvri.csv");

/// A photometric passband. Serialised as its letter ("U", "B", "V", "R", "I").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Filter {
    /// Ultraviolet, around 360 nm.
    U,
    /// Blue, around 440 nm.
    B,
    /// Visual (green), around 550 nm.
    V,
    /// Red (Cousins), around 660 nm.
    R,
    /// Near infrared (Cousins), around 800 nm.
    I,
}

/// The filters, bluest first.
pub const FILTERS: [Filter; 5] = [Filter::U, Filter::B, Filter::V, Filter::R, Filter::I];

/// The (R, G, B) channel filters of the paper (Kähler et al. 2006, §5.1): R, V and B.
pub const DEFAULT_FILTERS: [Filter; 3] = [Filter::R, Filter::V, Filter::B];

/// One filter's transmission curve: knots sorted by wavelength.
#[derive(Debug)]
pub(super) struct Curve {
    /// Wavelengths in nm, strictly increasing.
    pub(super) lambda_nm: Vec<f64>,
    /// Relative transmission at each knot (peak 1).
    pub(super) transmission: Vec<f64>,
    /// Mean wavelength `∫λT dλ / ∫T dλ` in nm.
    effective_nm: f64,
}

/// The five curves, indexed like [`FILTERS`]; parsed on first use. The table is part of
/// the library, so a malformed one is a bug caught by the tests, not a user error.
static CURVES: LazyLock<[Curve; 5]> = LazyLock::new(|| {
    parse(BESSELL_1990_CSV).unwrap_or_else(|e| panic!("bundled Bessell table: {e}"))
});

fn parse(csv: &str) -> std::result::Result<[Curve; 5], String> {
    let mut knots: [Vec<(f64, f64)>; 5] = Default::default();
    for (n, line) in csv.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("filter,") {
            continue;
        }
        let bad = || format!("line {}: expected filter,wavelength_nm,transmission", n + 1);
        let mut cols = line.split(',');
        let (Some(f), Some(l), Some(t), None) =
            (cols.next(), cols.next(), cols.next(), cols.next())
        else {
            return Err(bad());
        };
        let f: Filter = f.trim().parse().map_err(|_| bad())?;
        let l: f64 = l.trim().parse().map_err(|_| bad())?;
        let t: f64 = t.trim().parse().map_err(|_| bad())?;
        knots[f.index()].push((l, t));
    }
    let mut curves = Vec::with_capacity(5);
    for (f, k) in FILTERS.iter().zip(knots) {
        if k.len() < 2 || k.windows(2).any(|w| w[1].0 <= w[0].0) {
            return Err(format!(
                "filter {f}: needs 2+ knots in increasing wavelength"
            ));
        }
        let (lambda_nm, transmission): (Vec<f64>, Vec<f64>) = k.into_iter().unzip();
        let effective_nm = mean_wavelength(&lambda_nm, &transmission);
        curves.push(Curve {
            lambda_nm,
            transmission,
            effective_nm,
        });
    }
    Ok(curves.try_into().expect("five filters"))
}

/// `∫λT dλ / ∫T dλ`, exact for a piecewise-linear `T`: on a segment from `(a, p)` to
/// `(b, q)`, `∫T = h(p+q)/2` and `∫λT = h(a(2p+q) + b(p+2q))/6` with `h = b − a`.
fn mean_wavelength(lambda: &[f64], t: &[f64]) -> f64 {
    let (mut m0, mut m1) = (0.0, 0.0);
    for i in 0..lambda.len() - 1 {
        let (a, b, p, q) = (lambda[i], lambda[i + 1], t[i], t[i + 1]);
        let h = b - a;
        m0 += h * (p + q) / 2.0;
        m1 += h * (a * (2.0 * p + q) + b * (p + 2.0 * q)) / 6.0;
    }
    m1 / m0
}

impl Filter {
    fn index(self) -> usize {
        self as usize
    }

    pub(super) fn curve(self) -> &'static Curve {
        &CURVES[self.index()]
    }

    /// The filter's letter.
    pub fn name(self) -> &'static str {
        ["U", "B", "V", "R", "I"][self.index()]
    }

    /// Relative transmission (peak 1) at wavelength `lambda_nm` (nm): linear between
    /// the table's rows, zero outside them.
    pub fn transmission(self, lambda_nm: f64) -> f64 {
        let c = self.curve();
        let l = &c.lambda_nm;
        // Also rejects NaN: every comparison with it is false.
        if !(lambda_nm >= l[0] && lambda_nm <= l[l.len() - 1]) {
            return 0.0;
        }
        let i = l.partition_point(|&x| x <= lambda_nm).clamp(1, l.len() - 1) - 1;
        let f = (lambda_nm - l[i]) / (l[i + 1] - l[i]);
        c.transmission[i] + f * (c.transmission[i + 1] - c.transmission[i])
    }

    /// The wavelength range (nm) outside which the transmission is zero.
    pub fn range_nm(self) -> [f64; 2] {
        let l = &self.curve().lambda_nm;
        [l[0], l[l.len() - 1]]
    }

    /// The effective wavelength in nm, defined as the transmission-weighted **mean**
    /// wavelength `λ_eff = ∫λ T(λ) dλ / ∫T(λ) dλ` (computed exactly for the
    /// piecewise-linear curve): U 360.5, B 441.3, V 551.2, R 659.5, I 806.0.
    pub fn effective_wavelength_nm(self) -> f64 {
        self.curve().effective_nm
    }
}

impl std::fmt::Display for Filter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Filter {
    type Err = Error;

    /// A filter by its letter, either case.
    fn from_str(s: &str) -> Result<Filter> {
        FILTERS
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| Error::UnknownName {
                kind: "filter",
                name: s.to_string(),
                choices: FILTERS.iter().map(|f| f.name().to_string()).collect(),
            })
    }
}

/// Parse three comma-separated filter letters for the (R, G, B) channels, e.g. `"R,V,B"`.
pub fn parse_filters(s: &str) -> Result<[Filter; 3]> {
    let parts: Vec<&str> = s.split(',').collect();
    let [r, g, b] = parts[..] else {
        return Err(Error::InvalidScene {
            what: format!(
                "filters {s:?}: need three comma-separated filter letters for R,G,B, like \"R,V,B\""
            ),
        });
    };
    Ok([r.parse()?, g.parse()?, b.parse()?])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_linearly_and_is_zero_outside() {
        assert_eq!(Filter::B.transmission(420.0), 1.0);
        assert!((Filter::B.transmission(445.0) - (0.935 + 0.853) / 2.0).abs() < 1e-12);
        assert_eq!(Filter::B.transmission(359.9), 0.0);
        assert_eq!(Filter::B.transmission(560.1), 0.0);
        assert_eq!(Filter::B.transmission(f64::NAN), 0.0);
        assert_eq!(Filter::R.range_nm(), [550.0, 900.0]);
        // R's rows jump from 750 to 800 nm: interpolation spans the gap.
        assert!((Filter::R.transmission(775.0) - 0.245).abs() < 1e-12);
        for f in FILTERS {
            let [lo, hi] = f.range_nm();
            assert_eq!(f.transmission(lo), 0.0, "{f}");
            assert_eq!(f.transmission(hi), 0.0, "{f}");
        }
    }

    #[test]
    fn mean_wavelength_is_exact_for_a_triangle() {
        // Triangle on [0, 3] peaking at 1: centroid (0 + 1 + 3) / 3.
        let m = mean_wavelength(&[0.0, 1.0, 3.0], &[0.0, 1.0, 0.0]);
        assert!((m - 4.0 / 3.0).abs() < 1e-12, "{m}");
    }

    #[test]
    fn names_parse_both_cases_and_unknown_lists_choices() {
        assert_eq!("v".parse::<Filter>().unwrap(), Filter::V);
        assert_eq!(parse_filters("R,V,B").unwrap(), DEFAULT_FILTERS);
        assert_eq!(
            parse_filters("i, r ,U").unwrap(),
            [Filter::I, Filter::R, Filter::U]
        );
        let e = parse_filters("R,X,B").unwrap_err().to_string();
        assert!(e.contains("\"X\"") && e.contains("U, B, V, R, I"), "{e}");
        let e = parse_filters("R,V").unwrap_err().to_string();
        assert!(e.contains("three"), "{e}");
    }
}
