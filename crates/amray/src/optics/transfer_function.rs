//! Transfer functions as the user describes them (and scene files store them): a closed
//! set that every renderer, CPU or GPU, knows how to evaluate.

use serde::{Deserialize, Serialize};

use super::Opacity;
use super::physical::PhysicalTf;

/// How field values map to the unit interval before colour and opacity look-up.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// `t = (v - lo) / (hi - lo)`.
    #[default]
    Linear,
    /// `t = (log10 v - log10 lo) / (log10 hi - log10 lo)`; values ≤ 0 map to 0.
    Log,
}

/// A colormap transfer function: RGB colour from a named colormap and a grey opacity
/// curve, both over the mapped value `t`.
///
/// The extinction is `κ(t) = opacity(t) · opacity_scale / L` (per unit length, `L` the
/// domain's largest extent), so `opacity_scale` is the optical depth of a domain-wide
/// slab at opacity 1. The emission is `ε = colour(t) · κ(t)`: an opaque region shows its
/// colour, a thin one adds `colour · κ · length`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ColormapTf {
    /// Colormap name (see [`COLORMAP_NAMES`](super::COLORMAP_NAMES)); `_r` reverses.
    pub colormap: String,
    /// Linear or logarithmic mapping.
    pub scale: Scale,
    /// Field range mapped to `[0, 1]`; the field's min and max when absent.
    pub range: Option<[f64; 2]>,
    /// Opacity over `t`.
    pub opacity: Opacity,
    /// Optical depth of a domain-wide slab at opacity 1.
    pub opacity_scale: f64,
}

impl Default for ColormapTf {
    fn default() -> ColormapTf {
        ColormapTf {
            colormap: "viridis".into(),
            scale: Scale::Linear,
            range: None,
            opacity: Opacity::default(),
            opacity_scale: 10.0,
        }
    }
}

/// What a sampled value contributes to a ray.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TransferFunction {
    /// Emission equals the field value in every channel, no absorption: the image is the
    /// line integral of the field, like yt's projections.
    Projection,
    /// Colormap colour and grey opacity.
    Colormap(ColormapTf),
    /// The paper's physical model: blackbody colour of the temperature through three
    /// filters, emission and Rayleigh-like extinction proportional to density. Samples
    /// two fields (its own `density_field` and `temperature_field`), not the render's.
    Physical(PhysicalTf),
}

impl TransferFunction {
    /// The kind's name as scene files and the command line spell it.
    pub fn name(&self) -> &'static str {
        match self {
            TransferFunction::Projection => "projection",
            TransferFunction::Colormap(_) => "colormap",
            TransferFunction::Physical(_) => "physical",
        }
    }

    /// The fields this transfer function samples, given the render's field: that field
    /// for projection and colormap, the density and temperature fields (in that order:
    /// the first is the one empty-space skipping tests) for the physical model.
    pub fn fields<'a>(&'a self, field: &'a str) -> Vec<&'a str> {
        match self {
            TransferFunction::Projection | TransferFunction::Colormap(_) => vec![field],
            TransferFunction::Physical(p) => vec![&p.density_field, &p.temperature_field],
        }
    }
}

impl Default for TransferFunction {
    fn default() -> TransferFunction {
        TransferFunction::Colormap(ColormapTf::default())
    }
}
