//! The bench suite: per preset, the hierarchy, the kD build (median of several), the
//! bricks the renderers share, then every backend asked for on the bench view
//! (`amray::render::bench_view`), one warm-up frame and `repeat` timed ones each (fewer
//! once a measurement's time budget is spent: the spread's `n` says how many). A
//! backend that cannot run (no adapter, not built yet) gets a row with a note instead of
//! failing the suite.

use std::time::Instant;

use anyhow::{Result, bail};
use indicatif::ProgressBar;

use amray::camera::Camera;
use amray::image::Exposure;
use amray::optics::Optics;
use amray::partition::Partition;
use amray::render::{CpuRenderer, RenderOptions, RenderStats, bench_view};
use amray::synth::{Preset, SynthOptions};
use amray::{Hierarchy, Image};
use amray_gpu::{GpuRenderer, Renderer, SliceRenderer};

use super::SuiteBackend;
use super::cpu_detail;
use super::machine::MachineInfo;
use super::report::{Adapter, GpuDetail, PresetReport, Row, SuiteReport};
use super::stats::Spread;
use crate::commands::gpu::GpuArgs;

/// What the suite measures.
pub struct Settings {
    pub presets: Vec<Preset>,
    pub backends: Vec<SuiteBackend>,
    pub repeat: u32,
    pub size: (u32, u32),
    pub gpu: GpuArgs,
    pub machine: Option<String>,
    /// Seconds of timed frames after which a measurement stops repeating.
    pub budget_s: f64,
}

/// Repeats `repeat` times, fewer once `budget_s` seconds of timed frames are spent (a
/// software GPU adapter takes minutes per data4 frame); the first always runs. The
/// steps left out are ticked off, so the progress bar stays exact.
pub struct Repeats<'a> {
    pub repeat: u32,
    pub budget_s: f64,
    pub tick: &'a dyn Fn(),
}

impl Repeats<'_> {
    /// Call `frame` (giving its seconds) until done, ticking once per call.
    pub fn run(&self, mut frame: impl FnMut() -> Result<f64>) -> Result<()> {
        let mut spent = 0.0;
        for i in 0..self.repeat {
            if i > 0 && spent >= self.budget_s {
                for _ in i..self.repeat {
                    (self.tick)();
                }
                break;
            }
            spent += frame()?;
            (self.tick)();
        }
        Ok(())
    }
}

/// kD-tree builds per preset: one build of data1 is tens of microseconds, below this
/// machine's noise, and data4's is a quarter of a second.
const KD_BUILDS: usize = 7;

/// The scale of the slice frame buffer's radiance: timing does not depend on it (the
/// image-quality measurements choose it as docs/design.md §7.1 says).
const SLICE_SCALE: f32 = 1.0;

/// Frames the CPU detail numbers take per measurement: at most three, since the scalar
/// loop is four times slower than the packet loop.
fn detail_frames(repeat: u32) -> u32 {
    repeat.min(3)
}

/// Steps of the progress bar: per preset its set-up, and every frame rendered.
pub fn steps(s: &Settings) -> u64 {
    let per_backend: u64 = s
        .backends
        .iter()
        .map(|b| {
            let frames = 1 + s.repeat as u64;
            match b {
                SuiteBackend::Cpu => frames + cpu_detail::frames_measured(detail_frames(s.repeat)),
                SuiteBackend::Gpu => frames + 1,
                _ => frames,
            }
        })
        .sum();
    s.presets.len() as u64 * (1 + per_backend)
}

/// Whether the GPU could be opened, remembered over presets so that a missing adapter
/// is looked for once.
enum GpuState {
    Untried,
    Failed(String),
    Opened,
}

