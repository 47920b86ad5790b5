//! Opacity curves over the mapped field value `t` in `[0, 1]`: piecewise-linear control
//! points, or a sum of Gaussians (yt's `add_gaussian`).

use serde::{Deserialize, Serialize};

/// One Gaussian bump of opacity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gaussian {
    /// Centre in mapped value `t`.
    pub center: f64,
    /// Standard deviation in `t`.
    pub width: f64,
    /// Peak opacity.
    pub height: f64,
}

/// Opacity as a function of the mapped value `t`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Opacity {
    /// Linear interpolation between `(t, opacity)` points sorted by `t`; constant
    /// beyond the first and last.
    Linear {
        /// Control points.
        points: Vec<[f64; 2]>,
    },
    /// Sum of Gaussians.
    Gaussians {
        /// The bumps.
        gaussians: Vec<Gaussian>,
    },
}

impl Default for Opacity {
    fn default() -> Opacity {
        Opacity::Linear {
            points: vec![[0.0, 0.0], [1.0, 1.0]],
        }
    }
}

impl Opacity {
    /// Opacity at `t` (never negative).
    pub fn eval(&self, t: f64) -> f64 {
        let v = match self {
            Opacity::Linear { points } => piecewise_linear(points, t),
            Opacity::Gaussians { gaussians } => gaussians
                .iter()
                .map(|g| g.height * (-0.5 * ((t - g.center) / g.width).powi(2)).exp())
                .sum(),
        };
        v.max(0.0)
    }
}

fn piecewise_linear(points: &[[f64; 2]], t: f64) -> f64 {
    match points {
        [] => 0.0,
        [p] => p[1],
        _ => {
            if t <= points[0][0] {
                return points[0][1];
            }
            for w in points.windows(2) {
                let ([t0, a0], [t1, a1]) = (w[0], w[1]);
                if t <= t1 {
                    let f = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
                    return a0 + f * (a1 - a0);
                }
            }
            points[points.len() - 1][1]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_interpolates_and_clamps() {
        let o = Opacity::Linear {
            points: vec![[0.2, 0.0], [0.6, 1.0], [1.0, 0.5]],
        };
        assert_eq!(o.eval(0.0), 0.0);
        assert!((o.eval(0.4) - 0.5).abs() < 1e-12);
        assert!((o.eval(0.8) - 0.75).abs() < 1e-12);
        assert_eq!(o.eval(2.0), 0.5);
    }

    #[test]
    fn gaussians_sum() {
        let g = Gaussian {
            center: 0.5,
            width: 0.1,
            height: 2.0,
        };
        let o = Opacity::Gaussians {
            gaussians: vec![g, g],
        };
        assert!((o.eval(0.5) - 4.0).abs() < 1e-12);
        assert!(o.eval(0.0) < 1e-4);
    }
}
