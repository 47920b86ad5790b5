//! The synthetic "first star" generator: the built-in dataset for demos, tests and
//! benchmarks.
//!
//! A [`Model`] is an analytic scene in the unit cube (clumpy gas, a dense halo with
//! filaments, a hot ionised bubble and its shock shell around the first star), fixed by
//! a seed and evaluable at any point. A [`Preset`] builds an AMR hierarchy over it top
//! down: each level is flagged by overdensity and gradients, the flags are clustered
//! with Berger–Rigoutsos ([`cluster`]), and the boxes are refined into the next level.
//! Field values are computed lazily per patch by [`SynthSource`] as point samples of
//! the model at [`sample_position`]s, so tests can recompute every value exactly.
//!
//! ```
//! use amray::synth::{Model, Preset, SynthOptions, sample_position};
//! let opts = SynthOptions::default();
//! let (h, report) = Preset::Data1.generate_with_report(&opts).unwrap();
//! assert_eq!(h.num_patches(), report.total_patches());
//! let lev = &h.levels()[1];
//! let p = lev.patches()[0].bx;
//! let x = sample_position(h.geometry().prob_lo, lev.dx(), h.centering(), p.lo);
//! let stored = h.read_field(1, 0, "density").unwrap()[0];
//! assert_eq!(stored, Model::new(opts.seed).density(x) as f32);
//! ```

mod berger_rigoutsos;
mod cube_map;
mod flagging;
mod grid;
mod model;
mod noise;
mod presets;
mod refine;
mod source;

use std::sync::Arc;

pub use berger_rigoutsos::{ClusterParams, Flags, cluster};
pub use cube_map::CubeMap;
pub use model::{Model, Quantity, Sample, T_COLD, T_HOT, T_SHELL};
pub use noise::{Fbm, gradient};
pub use presets::Preset;
pub use refine::{LevelReport, RefinementReport};
pub use source::{FIELDS, SynthSource, sample_position};

use crate::{Centering, Geometry, Hierarchy, HierarchyDesc, Result};

/// The seed of [`SynthOptions::default`] (the paper's year).
pub const DEFAULT_SEED: u64 = 2006;

/// Generation options.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SynthOptions {
    /// Random seed of the [`Model`]; the same seed gives identical boxes and values.
    pub seed: u64,
    /// Cell-centred samples, or vertex-centred ones (`n + 1` per axis, at cell corners).
    pub centering: Centering,
    /// Build at most this many levels (the root counts as one); `None` builds all of
    /// the preset's levels. Useful to get a small hierarchy fast.
    pub max_levels: Option<usize>,
}

impl Default for SynthOptions {
    fn default() -> SynthOptions {
        SynthOptions {
            seed: DEFAULT_SEED,
            centering: Centering::Cell,
            max_levels: None,
        }
    }
}

impl Preset {
    /// Build the hierarchy (see [`Preset::generate_with_report`]).
    pub fn generate(&self, opts: &SynthOptions) -> Result<Hierarchy> {
        Ok(self.generate_with_report(opts)?.0)
    }

    /// Build the hierarchy over [`Model::new(opts.seed)`](Model::new), and report per
    /// level how many patches, cells and flagged cells it has and how efficient the
    /// clustering was. Field values are not computed here but when patches are read.
    pub fn generate_with_report(
        &self,
        opts: &SynthOptions,
    ) -> Result<(Hierarchy, RefinementReport)> {
        let model = Model::new(opts.seed);
        let built = refine::build(&model, &self.plan(), opts.max_levels.unwrap_or(usize::MAX));
        let desc = HierarchyDesc {
            origin: format!("synth:{}", self.name()),
            geometry: Geometry {
                prob_lo: [0.0; 3],
                prob_hi: [1.0; 3],
                domain: built.domain,
            },
            ratios: built.ratios,
            patches: built.patches,
            fields: FIELDS.iter().map(|s| s.to_string()).collect(),
            centering: opts.centering,
            time: 0.0,
        };
        let source = SynthSource::new(model, &desc);
        let h = Hierarchy::new(desc, Arc::new(source))?;
        Ok((h, built.report))
    }
}
