//! Compiled optics: a transfer function turned into a look-up table over the mapped
//! value, evaluated per sample by the renderers, plus the range test that empty-space
//! skipping relies on.

use super::physical::PhysicalOptics;
use super::{Colormap, Scale, TransferFunction};
use crate::Result;

/// The space sampled values are in when the optics see them. Log-scaled transfer
/// functions sample `log10` of the field, interpolated in log space as yt does, so the
/// renderer maps its bricks once instead of taking a logarithm per sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ValueSpace {
    /// The field's own values.
    Linear,
    /// `log10` of the field (values ≤ 0 become `log10(f32::MIN_POSITIVE)`).
    Log10,
}

impl ValueSpace {
    /// Map a field value into this space.
    #[inline]
    pub fn map(self, v: f32) -> f32 {
        match self {
            ValueSpace::Linear => v,
            ValueSpace::Log10 => v.max(f32::MIN_POSITIVE).log10(),
        }
    }
}

/// Entries of the colormap table; linear interpolation between them.
const TABLE_SIZE: usize = 1024;

/// Emission and extinction of one sample, per channel (R, G, B).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Emission ε per unit length.
    pub emission: [f32; 3],
    /// Extinction κ per unit length.
    pub extinction: [f32; 3],
}

/// A transfer function ready to evaluate.
#[derive(Clone, Debug, PartialEq)]
pub enum Optics {
    /// ε = v, κ = 0.
    Projection,
    /// Table of `(ε_R, ε_G, ε_B, κ)` over the mapped value.
    Table(Table),
    /// The physical model: the primary value is the density, the secondary one
    /// `log10` of the temperature.
    Physical(PhysicalOptics),
}

/// The colormap table and its mapping.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    space: ValueSpace,
    lo: f32,
    inv_span: f32,
    /// A fixed-size array, so that look-ups need no bounds check.
    entries: Box<[[f32; 4]; TABLE_SIZE]>,
    /// `visible_before[i]` = number of entries before `i` with any ε or κ; answers
    /// "is this range invisible" in O(1).
    visible_before: Vec<u32>,
}

impl Optics {
    /// Compile `tf` for a field whose values span `field_range`, in a domain whose
    /// largest extent is `domain_length`. For the physical model the field is its
    /// density field (the first of [`TransferFunction::fields`]).
    pub fn compile(
        tf: &TransferFunction,
        field_range: [f64; 2],
        domain_length: f64,
    ) -> Result<Optics> {
        let c = match tf {
            TransferFunction::Projection => return Ok(Optics::Projection),
            TransferFunction::Colormap(c) => c,
            TransferFunction::Physical(p) => {
                return Ok(Optics::Physical(PhysicalOptics::compile(
                    p,
                    field_range[1],
                    domain_length,
                )?));
            }
        };
        let cmap = Colormap::by_name(&c.colormap)?;
        let [mut lo, mut hi] = c.range.unwrap_or(field_range);
        let log = c.scale == Scale::Log;
        if log {
            // A log scale cannot start at or below zero: start six decades under the top.
            if lo <= 0.0 {
                lo = hi * 1e-6;
            }
            (lo, hi) = (lo.log10(), hi.log10());
        }
        let span = if hi > lo { hi - lo } else { 1.0 };
        let kappa_unit = c.opacity_scale / domain_length;
        let mut entries = Box::new([[0.0f32; 4]; TABLE_SIZE]);
        for (i, e) in entries.iter_mut().enumerate() {
            let t = i as f64 / (TABLE_SIZE - 1) as f64;
            let kappa = c.opacity.eval(t) * kappa_unit;
            let rgb = cmap.eval(t);
            *e = [
                (rgb[0] as f64 * kappa) as f32,
                (rgb[1] as f64 * kappa) as f32,
                (rgb[2] as f64 * kappa) as f32,
                kappa as f32,
            ];
        }
        let mut visible_before = Vec::with_capacity(TABLE_SIZE + 1);
        let mut n = 0u32;
        for e in entries.iter() {
            visible_before.push(n);
            n += e.iter().any(|&v| v != 0.0) as u32;
        }
        visible_before.push(n);
        Ok(Optics::Table(Table {
            space: if log {
                ValueSpace::Log10
            } else {
                ValueSpace::Linear
            },
            lo: lo as f32,
            inv_span: (1.0 / span) as f32,
            entries,
            visible_before,
        }))
    }

    /// The space [`eval`](Self::eval) and [`is_invisible`](Self::is_invisible) expect
    /// their values in.
    pub fn value_space(&self) -> ValueSpace {
        match self {
            Optics::Projection => ValueSpace::Linear,
            Optics::Table(t) => t.space,
            Optics::Physical(_) => PhysicalOptics::DENSITY_SPACE,
        }
    }

    /// The space of the second field's samples, for optics that take two (the physical
    /// model's temperature).
    pub fn secondary_space(&self) -> Option<ValueSpace> {
        match self {
            Optics::Projection | Optics::Table(_) => None,
            Optics::Physical(_) => Some(PhysicalOptics::TEMPERATURE_SPACE),
        }
    }

    /// Emission and extinction of a sample of field value `v` (in the field's own units).
    pub fn eval_field(&self, v: f32) -> Sample {
        self.eval(self.value_space().map(v))
    }

    /// Emission and extinction of a sample whose value `v` is already in
    /// [`value_space`](Self::value_space). Optics of two fields see the coldest
    /// temperature here; use [`eval_pair`](Self::eval_pair).
    #[inline]
    pub fn eval(&self, v: f32) -> Sample {
        self.eval_pair(v, f32::NAN)
    }

