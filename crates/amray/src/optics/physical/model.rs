//! The physical transfer function of the paper (§5.1, docs/design.md §6): blackbody emission seen
//! through three filters, and Rayleigh-like absorption that grows towards the blue.
//!
//! For the filter of channel `i` (wavelength λ_i, [`Filter::effective_wavelength_nm`]),
//! a sample of temperature `T` and density `ρ` has, per unit length,
//!
//! - emission   `ε_i = emission_scale · F̂_i(T) · (ρ/ρ_ref) / L`,
//! - extinction `κ_i = absorption_scale · (λ_B/λ_i)⁴ · (ρ/ρ_ref) / L`,
//!
//! where `F̂_i(T) = F_i(T) / max_j F_j(T)` are the normalised filter fluxes of a blackbody
//! ([`normalised_fluxes`](super::normalised_fluxes)), λ_B is the B filter's effective
//! wavelength (so κ in a B channel is `absorption_scale · ρ/ρ_ref / L`), ρ_ref the
//! reference density (the field's maximum unless given) and `L` the domain's largest
//! extent. Dividing by `L` makes both scales independent of the dataset's length unit:
//! `absorption_scale` is the optical depth in B of a domain-wide slab at `ρ = ρ_ref`, and
//! `emission_scale` the radiance such a slab would emit in its brightest channel without
//! absorption. Emission and absorption are independent here (unlike the colormap
//! transfer function, where `ε = colour · κ`): hot thin gas glows, cold dense gas hides
//! what lies behind it and reddens it.

use serde::{Deserialize, Serialize};

use super::{ColourTable, DEFAULT_FILTERS, Filter};
use crate::optics::{Sample, ValueSpace};
use crate::{Error, Result};

/// The physical transfer function as the user describes it (and scene files store it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicalTf {
    /// Radiance of a domain-wide slab at `ρ = ρ_ref` in its brightest channel, without
    /// absorption. Finite and ≥ 0.
    pub emission_scale: f64,
    /// Optical depth in B of a domain-wide slab at `ρ = ρ_ref`. Finite and ≥ 0; 0 gives
    /// emission only.
    pub absorption_scale: f64,
    /// The filters of the (R, G, B) channels; (R, V, B) as in the paper.
    pub filters: [Filter; 3],
    /// The field holding the gas temperature in kelvin.
    pub temperature_field: String,
    /// The field holding the density (any unit: only `ρ/ρ_ref` matters).
    pub density_field: String,
    /// The reference density ρ_ref; the density field's maximum when absent.
    pub density_ref: Option<f64>,
    /// Temperatures (K) the colour table spans; colder or hotter samples take the
    /// colour at the nearer end.
    pub temperature_range: [f64; 2],
    /// Entries of the colour table, evenly spaced in `log10 T`.
    pub table_size: usize,
}

impl Default for PhysicalTf {
    fn default() -> PhysicalTf {
        PhysicalTf {
            emission_scale: 1.0,
            absorption_scale: 1.0,
            filters: DEFAULT_FILTERS,
            temperature_field: "temperature".into(),
            density_field: "density".into(),
            density_ref: None,
            temperature_range: [1.0, 1e9],
            table_size: 1024,
        }
    }
}

/// `(λ_B/λ_i)⁴` for the filter of each channel: the Rayleigh (∝ λ⁻⁴) extinction
/// relative to the B band.
pub fn rayleigh_weights(filters: [Filter; 3]) -> [f64; 3] {
    let lambda_b = Filter::B.effective_wavelength_nm();
    filters.map(|f| (lambda_b / f.effective_wavelength_nm()).powi(4))
}

/// [`PhysicalTf`] compiled: the colour table and the per-density coefficients.
#[derive(Clone, Debug, PartialEq)]
pub struct PhysicalOptics {
    colours: ColourTable,
    /// `emission_scale / (ρ_ref L)`.
    emission_per_density: f32,
    /// `absorption_scale (λ_B/λ_i)⁴ / (ρ_ref L)` per channel.
    extinction_per_density: [f32; 3],
    /// Densities are clamped to `[0, density_limit]` so that ε and κ stay finite in f32.
    density_limit: f32,
    density_ref: f64,
    density_field: String,
    temperature_field: String,
}

fn invalid(what: String) -> Error {
    Error::InvalidScene { what }
}

impl PhysicalOptics {
    /// The space the renderer samples temperature in: `log10 T`.
    pub const TEMPERATURE_SPACE: ValueSpace = ValueSpace::Log10;
    /// The space the renderer samples density in: the field's own values.
    pub const DENSITY_SPACE: ValueSpace = ValueSpace::Linear;

