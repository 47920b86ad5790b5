//! The bench suite's result as written to `bench/results/<machine>.json`: where it ran,
//! the settings, and per preset the kD build, each backend's frame rates (median and
//! spread) or why a backend has none, and the CPU and GPU detail numbers.

use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::machine::MachineInfo;
use super::stats::Spread;

/// One run of the suite.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SuiteReport {
    /// Where and when.
    #[serde(flatten)]
    pub machine: MachineInfo,
    /// The GPU adapter, when a GPU backend ran.
    pub adapter: Option<Adapter>,
    /// Image size.
    pub width: u32,
    pub height: u32,
    /// Timed frames per measurement, after one warm-up frame.
    pub repeat: u32,
    /// Seconds of timed frames after which a measurement stopped repeating.
    pub budget_s: f64,
    /// Ray-casting step (and slice spacing), in cells of each level.
    pub step: f64,
    /// The slice backends' frame-buffer precision.
    pub slice_precision: String,
    /// The GPU's brick format and storage.
    pub gpu_bricks: String,
    pub gpu_storage: String,
    /// One entry per preset, in the order run.
    pub presets: Vec<PresetReport>,
    /// Wall-clock seconds of the whole suite.
    pub total_s: f64,
}

/// The GPU adapter a run used.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adapter {
    pub name: String,
    pub backend: String,
    pub device_type: String,
    /// Driver name and version.
    pub driver: String,
    pub shader_f64: bool,
    pub timestamp_query: bool,
}

/// One preset's numbers.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PresetReport {
    pub preset: String,
    /// Patches (the paper's "subgrids").
    pub patches: usize,
    pub cells: u64,
    /// Leaves of the kD-tree.
    pub leaves: usize,
    /// Building the hierarchy's boxes (fields are lazy).
    pub generate_s: f64,
    /// `Partition::build`, over several builds.
    pub kd_build_ms: Spread,
    /// Building the density bricks the renderers share.
    pub bricks_s: f64,
    /// One row per backend asked for.
    pub rows: Vec<Row>,
    /// The CPU ray caster's detail numbers, when the CPU ran.
    pub cpu_detail: Option<CpuDetail>,
    /// The GPU ray caster's detail numbers, when the GPU ran.
    pub gpu_detail: Option<GpuDetail>,
}

impl PresetReport {
    /// The row of `backend`, if it was asked for.
    pub fn row(&self, backend: &str) -> Option<&Row> {
        self.rows.iter().find(|r| r.backend == backend)
    }
}

/// One backend on one preset: its frame rate over the repeats, or a note saying why
/// there is none.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    /// `cpu`, `gpu`, `slices-cpu` or `slices-gpu`.
    pub backend: String,
    /// Frames per second, one value per timed frame.
    pub fps: Option<Spread>,
    /// Samples per second (millions), median over the frames.
    pub msamples_per_s: Option<f64>,
    pub samples_per_frame: Option<u64>,
    /// Why the backend was skipped or failed, or what else to know about its numbers.
    pub note: Option<String>,
}

impl Row {
    /// A row without numbers.
    pub fn skipped(backend: &str, note: String) -> Row {
        Row {
            backend: backend.into(),
            fps: None,
            msamples_per_s: None,
            samples_per_frame: None,
            note: Some(note),
        }
    }
}

/// What the CPU ray caster's numbers mean beyond its fps: the issue-4 cost ratio of the
/// physical model and what the ray-packet loop gains over the scalar one.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CpuDetail {
    /// The CPU sample loop `fps` was measured with.
    pub kernel: String,
    /// The physical transfer function on the same view.
    pub physical_fps: Spread,
    /// Time per sample of the physical model over that of the colormap, both without
    /// early termination so that they take the same samples (issue 4: at most 1.5).
    pub physical_cost_ratio: f64,
    /// The colormap frames with the one-sample-at-a-time loop (`Kernel::Scalar`).
    pub scalar_fps: Spread,
    /// Median fps over median scalar fps.
    pub packets_speedup: f64,
}

/// The GPU ray caster's numbers beyond its fps.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GpuDetail {
    /// The compute pass alone (timestamp queries); absent without timestamps.
    pub kernel_ms: Option<Spread>,
    /// The one-time brick upload.
    pub upload_s: f64,
    pub uploaded_bytes: u64,
    /// GPU memory in all, and the bricks'.
    pub gpu_bytes: u64,
    pub brick_gpu_bytes: u64,
    /// Largest radiance difference to the CPU's image, over the image maximum.
    pub max_error_of_max: f32,
}

impl SuiteReport {
    /// Write as pretty JSON to `path`, atomically (temp file + rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        let mut text = serde_json::to_string_pretty(self)?;
        text.push('\n');
        amray::io::write_atomic(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))
    }
}