    /// Emission and extinction of a sample of value `v` in
    /// [`value_space`](Self::value_space) and, for optics of two fields, second value
    /// `w` in [`secondary_space`](Self::secondary_space) (ignored otherwise).
    #[inline]
    pub fn eval_pair(&self, v: f32, w: f32) -> Sample {
        match self {
            Optics::Physical(p) => p.eval(w, v),
            Optics::Projection => Sample {
                emission: [v; 3],
                extinction: [0.0; 3],
            },
            Optics::Table(t) => {
                let e = t.lookup(v);
                Sample {
                    emission: [e[0], e[1], e[2]],
                    extinction: [e[3]; 3],
                }
            }
        }
    }

    /// True when every value (in [`value_space`](Self::value_space)) in `[min, max]` has
    /// zero emission and zero extinction, so a
    /// region whose samples lie in that range can be skipped without changing the image.
    pub fn is_invisible(&self, min: f32, max: f32) -> bool {
        match self {
            Optics::Projection => min == 0.0 && max == 0.0,
            Optics::Physical(p) => p.is_invisible(min, max),
            Optics::Table(t) => {
                let (a, b) = (t.position(min), t.position(max));
                let i0 = a.floor() as usize;
                let i1 = (b.ceil() as usize).min(TABLE_SIZE - 1);
                t.visible_before[i1 + 1] == t.visible_before[i0]
            }
        }
    }
}

impl Table {
    /// The entries `(ε_R, ε_G, ε_B, κ)`, evenly spaced over the mapped range, for
    /// renderers that evaluate the table elsewhere (the GPU copies it verbatim).
    pub fn entries(&self) -> &[[f32; 4]] {
        &self.entries[..]
    }

    /// `(lo, inv_span)`: a value `v` sits at table position
    /// `clamp((v − lo) · inv_span, 0, 1) · (entries − 1)` (NaN at 0), as in
    /// [`lookup`](Self::lookup).
    pub fn mapping(&self) -> (f32, f32) {
        (self.lo, self.inv_span)
    }

    /// Continuous table position of `v` (in the table's value space), clamped.
    #[inline]
    fn position(&self, v: f32) -> f32 {
        // Comparisons, one instruction each; NaN data fails `t > 0` and maps to the
        // table's start rather than poisoning the ray.
        let t = (v - self.lo) * self.inv_span;
        let t = if t > 0.0 { t } else { 0.0 };
        (if t < 1.0 { t } else { 1.0 }) * (TABLE_SIZE - 1) as f32
    }

    /// `(ε_R, ε_G, ε_B, κ)` of a sample of value `v`.
    #[inline]
    pub fn lookup(&self, v: f32) -> [f32; 4] {
        let x = self.position(v);
        // i32, not usize: x is in [0, TABLE_SIZE - 1], and f32 → u64 costs more on x86.
        let i = (x as i32).min(TABLE_SIZE as i32 - 2) as usize;
        let f = x - i as f32;
        let (a, b) = (self.entries[i], self.entries[i + 1]);
        // Written out: `array::map` is not reliably inlined in this hot path.
        [
            a[0] + f * (b[0] - a[0]),
            a[1] + f * (b[1] - a[1]),
            a[2] + f * (b[2] - a[2]),
            a[3] + f * (b[3] - a[3]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::super::{ColormapTf, Opacity};
    use super::*;

    fn tf(opacity: Opacity, scale: Scale) -> TransferFunction {
        TransferFunction::Colormap(ColormapTf {
            opacity,
            scale,
            ..ColormapTf::default()
        })
    }

    #[test]
    fn projection_emits_the_value() {
        let o = Optics::compile(&TransferFunction::Projection, [0.0, 1.0], 1.0).unwrap();
        assert_eq!(o.eval(2.5).emission, [2.5; 3]);
        assert_eq!(o.eval(2.5).extinction, [0.0; 3]);
    }

    #[test]
    fn opacity_scales_with_domain_and_emission_is_colour_times_kappa() {
        let o = Optics::compile(&tf(Opacity::default(), Scale::Linear), [0.0, 10.0], 2.0).unwrap();
        let s = o.eval(10.0);
        assert!((s.extinction[0] - 5.0).abs() < 1e-5, "{s:?}");
        let rgb = Colormap::by_name("viridis").unwrap().eval(1.0);
        assert!((s.emission[0] - rgb[0] * 5.0).abs() < 1e-4);
        assert_eq!(o.eval(0.0).extinction[0], 0.0);
    }

    #[test]
    fn invisible_ranges_follow_the_opacity_curve() {
        let opacity = Opacity::Linear {
            points: vec![[0.0, 0.0], [0.5, 0.0], [0.6, 1.0]],
        };
        let o = Optics::compile(&tf(opacity, Scale::Linear), [0.0, 1.0], 1.0).unwrap();
        assert!(o.is_invisible(0.0, 0.45));
        assert!(!o.is_invisible(0.0, 0.55));
        assert!(!o.is_invisible(0.7, 0.9));
    }

    #[test]
    fn log_scale_maps_decades_evenly() {
        let o = Optics::compile(&tf(Opacity::default(), Scale::Log), [1.0, 100.0], 1.0).unwrap();
        assert_eq!(o.value_space(), ValueSpace::Log10);
        let mid = o.eval_field(10.0).extinction[0];
        assert!((mid - 5.0).abs() < 1e-2, "{mid}");
        assert_eq!(o.eval_field(-1.0).extinction[0], 0.0);
        assert_eq!(o.eval_field(0.0).extinction[0], 0.0);
    }
}
