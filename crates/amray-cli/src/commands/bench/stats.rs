//! The summary of repeated measurements the bench reports: median and spread (min, max
//! and the quartiles), so that one disturbed frame on a shared machine moves neither.

use serde::{Deserialize, Serialize};

/// Median and spread of a set of measurements.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Spread {
    /// The median (the mean of the middle two for an even count).
    pub median: f64,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
    /// First quartile (linear interpolation between order statistics).
    pub q1: f64,
    /// Third quartile.
    pub q3: f64,
    /// How many measurements.
    pub n: usize,
}

impl Spread {
    /// The spread of `values`; `None` when there are none or one is not finite.
    pub fn of(values: &[f64]) -> Option<Spread> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Some(Spread {
            median: quantile(&v, 0.5),
            min: v[0],
            max: v[v.len() - 1],
            q1: quantile(&v, 0.25),
            q3: quantile(&v, 0.75),
            n: v.len(),
        })
    }

    /// "median (min–max)" with `fmt` for each number.
    pub fn describe(&self, fmt: impl Fn(f64) -> String) -> String {
        if self.n == 1 {
            return fmt(self.median);
        }
        format!("{} ({}–{})", fmt(self.median), fmt(self.min), fmt(self.max))
    }
}

/// The `q` quantile of sorted, non-empty `v` (linear between order statistics).
fn quantile(v: &[f64], q: f64) -> f64 {
    let pos = q * (v.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    v[lo] + (v[hi] - v[lo]) * (pos - lo as f64)
}

/// `x` with three significant digits: fps range from 200 on a GPU to 0.002 on a software
/// adapter, and a fixed number of decimals would print the slow ones as 0.00.
pub fn sig3(x: f64) -> String {
    let digits = if x > 0.0 && x.is_finite() {
        (2 - x.abs().log10().floor() as i32).max(0) as usize
    } else {
        0
    };
    format!("{x:.digits$}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_quartiles() {
        let s = Spread::of(&[5.0, 1.0, 3.0, 2.0, 4.0]).unwrap();
        assert_eq!(
            (s.median, s.min, s.max, s.q1, s.q3, s.n),
            (3.0, 1.0, 5.0, 2.0, 4.0, 5)
        );
        let even = Spread::of(&[4.0, 1.0, 2.0, 3.0]).unwrap();
        assert_eq!(even.median, 2.5);
        assert_eq!((even.q1, even.q3), (1.75, 3.25));
        assert_eq!(Spread::of(&[7.0]).unwrap().q3, 7.0);
        assert!(Spread::of(&[]).is_none());
        assert!(Spread::of(&[1.0, f64::NAN]).is_none());
    }

    #[test]
    fn describe() {
        let s = Spread::of(&[10.0, 20.0, 40.0]).unwrap();
        assert_eq!(s.describe(sig3), "20.0 (10.0–40.0)");
        assert_eq!(Spread::of(&[2.0]).unwrap().describe(sig3), "2.00");
    }

    #[test]
    fn fps_keep_three_significant_digits() {
        assert_eq!(sig3(212.44), "212");
        assert_eq!(sig3(1.5), "1.50");
        assert_eq!(sig3(0.0031234), "0.00312");
        assert_eq!(sig3(0.0), "0");
        assert_eq!(sig3(f64::INFINITY), "inf");
    }
}