/// Run the suite, advancing `bar` once per step of [`steps`].
pub fn run(s: &Settings, bar: &ProgressBar) -> Result<SuiteReport> {
    let start = Instant::now();
    let opts = RenderOptions::default();
    let mut gpu_state = GpuState::Untried;
    let mut adapter = None;
    let mut presets = Vec::new();
    for &preset in &s.presets {
        bar.set_message(format!("{preset} set-up"));
        let t = Instant::now();
        let h = preset.generate(&SynthOptions::default())?;
        let generate_s = t.elapsed().as_secs_f64();
        let kd_build_ms = kd_build_ms(&h);
        let cpu = CpuRenderer::new(&h, "density")?;
        let bricks_s = cpu.brick_seconds;
        let mut renderer = open_renderer(s, cpu, &mut gpu_state)?;
        if let (Some(g), None) = (gpu_of(&mut renderer), &adapter) {
            adapter = Some(adapter_of(g));
        }
        bar.inc(1);
        let camera = bench_view::camera(h.geometry());
        let optics = renderer.optics(&bench_view::colormap_tf())?;
        let mut report = PresetReport {
            preset: preset.name().into(),
            patches: h.num_patches(),
            cells: h.levels().iter().map(|l| l.num_cells()).sum(),
            leaves: renderer.cpu().partition().blocks().len(),
            generate_s,
            kd_build_ms,
            bricks_s,
            rows: Vec::new(),
            cpu_detail: None,
            gpu_detail: None,
        };
        let view = View {
            camera: &camera,
            optics: &optics,
            opts: &opts,
            size: s.size,
            repeat: s.repeat,
            budget_s: s.budget_s,
        };
        for &backend in &s.backends {
            bar.set_message(format!("{preset} {}", backend.name()));
            let tick = || bar.inc(1);
            let row = match backend {
                SuiteBackend::Cpu => {
                    let cpu = renderer.cpu();
                    let row = view.row(backend, &tick, |v| cpu_frame(cpu, v))?;
                    if let Some(fps) = &row.fps {
                        report.cpu_detail = Some(cpu_detail::measure(
                            cpu,
                            &camera,
                            s.size,
                            &optics,
                            fps,
                            &Repeats {
                                repeat: detail_frames(s.repeat),
                                budget_s: s.budget_s,
                                tick: &tick,
                            },
                        )?);
                    }
                    row
                }
                SuiteBackend::Gpu => match gpu_of(&mut renderer) {
                    // A GPU failure (out of memory on a large preset, say) is the
                    // row's note; the suite goes on.
                    Some(g) => match gpu_rows(g, &view, &tick) {
                        Ok((row, detail)) => {
                            report.gpu_detail = Some(detail);
                            row
                        }
                        Err(e) => Row::skipped(backend.name(), format!("failed: {e:#}")),
                    },
                    None => no_gpu(backend, &gpu_state),
                },
                SuiteBackend::SlicesCpu => {
                    let cpu = renderer.cpu();
                    view.row(backend, &tick, |v| {
                        Ok(cpu.render_slices(
                            v.camera,
                            v.size.0,
                            v.size.1,
                            v.optics,
                            v.opts,
                            SLICE_SCALE,
                        )?)
                    })?
                }
                SuiteBackend::SlicesGpu => match &mut renderer {
                    Renderer::SlicesGpu(slices, _) => view.row(backend, &tick, |v| {
                        Ok(slices.render(
                            v.camera,
                            v.size.0,
                            v.size.1,
                            v.optics,
                            v.opts,
                            SLICE_SCALE,
                        )?)
                    })?,
                    _ => no_gpu(backend, &gpu_state),
                },
            };
            // A skipped or failed backend renders nothing: its steps are done.
            if row.fps.is_none() {
                bar.inc(backend_steps(s, backend));
            }
            report.rows.push(row);
        }
        presets.push(report);
    }
    bar.finish_and_clear();
    Ok(SuiteReport {
        machine: MachineInfo::here(s.machine.as_deref()),
        adapter,
        width: s.size.0,
        height: s.size.1,
        repeat: s.repeat,
        budget_s: s.budget_s,
        step: opts.step,
        slice_precision: opts.slice_precision.name().into(),
        gpu_bricks: s.gpu.gpu_bricks.format().name().into(),
        gpu_storage: s.gpu.gpu_storage.storage().name().into(),
        presets,
        total_s: start.elapsed().as_secs_f64(),
    })
}

/// Steps of one backend on one preset (for skipped rows).
fn backend_steps(s: &Settings, backend: SuiteBackend) -> u64 {
    let one = Settings {
        presets: vec![Preset::Data1],
        backends: vec![backend],
        repeat: s.repeat,
        size: s.size,
        gpu: s.gpu,
        machine: None,
        budget_s: s.budget_s,
    };
    steps(&one) - 1
}

/// Median and spread of `KD_BUILDS` builds of the tree, in milliseconds.
fn kd_build_ms(h: &Hierarchy) -> Spread {
    let times: Vec<f64> = (0..KD_BUILDS)
        .map(|_| {
            let t = Instant::now();
            std::hint::black_box(Partition::build(h));
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    Spread::of(&times).expect("KD_BUILDS is positive and times are finite")
}

/// The renderer for this preset: the GPU one when a GPU backend is asked for and an
/// adapter works (its CPU side serves the CPU backends), else the CPU one.
fn open_renderer(s: &Settings, cpu: CpuRenderer, state: &mut GpuState) -> Result<Renderer> {
    let wants_gpu = s.backends.contains(&SuiteBackend::Gpu);
    let wants_slices = s.backends.contains(&SuiteBackend::SlicesGpu);
    let wants_gpu = wants_gpu || wants_slices;
    if !wants_gpu || matches!(state, GpuState::Failed(_)) {
        return Ok(Renderer::Cpu(Box::new(cpu)));
    }
    let (renderer, choice) = Renderer::from_cpu(amray_gpu::Backend::Auto, s.gpu.options(), cpu)?;
    if let Renderer::Cpu(_) = renderer {
        if std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1") {
            bail!(
                "AMRAY_REQUIRE_GPU=1 but the GPU cannot be used: {}",
                choice.reason
            );
        }
        *state = GpuState::Failed(choice.reason);
    } else {
        *state = GpuState::Opened;
    }
    // The slice renderer wraps the ray caster and shares its device and bricks.
    Ok(match renderer {
        Renderer::Gpu(g) if wants_slices => {
            Renderer::SlicesGpu(Box::new(SliceRenderer::new(*g)?), Exposure::Fixed(1.0))
        }
        r => r,
    })
}

/// The GPU ray caster of `r`, if it has one (the slice renderer keeps one).
fn gpu_of(r: &mut Renderer) -> Option<&mut GpuRenderer> {
    match r {
        Renderer::Gpu(g) => Some(g),
        Renderer::SlicesGpu(s, _) => Some(s.gpu_mut()),
        _ => None,
    }
}

/// The row of a GPU backend when no GPU could be used.
fn no_gpu(backend: SuiteBackend, state: &GpuState) -> Row {
    let why = match state {
        GpuState::Failed(why) => why.clone(),
        _ => "no GPU renderer".into(),
    };
    Row::skipped(backend.name(), format!("skipped: {why}"))
}

fn adapter_of(g: &GpuRenderer) -> Adapter {
    let r = &g.context().report;
    Adapter {
        name: r.name.clone(),
        backend: r.backend.clone(),
        device_type: r.device_type.clone(),
        driver: format!("{} ({})", r.driver, r.driver_info),
        shader_f64: r.shader_f64,
        timestamp_query: r.timestamp_query,
    }
}

/// What every backend renders: the bench view at one size.
struct View<'a> {
    camera: &'a Camera,
    optics: &'a Optics,
    opts: &'a RenderOptions,
    size: (u32, u32),
    repeat: u32,
    budget_s: f64,
}