    /// Compile `tf` for a density field whose maximum is `density_max`, in a domain whose
    /// largest extent is `domain_length` (both in the dataset's units).
    pub fn compile(
        tf: &PhysicalTf,
        density_max: f64,
        domain_length: f64,
    ) -> Result<PhysicalOptics> {
        for (name, v) in [
            ("emission_scale", tf.emission_scale),
            ("absorption_scale", tf.absorption_scale),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(format!(
                    "physical transfer function: {name} = {v}: must be finite and >= 0"
                )));
            }
        }
        if !(domain_length.is_finite() && domain_length > 0.0) {
            return Err(invalid(format!(
                "physical transfer function: domain length {domain_length} must be finite and > 0"
            )));
        }
        let density_ref = match tf.density_ref {
            Some(r) if r.is_finite() && r > 0.0 => r,
            Some(r) => {
                return Err(invalid(format!(
                    "physical transfer function: density_ref = {r}: must be finite and > 0"
                )));
            }
            None if density_max.is_finite() && density_max > 0.0 => density_max,
            None => {
                return Err(invalid(format!(
                    "physical transfer function: the {:?} field's maximum is {density_max}, \
                     which cannot be the reference density; set density_ref",
                    tf.density_field
                )));
            }
        };
        let colours = ColourTable::new(tf.filters, tf.temperature_range, tf.table_size)?;
        let unit = 1.0 / (density_ref * domain_length);
        let emission = tf.emission_scale * unit;
        let extinction = rayleigh_weights(tf.filters).map(|w| tf.absorption_scale * w * unit);
        let coefficients = [emission, extinction[0], extinction[1], extinction[2]];
        // The renderer works in f32: a coefficient that overflows or vanishes there would
        // give inf or silently drop a non-zero scale.
        for c in coefficients {
            if !(c as f32).is_finite() || (c > 0.0 && (c as f32) < f32::MIN_POSITIVE) {
                return Err(invalid(format!(
                    "physical transfer function: a scale of {c:e} per unit density and length \
                     (scales / (density_ref {density_ref:e} x domain length {domain_length:e})) \
                     is outside f32's range; rescale density_ref or the scales"
                )));
            }
        }
        let largest = coefficients.iter().copied().fold(0.0, f64::max) as f32;
        let density_limit = if largest > 0.0 {
            0.5 * f32::MAX / largest.max(1.0)
        } else {
            f32::MAX
        };
        Ok(PhysicalOptics {
            colours,
            emission_per_density: emission as f32,
            extinction_per_density: extinction.map(|k| k as f32),
            density_limit,
            density_ref,
            density_field: tf.density_field.clone(),
            temperature_field: tf.temperature_field.clone(),
        })
    }

    /// Emission and extinction (per unit length) of a sample of `log10` temperature
    /// `log10_t` (log10 of kelvin) and density `density` (the field's own units, not
    /// divided by ρ_ref). One table interpolation and six multiplies; finite for every
    /// input: NaN or negative densities count as 0, NaN temperatures as the coldest.
    #[inline]
    pub fn eval(&self, log10_t: f32, density: f32) -> Sample {
        // `max` maps NaN to 0; the limit keeps ε and κ below f32::MAX.
        let rho = density.max(0.0).min(self.density_limit);
        let c = self.colours.lookup(log10_t);
        let e = rho * self.emission_per_density;
        let k = &self.extinction_per_density;
        Sample {
            emission: [c[0] * e, c[1] * e, c[2] * e],
            extinction: [k[0] * rho, k[1] * rho, k[2] * rho],
        }
    }

    /// [`eval`](Self::eval) from a temperature in kelvin rather than its logarithm.
    pub fn eval_field(&self, temperature: f32, density: f32) -> Sample {
        self.eval(Self::TEMPERATURE_SPACE.map(temperature), density)
    }

    /// True when every sample with density in `[min, max]` has zero emission and zero
    /// extinction, whatever its temperature, so a region with those densities can be
    /// skipped without changing the image.
    pub fn is_invisible(&self, density_min: f32, density_max: f32) -> bool {
        debug_assert!(
            density_min.partial_cmp(&density_max) != Some(std::cmp::Ordering::Greater),
            "{density_min} > {density_max}"
        );
        // Only the largest density matters: at ρ ≤ 0 (clamped to 0) nothing is emitted
        // or absorbed. A NaN maximum is not provably invisible.
        density_max <= 0.0
            || (self.emission_per_density == 0.0 && self.extinction_per_density == [0.0; 3])
    }

    /// The temperature → colour table.
    pub fn colours(&self) -> &ColourTable {
        &self.colours
    }

    /// Emission per unit density and length, before the colour (`ε = F̂(T) ρ ·` this).
    pub fn emission_per_density(&self) -> f32 {
        self.emission_per_density
    }

    /// Extinction per unit density and length, per channel (`κ_i = ρ ·` this).
    pub fn extinction_per_density(&self) -> [f32; 3] {
        self.extinction_per_density
    }

    /// The density samples are clamped to (after NaN and negatives become 0).
    pub fn density_limit(&self) -> f32 {
        self.density_limit
    }

    /// The reference density ρ_ref used.
    pub fn density_ref(&self) -> f64 {
        self.density_ref
    }

    /// The name of the field the density is sampled from.
    pub fn density_field(&self) -> &str {
        &self.density_field
    }

    /// The name of the field the temperature is sampled from.
    pub fn temperature_field(&self) -> &str {
        &self.temperature_field
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn compile(tf: &PhysicalTf) -> Result<PhysicalOptics> {
        PhysicalOptics::compile(tf, 10.0, 2.0)
    }

    #[test]
    fn coefficients_follow_the_formulas() {
        let tf = PhysicalTf {
            emission_scale: 3.0,
            absorption_scale: 0.5,
            table_size: 64,
            ..PhysicalTf::default()
        };
        let o = compile(&tf).unwrap();
        assert_eq!(o.density_ref(), 10.0);
        // ρ = ρ_ref: ε = 3 F̂ / L, κ_B = 0.5 / L.
        let s = o.eval(4.0, 10.0);
        let c = o.colours().lookup(4.0);
        for (e, c) in s.emission.iter().zip(c) {
            assert!((e - 1.5 * c).abs() < 1e-6, "{s:?}");
        }
        let w = rayleigh_weights(tf.filters);
        assert_eq!(w[2], 1.0);
        assert!((s.extinction[2] - 0.25).abs() < 1e-7, "{s:?}");
        assert!((s.extinction[0] - 0.25 * w[0] as f32).abs() < 1e-7, "{s:?}");
        assert_eq!(o.eval(4.0, 0.0).extinction, [0.0; 3]);
        assert_eq!(o.eval(4.0, -1.0).emission, [0.0; 3]);
        assert_eq!(o.eval(4.0, f32::NAN).emission, [0.0; 3]);
        assert!(o.is_invisible(0.0, 0.0) && !o.is_invisible(0.0, 1.0));
        assert_eq!(o.eval_field(1e4, 5.0), o.eval(4.0, 5.0));
    }

    #[test]
    fn explicit_reference_density_overrides_the_maximum() {
        let tf = PhysicalTf {
            density_ref: Some(2.5),
            table_size: 16,
            ..PhysicalTf::default()
        };
        assert_eq!(compile(&tf).unwrap().density_ref(), 2.5);
    }

    #[test]
    fn invalid_settings_are_scene_errors() {
        let bad = [
            PhysicalTf {
                emission_scale: -1.0,
                ..PhysicalTf::default()
            },
            PhysicalTf {
                absorption_scale: f64::NAN,
                ..PhysicalTf::default()
            },
            PhysicalTf {
                density_ref: Some(0.0),
                ..PhysicalTf::default()
            },
            PhysicalTf {
                table_size: 1,
                ..PhysicalTf::default()
            },
            PhysicalTf {
                density_ref: Some(1e-60),
                ..PhysicalTf::default()
            },
        ];
        for tf in bad {
            let e = compile(&tf).unwrap_err();
            assert!(matches!(e, Error::InvalidScene { .. }), "{tf:?}: {e}");
        }
        let e = PhysicalOptics::compile(&PhysicalTf::default(), 0.0, 1.0)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("density_ref") && e.contains("\"density\""),
            "{e}"
        );
        assert!(PhysicalOptics::compile(&PhysicalTf::default(), 1.0, 0.0).is_err());
    }

    #[test]
    fn scene_toml_round_trips_with_defaults() {
        let tf: PhysicalTf =
            toml::from_str("filters = [\"B\", \"V\", \"U\"]\nabsorption_scale = 2.0").unwrap();
        assert_eq!(tf.filters, [Filter::B, Filter::V, Filter::U]);
        assert_eq!(tf.absorption_scale, 2.0);
        assert_eq!(tf.temperature_field, "temperature");
        assert_eq!(tf.density_ref, None);
        let text = toml::to_string(&tf).unwrap();
        assert_eq!(toml::from_str::<PhysicalTf>(&text).unwrap(), tf);
        assert!(toml::from_str::<PhysicalTf>("filters = [\"R\", \"Q\", \"B\"]").is_err());
    }
}
