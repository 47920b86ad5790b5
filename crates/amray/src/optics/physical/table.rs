//! The temperature → colour table: normalised filter fluxes `F̂_i(T)` of three filters,
//! tabulated uniformly in `log10 T` so the renderer pays one linear interpolation per
//! sample instead of three flux integrals.

use rayon::prelude::*;

use super::{Filter, normalised_fluxes};
use crate::{Error, Result};

/// Normalised fluxes of three filters over `log10 T`, linearly interpolated, clamped to
/// the end entries outside the table's range.
#[derive(Clone, Debug, PartialEq)]
pub struct ColourTable {
    filters: [Filter; 3],
    log10_range: [f64; 2],
    lo: f32,
    inv_step: f32,
    /// Index of the last entry, as a float (the clamp bound of a position).
    last: f32,
    entries: Vec<[f32; 3]>,
    /// `entries` flattened, then two zeros: any entry and the next are eight floats.
    rows: Vec<f32>,
}

impl ColourTable {
    /// The smallest table: its two ends.
    pub const MIN_SIZE: usize = 2;
    /// The largest table accepted (16 MiB of entries).
    pub const MAX_SIZE: usize = 1 << 20;

    /// Whether a table can span `temperature_range` kelvin: `1 <= low < high <= 1e12`.
    /// Below 1 K every colour is pure R; the cold limit costs quadrature pieces ∝ 1/T.
    pub fn spans(temperature_range: [f64; 2]) -> bool {
        let [t_lo, t_hi] = temperature_range;
        t_lo >= 1.0 && t_hi > t_lo && t_hi <= 1e12
    }

    /// Whether a table may have `size` entries: `MIN_SIZE..=MAX_SIZE`.
    pub fn holds(size: usize) -> bool {
        (Self::MIN_SIZE..=Self::MAX_SIZE).contains(&size)
    }

    /// Tabulate `F̂_i` of `filters` at `size` temperatures spaced evenly in `log10 T`
    /// from `temperature_range[0]` to `temperature_range[1]` kelvin (1 K ≤ lo < hi ≤ 1e12 K).
    pub fn new(
        filters: [Filter; 3],
        temperature_range: [f64; 2],
        size: usize,
    ) -> Result<ColourTable> {
        let [t_lo, t_hi] = temperature_range;
        if !Self::spans(temperature_range) {
            return Err(Error::InvalidScene {
                what: format!(
                    "temperature range {temperature_range:?} K: need 1 <= low < high <= 1e12"
                ),
            });
        }
        if !Self::holds(size) {
            return Err(Error::InvalidScene {
                what: format!(
                    "colour table size {size}: need {} to {}",
                    Self::MIN_SIZE,
                    Self::MAX_SIZE
                ),
            });
        }
        let (lo, hi) = (t_lo.log10(), t_hi.log10());
        let step = (hi - lo) / (size - 1) as f64;
        let entries: Vec<[f32; 3]> = (0..size)
            .into_par_iter()
            .map(|i| {
                let t = 10f64.powf(lo + i as f64 * step);
                normalised_fluxes(filters, t).map(|v| v as f32)
            })
            .collect();
        let rows = entries
            .as_flattened()
            .iter()
            .copied()
            .chain([0.0; 2])
            .collect();
        Ok(ColourTable {
            filters,
            log10_range: [lo, hi],
            lo: lo as f32,
            inv_step: (1.0 / step) as f32,
            last: (size - 1) as f32,
            entries,
            rows,
        })
    }

    /// The filters of the (R, G, B) channels.
    pub fn filters(&self) -> [Filter; 3] {
        self.filters
    }

    /// The `log10 T` range the entries span.
    pub fn log10_range(&self) -> [f64; 2] {
        self.log10_range
    }

    /// The entries, `F̂` at evenly spaced `log10 T`.
    pub fn entries(&self) -> &[[f32; 3]] {
        &self.entries
    }

    /// The entries flattened (R, G, B, R, G, B, ...) and padded with two floats, so that
    /// entry `i` and entry `i + 1` are the eight floats from `3i` on, for every `i` up to
    /// the last but one (for renderers that load both at once).
    pub fn rows(&self) -> &[f32] {
        &self.rows
    }

    /// How [`lookup`](Self::lookup) maps `log10 T` to a position in the entries:
    /// `(lo, inv_step, last)`, position `((log10_t − lo) · inv_step)` clamped to
    /// `[0, last]` (for renderers that evaluate the table elsewhere, e.g. on a GPU).
    pub fn mapping(&self) -> (f32, f32, f32) {
        (self.lo, self.inv_step, self.last)
    }

    /// `F̂` (R, G, B) at `log10_t`: linear between entries, clamped outside the range;
    /// NaN gives the first entry.
    #[inline]
    pub fn lookup(&self, log10_t: f32) -> [f32; 3] {
        // `max` maps NaN to 0 (f32::max returns the non-NaN operand).
        let x = ((log10_t - self.lo) * self.inv_step)
            .max(0.0)
            .min(self.last);
        let i = (x as usize).min(self.entries.len() - 2);
        let f = x - i as f32;
        let (a, b) = (self.entries[i], self.entries[i + 1]);
        [
            a[0] + f * (b[0] - a[0]),
            a[1] + f * (b[1] - a[1]),
            a[2] + f * (b[2] - a[2]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::super::DEFAULT_FILTERS;
    use super::*;

    #[test]
    fn entries_are_exact_at_knots_and_ends_clamp() {
        let t = ColourTable::new(DEFAULT_FILTERS, [1e2, 1e6], 5).unwrap();
        for (i, e) in t.entries().iter().enumerate() {
            let exact = normalised_fluxes(DEFAULT_FILTERS, 10f64.powi(2 + i as i32));
            let got = t.lookup(2.0 + i as f32);
            for c in 0..3 {
                assert!(
                    (got[c] as f64 - exact[c]).abs() < 1e-6,
                    "{i} {got:?} {exact:?}"
                );
                assert_eq!(got[c], e[c]);
            }
        }
        assert_eq!(t.lookup(-10.0), t.entries()[0]);
        assert_eq!(t.lookup(f32::NAN), t.entries()[0]);
        assert_eq!(t.lookup(f32::NEG_INFINITY), t.entries()[0]);
        assert_eq!(t.lookup(99.0), t.entries()[4]);
        assert_eq!(t.lookup(f32::INFINITY), t.entries()[4]);
        let mid = t.lookup(3.5);
        for (c, m) in mid.iter().enumerate() {
            let lerp = 0.5 * (t.entries()[1][c] + t.entries()[2][c]);
            assert!((m - lerp).abs() < 1e-6);
        }
    }

    #[test]
    fn bad_ranges_and_sizes_are_errors() {
        for (range, size) in [
            ([0.5, 1e6], 16),
            ([1e3, 1e3], 16),
            ([1e3, f64::NAN], 16),
            ([1e3, 1e13], 16),
            ([1e3, 1e6], 1),
            ([1e3, 1e6], ColourTable::MAX_SIZE + 1),
        ] {
            let e = ColourTable::new(DEFAULT_FILTERS, range, size).unwrap_err();
            assert!(matches!(e, Error::InvalidScene { .. }), "{range:?} {size}");
        }
    }
}
