//! Time series: several outputs of one simulation rendered alike. Outputs are put in time
//! order, the transfer function's range is fixed to the series' global one (so a colour
//! means the same value in every frame), and each output gets a label (its time, or a
//! cosmological output's redshift). Only metadata stay open for every output: a renderer
//! (and its bricks) exists for one output at a time, so peak memory is that of the
//! largest output, not of the sum.

use std::path::PathBuf;

use crate::image::{Exposure, Image, ToneMap};
use crate::io::{self, Dataset};
use crate::optics::{Scale, TransferFunction, ValueSpace};
use crate::render::{CpuRenderer, MemoryBudget, Residency};
use crate::scene::{DataSource, Provenance, Scene};
use crate::{Error, Result};

/// One output of a series: where it came from and its opened (lazy) dataset.
#[derive(Clone, Debug)]
pub struct SeriesOutput {
    /// The source, as a scene's `[data]`.
    pub source: DataSource,
    /// Metadata and lazily read fields.
    pub dataset: Dataset,
}

impl SeriesOutput {
    /// The simulation time (code units).
    pub fn time(&self) -> f64 {
        self.dataset.time()
    }

    /// The label drawn on its frames: see [`label`].
    pub fn label(&self) -> String {
        label(self.time(), self.dataset.redshift)
    }

    /// A CPU renderer of `field` (its partition and that field's bricks, or their
    /// summaries under a memory budget).
    pub fn renderer(&self, field: &str, budget: Option<MemoryBudget>) -> Result<CpuRenderer> {
        let residency = Residency {
            memory_budget: budget,
            share: None,
        };
        CpuRenderer::with_residency(&self.dataset.hierarchy, field, residency)
    }
}

/// The label of an output: `z = 15.000` for a cosmological one (as yt's timestamp with
/// redshift), else `t = ...` in code time, fixed-point where that reads well.
pub fn label(time: f64, redshift: Option<f64>) -> String {
    match redshift {
        Some(z) => format!("z = {z:.3}"),
        None if time == 0.0 || (1e-3..1e5).contains(&time.abs()) => format!("t = {time:.4}"),
        None => format!("t = {time:.3e}"),
    }
}

/// The range a series fixed: which field, and its global `[min, max]`.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedRange {
    /// The field whose range was measured.
    pub field: String,
    /// Its minimum and maximum over every output's bricks.
    pub range: [f64; 2],
}

/// Outputs in time order.
#[derive(Clone, Debug)]
pub struct Series {
    outputs: Vec<SeriesOutput>,
}

impl Series {
    /// Open every source (metadata only) and sort them by time; equal times keep their
    /// order.
    pub fn open(sources: impl IntoIterator<Item = DataSource>) -> Result<Series> {
        let mut outputs = sources
            .into_iter()
            .map(|source| {
                let dataset = source.open()?;
                Ok(SeriesOutput { source, dataset })
            })
            .collect::<Result<Vec<_>>>()?;
        if outputs.is_empty() {
            return Err(Error::InvalidSetting {
                setting: "data".into(),
                what: "the series has no outputs".into(),
            });
        }
        outputs.sort_by(|a, b| a.time().total_cmp(&b.time()));
        Ok(Series { outputs })
    }

    /// The outputs, earliest first (never empty).
    pub fn outputs(&self) -> &[SeriesOutput] {
        &self.outputs
    }

    /// The earliest output.
    pub fn first(&self) -> &SeriesOutput {
        &self.outputs[0]
    }

    /// Check that every output has the fields `scene` samples.
    pub fn check_fields(&self, scene: &Scene, provenance: &Provenance) -> Result<()> {
        self.outputs
            .iter()
            .try_for_each(|o| scene.check_fields(&o.dataset.hierarchy, provenance))
    }

    /// Fix the transfer function's open range to the series' global one: a colormap
    /// without a range gets the global min and max of its field, a physical model
    /// without a reference density the global maximum of its density. Each output's
    /// bricks are built in turn and dropped (latest first), except the earliest's, whose
    /// renderer is returned to render with: at most one output's bricks are resident at a
    /// time. `progress(done, total)` counts outputs.
    pub fn fix_range(
        &self,
        scene: &mut Scene,
        progress: &dyn Fn(usize, usize),
    ) -> Result<(Option<FixedRange>, CpuRenderer)> {
        let range_field = match &scene.transfer_function {
            TransferFunction::Colormap(c) if c.range.is_none() => Some(scene.field.clone()),
            TransferFunction::Physical(p) if p.density_ref.is_none() => {
                Some(p.density_field.clone())
            }
            _ => None,
        };
        let n = self.outputs.len();
        let Some(field) = range_field else {
            progress(n, n);
            return Ok((
                None,
                self.first()
                    .renderer(&scene.field, scene.render.memory_budget)?,
            ));
        };
        let mut global = [f64::INFINITY, f64::NEG_INFINITY];
        let mut first = None;
        for (done, out) in self.outputs.iter().rev().enumerate() {
            // Free the previous output's bricks before building the next one's.
            drop(first.take());
            let renderer = out.renderer(&scene.field, scene.render.memory_budget)?;
            let h = &out.dataset.hierarchy;
            let [lo, hi] = renderer
                .field_bricks(h.field_index(&field)?, ValueSpace::Linear)?
                .data_range();
            global = [global[0].min(lo), global[1].max(hi)];
            // The earliest output comes last: its renderer is the only one kept.
            first = Some(renderer);
            progress(done + 1, n);
        }
        match &mut scene.transfer_function {
            TransferFunction::Colormap(c) => c.range = Some(checkable_range(global, c.scale)),
            // A maximum that cannot be ρ_ref stays open: compiling the optics then says
            // to set density_ref.
            TransferFunction::Physical(p) if global[1].is_finite() && global[1] > 0.0 => {
                p.density_ref = Some(global[1])
            }
            TransferFunction::Physical(_) | TransferFunction::Projection => {}
        }
        let first = first.expect("a series has at least one output");
        Ok((
            Some(FixedRange {
                field,
                range: global,
            }),
            first,
        ))
    }
}

