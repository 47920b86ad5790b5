//! The image-quality measurement of issue 15 §2: for each transfer function, the
//! converged reference, ray casting at several steps and the slice baseline at several
//! frame-buffer precisions, each scored against the reference over the whole image and
//! inside the level-boundary mask. Front ends (`amray quality`, the bench suite) call
//! [`measure`], show its progress and write its [`QualityReport`].

use serde::Serialize;

use super::{Mask, Metrics, Reference, level_boundary_mask};
use crate::camera::Camera;
use crate::image::{Exposure, ToneMap};
use crate::optics::{ColormapTf, Opacity, Scale, TransferFunction};
use crate::render::reference::{REFERENCE_STEP, REFERENCE_TERMINATION};
use crate::render::{CpuRenderer, RenderOptions, RenderStats, SlicePrecision, bench_view};
use crate::{Image, Result};

/// What [`measure`] renders.
#[derive(Clone, Debug)]
pub struct QualitySpec {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Ray-casting steps, in units of each level's cell size.
    pub steps: Vec<f64>,
    /// The slices' spacing, in the same units.
    pub slice_step: f64,
    /// The slices' frame-buffer precisions.
    pub precisions: Vec<SlicePrecision>,
    /// Named transfer functions, each measured on its own.
    pub transfer_functions: Vec<(String, TransferFunction)>,
    /// The transfer function (by name) whose images [`Measurement::images`] keeps.
    pub keep_images_of: Option<String>,
}

impl Default for QualitySpec {
    /// The measurement: 760×700, steps 0.25 / 0.5 / 1 / 2, slices at 0.5 in
    /// f32 / f16 / u8, the bench view's colormap and physical transfer functions and
    /// [`figure6_tf`], whose images are kept for the figure.
    fn default() -> QualitySpec {
        QualitySpec {
            width: 760,
            height: 700,
            steps: vec![0.25, 0.5, 1.0, 2.0],
            slice_step: 0.5,
            precisions: SlicePrecision::ALL.to_vec(),
            transfer_functions: vec![
                ("colormap".into(), bench_view::colormap_tf()),
                ("physical".into(), bench_view::physical_tf()),
                ("figure6".into(), figure6_tf()),
            ],
            keep_images_of: Some("figure6".into()),
        }
    }
}

/// A transfer function with highly transparent regions, as the paper's Figure 6: log
/// density through inferno, invisible below 30% of the range, faint (opacity at most
/// 0.05 of a domain-wide optical depth of 4) up to 85%, rising to 0.4 at the densest.
/// Slices composite many nearly transparent layers there, which is where a frame
/// buffer's precision shows.
pub fn figure6_tf() -> TransferFunction {
    TransferFunction::Colormap(ColormapTf {
        colormap: "inferno".into(),
        scale: Scale::Log,
        range: None,
        opacity: Opacity::Linear {
            points: vec![
                [0.0, 0.0],
                [0.3, 0.0],
                [0.35, 0.02],
                [0.85, 0.05],
                [1.0, 0.4],
            ],
        },
        opacity_scale: 4.0,
    })
}

/// How the measurement went: one entry per transfer function.
#[derive(Clone, Debug, Serialize)]
pub struct QualityReport {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// The reference's step (of each level's cell size).
    pub reference_step: f64,
    /// The reference's early-termination opacity.
    pub reference_termination: f64,
    /// Per transfer function.
    pub transfer_functions: Vec<TfQuality>,
}

/// The measurement of one transfer function.
#[derive(Clone, Debug, Serialize)]
pub struct TfQuality {
    /// Its name in the spec.
    pub name: String,
    /// The exposure of the 8-bit metrics' tone map and of the slices' frame buffer:
    /// the reference's auto exposure (99.5th luminance percentile to 1).
    pub exposure: f32,
    /// The linear metrics' peak: the reference's largest channel value.
    pub peak: f64,
    /// Pixels in the level-boundary mask.
    pub mask_pixels: u64,
    /// Seconds the reference took.
    pub reference_seconds: f64,
    /// Samples the reference took.
    pub reference_samples: u64,
    /// One row per renderer and setting.
    pub rows: Vec<Row>,
}

/// One renderer at one setting, scored against the reference.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    /// `raycast` or `slices`.
    pub method: &'static str,
    /// The step or slice spacing.
    pub step: f64,
    /// The slices' frame-buffer precision (`f32`, `f16`, `u8`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub precision: Option<&'static str>,
    /// Render seconds (0 where it failed).
    pub seconds: f64,
    /// Over every pixel (absent where the render failed).
    pub whole: Option<Metrics>,
    /// Inside the level-boundary mask.
    pub boundary: Option<Metrics>,
    /// Why the render failed, where it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl Row {
    /// A short label: `raycast 0.5`, `slices f16`.
    pub fn label(&self) -> String {
        match self.precision {
            Some(p) => format!("slices {p}"),
            None => format!("raycast {}", self.step),
        }
    }
}