impl View<'_> {
    /// A warm-up frame, then `repeat` timed ones; a failure becomes the row's note.
    fn row(
        &self,
        backend: SuiteBackend,
        tick: &dyn Fn(),
        mut frame: impl FnMut(&Self) -> Result<(Image, RenderStats)>,
    ) -> Result<Row> {
        if let Err(e) = frame(self) {
            return Ok(Row::skipped(backend.name(), format!("failed: {e:#}")));
        }
        tick();
        let mut stats = Vec::new();
        let timed = self.repeats(tick).run(|| {
            let st = frame(self)?.1;
            stats.push(st);
            Ok(st.seconds)
        });
        if let Err(e) = timed {
            return Ok(Row::skipped(backend.name(), format!("failed: {e:#}")));
        }
        Ok(row_of(backend, &stats))
    }

    fn repeats<'a>(&self, tick: &'a dyn Fn()) -> Repeats<'a> {
        Repeats {
            repeat: self.repeat,
            budget_s: self.budget_s,
            tick,
        }
    }
}

fn cpu_frame(cpu: &CpuRenderer, v: &View) -> Result<(Image, RenderStats)> {
    Ok(cpu.render(v.camera, v.size.0, v.size.1, v.optics, v.opts)?)
}

/// The row of `stats`, one per timed frame.
fn row_of(backend: SuiteBackend, stats: &[RenderStats]) -> Row {
    let fps: Vec<f64> = stats.iter().map(|s| 1.0 / s.seconds).collect();
    let rates: Vec<f64> = stats
        .iter()
        .map(|s| s.samples as f64 / s.seconds / 1e6)
        .collect();
    Row {
        backend: backend.name().into(),
        fps: Spread::of(&fps),
        msamples_per_s: Spread::of(&rates).map(|r| r.median),
        samples_per_frame: stats.first().map(|s| s.samples),
        note: None,
    }
}

/// The GPU ray caster: a 16×16 warm-up frame (it uploads every brick the transfer
/// function can show and compiles the pipeline without costing a full frame, which on
/// a software adapter takes seconds), `repeat` timed frames, then one CPU frame to
/// compare the image with.
fn gpu_rows(g: &mut GpuRenderer, v: &View, tick: &dyn Fn()) -> Result<(Row, GpuDetail)> {
    g.render(v.camera, 16, 16, v.optics, v.opts)?;
    g.reserve_output(v.size.0, v.size.1)?;
    tick();
    let (mut stats, mut kernel) = (Vec::new(), Vec::new());
    let mut first = None;
    v.repeats(tick).run(|| {
        let (img, st) = g.render(v.camera, v.size.0, v.size.1, v.optics, v.opts)?;
        first.get_or_insert(img);
        stats.push(st);
        kernel.extend(g.kernel_seconds().map(|k| k * 1e3));
        Ok(st.seconds)
    })?;
    let (cpu_img, _) = cpu_frame(g.cpu(), v)?;
    tick();
    let up = g.uploads();
    let detail = GpuDetail {
        kernel_ms: (kernel.len() == stats.len())
            .then(|| Spread::of(&kernel))
            .flatten(),
        upload_s: up.seconds,
        uploaded_bytes: up.bytes,
        gpu_bytes: up.gpu_bytes,
        brick_gpu_bytes: up.brick_gpu_bytes,
        max_error_of_max: first.map_or(f32::NAN, |img| img.radiance_error(&cpu_img)),
    };
    Ok((row_of(SuiteBackend::Gpu, &stats), detail))
}