/// The data range `[lo, hi]` as the range a colormap would map it with, written so that
/// it passes [`Scene::check`] (a saved scene must load again): on a log scale a `lo <= 0`
/// becomes `hi · 1e-6`, and an empty range one unit (a decade on a log scale) wide, as
/// compiling the optics from the data range does.
fn checkable_range([lo, hi]: [f64; 2], scale: Scale) -> [f64; 2] {
    let log = scale == Scale::Log;
    let lo = if log && lo <= 0.0 && hi > 0.0 {
        hi * 1e-6
    } else {
        lo
    };
    match (lo < hi, log) {
        (true, _) => [lo, hi],
        (false, true) if lo > 0.0 => [lo, lo * 10.0],
        _ => [lo, lo + 1.0],
    }
}

/// The tone map of every frame of a series: the scene's `tone`, with `exposure` applied;
/// `auto` is measured once, on the image `first_frame` renders, so that frames stay
/// comparable.
pub fn series_tone_map<E>(
    mut tone: ToneMap,
    exposure: Option<Exposure>,
    first_frame: impl FnOnce() -> std::result::Result<Image, E>,
) -> std::result::Result<ToneMap, E> {
    match exposure {
        Some(Exposure::Fixed(e)) => tone.exposure = e,
        Some(Exposure::Auto) => tone.exposure = Exposure::Auto.resolve(&first_frame()?),
        None => {}
    }
    Ok(tone)
}

/// Expand the dataset paths of a time series: a path is kept as given, a shell-style
/// pattern (`*`, `?`, `[`) is expanded. A pattern's matches that are no dataset
/// (`DD*/DD*` also matches `.hierarchy` and `.cpuNNNN` files) are dropped, and an Enzo
/// output matched through several of its files counts once.
pub fn expand_outputs(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = Vec::new();
    for path in paths {
        let text = path.to_string_lossy();
        if !text.contains(['*', '?', '[']) {
            out.push(path.clone());
            continue;
        }
        let bad = |what: String| Error::InvalidSetting {
            setting: format!("pattern {text:?}"),
            what,
        };
        let matches = glob::glob(&text)
            .map_err(|e| bad(format!("bad pattern: {e}")))?
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| bad(e.to_string()))?;
        let mut found = Vec::new();
        for m in &matches {
            // The canonical path: an Enzo output matched through its files counts once.
            let key = io::detect_dataset(m).ok().map(|d| d.path);
            if let Some(k) = key.filter(|k| !found.contains(k) && !out.contains(k)) {
                found.push(k);
            }
        }
        if found.is_empty() {
            return Err(bad(format!(
                "no dataset matches ({} paths matched, none an AMReX plotfile or Enzo output)",
                matches.len()
            )));
        }
        out.extend(found);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_ranges_are_ranges_a_scene_accepts() {
        assert_eq!(checkable_range([1.0, 2.0], Scale::Log), [1.0, 2.0]);
        assert_eq!(checkable_range([0.0, 2.0], Scale::Log), [2e-6, 2.0]);
        assert_eq!(checkable_range([3.0, 3.0], Scale::Log), [3.0, 30.0]);
        assert_eq!(checkable_range([3.0, 3.0], Scale::Linear), [3.0, 4.0]);
        assert_eq!(checkable_range([-1.0, 2.0], Scale::Linear), [-1.0, 2.0]);
    }

    #[test]
    fn labels_show_the_redshift_of_a_cosmological_output() {
        assert_eq!(label(2.5, Some(15.0)), "z = 15.000");
        assert_eq!(label(2.5, None), "t = 2.5000");
        assert_eq!(label(3.2e13, None), "t = 3.200e13");
    }

    #[test]
    fn outputs_are_sorted_by_time_and_ranges_fixed_over_all() {
        // Synthetic outputs all have time 0, so the order is the given one; two seeds
        // give two different density ranges.
        let series = Series::open([
            DataSource::synth("data1", Some(1)),
            DataSource::synth("data1", Some(2)),
        ])
        .unwrap();
        let mut scene = Scene::for_dataset(
            &series.first().dataset.hierarchy,
            series.first().source.clone(),
        );
        let (fixed, _) = series.fix_range(&mut scene, &|_, _| {}).unwrap();
        let fixed = fixed.unwrap();
        let ranges: Vec<[f64; 2]> = series
            .outputs()
            .iter()
            .map(|o| {
                o.renderer("density", None)
                    .unwrap()
                    .field_bricks(0, ValueSpace::Linear)
                    .unwrap()
                    .data_range()
            })
            .collect();
        assert_ne!(ranges[0], ranges[1]);
        let lo = ranges[0][0].min(ranges[1][0]);
        let hi = ranges[0][1].max(ranges[1][1]);
        assert_eq!(fixed.range, [lo, hi]);
        let TransferFunction::Colormap(c) = &scene.transfer_function else {
            panic!("the default transfer function is a colormap");
        };
        assert_eq!(c.range, Some([lo, hi]));
    }
}
