//! The transfer function's mapped value `t` that the level cap's error is measured in:
//! a value in the optics' value space (linear or `log10`), its range mapped to `[0, 1]`
//! and clamped, as the colormap table's look-up does.

use crate::optics::physical::PhysicalOptics;
use crate::optics::{Optics, ValueSpace};

/// `t(v) = clamp((space(v) − lo) / (hi − lo), 0, 1)`, NaN at 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mapping {
    /// The space samples are interpolated in (the bricks' space).
    pub space: ValueSpace,
    /// The mapped value (in `space`) that becomes `t = 0`.
    pub lo: f64,
    /// The mapped value (in `space`) that becomes `t = 1`.
    pub hi: f64,
}

impl Mapping {
    /// The mapping of a field whose values span `range` (field units) in `space`; a
    /// `log10` range that starts at or below zero starts six decades under its top, as
    /// a log-scaled colormap does.
    pub fn new(space: ValueSpace, range: [f64; 2]) -> Mapping {
        let [mut lo, hi] = range;
        if space == ValueSpace::Log10 && lo <= 0.0 {
            lo = hi * 1e-6;
        }
        let map = |v: f64| space.map(v as f32) as f64;
        Mapping {
            space,
            lo: map(lo),
            hi: map(hi),
        }
    }

    /// The mapping `optics` look their table up with, for a first field spanning
    /// `data_range`: the table's own for a colormap, the data range for a projection
    /// and, for the physical model, its density space over the data range.
    pub fn of_optics(optics: &Optics, data_range: [f64; 2]) -> Mapping {
        match optics {
            Optics::Table(t) => {
                let (lo, inv_span) = t.mapping();
                Mapping {
                    space: optics.value_space(),
                    lo: lo as f64,
                    hi: lo as f64 + 1.0 / inv_span as f64,
                }
            }
            Optics::Projection => Mapping::new(ValueSpace::Linear, data_range),
            Optics::Physical(_) => Mapping::new(PhysicalOptics::DENSITY_SPACE, data_range),
        }
    }

    /// `t` of a value already in [`Mapping::space`].
    #[inline]
    pub fn t(&self, mapped: f32) -> f64 {
        let span = if self.hi > self.lo {
            self.hi - self.lo
        } else {
            1.0
        };
        let t = (mapped as f64 - self.lo) / span;
        // `t > 0` fails for NaN, which maps to 0 as in the table.
        let t = if t > 0.0 { t } else { 0.0 };
        t.min(1.0)
    }
}