/// The images of one transfer function, for figures.
#[derive(Clone, Debug)]
pub struct TfImages {
    /// The transfer function's name.
    pub name: String,
    /// The reference.
    pub reference: Image,
    /// The tone map the 8-bit metrics used.
    pub tone: ToneMap,
    /// The level-boundary mask.
    pub mask: Mask,
    /// Each row's image, in the report's row order (`None` where it failed).
    pub renders: Vec<Option<Image>>,
}

/// The report and the kept images.
#[derive(Clone, Debug)]
pub struct Measurement {
    /// What was measured.
    pub report: QualityReport,
    /// The images of [`QualitySpec::keep_images_of`], if it named a measured function.
    pub images: Option<TfImages>,
}

/// Measure `spec` on `renderer` through `camera`, reporting `progress(stage, done,
/// total)` (stage: e.g. `colormap reference`, `physical raycast 0.5`; rows of pixels or
/// tiles). A slice render that fails is a row with a note, and the measurement goes on.
pub fn measure(
    renderer: &CpuRenderer,
    camera: &Camera,
    spec: &QualitySpec,
    progress: &(dyn Fn(&str, u64, u64) + Sync),
) -> Result<Measurement> {
    let (w, h) = (spec.width, spec.height);
    let mut report = QualityReport {
        width: w,
        height: h,
        reference_step: REFERENCE_STEP,
        reference_termination: REFERENCE_TERMINATION,
        transfer_functions: Vec::new(),
    };
    let mut kept = None;
    for (name, tf) in &spec.transfer_functions {
        let optics = renderer.optics(tf)?;
        let base = RenderOptions::default();
        let stage = format!("{name} reference");
        let (reference, ref_stats) =
            renderer.render_reference_with_progress(camera, w, h, &optics, &base, &|d, t| {
                progress(&stage, d, t)
            })?;
        let exposure = Exposure::Auto.resolve(&reference);
        let tone = ToneMap {
            exposure,
            ..ToneMap::default()
        };
        let mask = level_boundary_mask(renderer, camera, w, h, &optics)?;
        let scorer = Reference::new(&reference, tone);
        let mut rows = Vec::new();
        let mut renders = Vec::new();
        let keep = spec.keep_images_of.as_deref() == Some(name);
        // A failed render is a row with a note (the slices may not exist yet); the
        // ray caster's errors stop the measurement (see the loop below).
        let mut add = |method: &'static str,
                       step: f64,
                       precision: Option<SlicePrecision>,
                       result: Result<(Image, RenderStats)>|
         -> Result<()> {
            let precision = precision.map(SlicePrecision::name);
            let (row, image) = match result {
                Ok((image, stats)) => {
                    let row = Row {
                        method,
                        step,
                        precision,
                        seconds: stats.seconds,
                        whole: Some(scorer.compare(&image, None)?),
                        boundary: Some(scorer.compare(&image, Some(&mask))?),
                        note: None,
                    };
                    (row, Some(image))
                }
                Err(e) => {
                    let row = Row {
                        method,
                        step,
                        precision,
                        seconds: 0.0,
                        whole: None,
                        boundary: None,
                        note: Some(e.to_string()),
                    };
                    (row, None)
                }
            };
            if keep {
                renders.push(image);
            }
            rows.push(row);
            Ok(())
        };
        for &step in &spec.steps {
            let opts = RenderOptions { step, ..base };
            let stage = format!("{name} raycast {step}");
            let r = renderer
                .render_with_progress(camera, w, h, &optics, &opts, &|d, t| progress(&stage, d, t));
            add("raycast", step, None, Ok(r?))?;
        }
        for &p in &spec.precisions {
            let opts = RenderOptions {
                step: spec.slice_step,
                slice_precision: p,
                ..base
            };
            progress(&format!("{name} slices {}", p.name()), 0, 1);
            let r = renderer.render_slices(camera, w, h, &optics, &opts, exposure);
            add("slices", spec.slice_step, Some(p), r)?;
        }
        report.transfer_functions.push(TfQuality {
            name: name.clone(),
            exposure,
            peak: scorer.peak(),
            mask_pixels: mask.count(),
            reference_seconds: ref_stats.seconds,
            reference_samples: ref_stats.samples,
            rows,
        });
        if keep {
            kept = Some(TfImages {
                name: name.clone(),
                reference,
                tone,
                mask,
                renders,
            });
        }
    }
    Ok(Measurement {
        report,
        images: kept,
    })
}
