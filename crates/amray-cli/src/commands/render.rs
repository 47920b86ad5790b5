//! `amray render`: one image of a dataset from a scene file and/or flags. Flags override
//! the scene file; `--save-scene` writes the scene actually rendered, so the image can be
//! reproduced exactly.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use amray::camera::{Axis, Lens};
use amray::image::{Exposure, FitsHeader, ImageFormat, write_image_with};
use amray::optics::physical::{Filter, PhysicalTf, parse_filters};
use amray::optics::{ColormapTf, Scale, TransferFunction};
use amray::render::{Interpolation, MemoryBudget, Residency, SlicePrecision};
use amray::scene::{DataSource, Provenance, Scene};
use amray_gpu::{Backend, Renderer};

use super::gpu::{GpuArgs, backend_parser, report_choice};
use crate::dataset;
use crate::progress;

/// Arguments of `amray render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Datasets on disk: AMReX plotfile directories or Enzo parameter files (or their
    /// DDxxxx directories). Several, or a quoted pattern such as 'DD*/DD*', make a time
    /// series: one image each, in time order, with the transfer function's range fixed.
    #[arg(value_name = "PATH")]
    pub paths: Vec<PathBuf>,
    /// A built-in synthetic dataset: data1, data2, data3 or data4.
    #[arg(long, value_name = "PRESET", conflicts_with = "paths")]
    pub synth: Option<String>,
    /// Seed of the synthetic dataset.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Output image: .png (tone mapped), .exr (float RGB + transmittance) or .npy. A
    /// series numbers it: out_0000.png, out_0001.png, ... (`amray movie`: the frame
    /// directory).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Draw the simulation time on each image (PNG only).
    #[arg(long)]
    pub label_time: bool,
    /// Read the scene (data, camera, transfer function, sampling) from this TOML file.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Write the scene actually rendered to this TOML file.
    #[arg(long)]
    pub save_scene: Option<PathBuf>,
    /// Field to render.
    #[arg(long)]
    pub field: Option<String>,
    /// Transfer function.
    #[arg(long, value_enum)]
    pub tf: Option<TfKind>,
    /// Colormap name (viridis, inferno, magma, plasma, cividis, turbo, ...; `_r` reverses).
    #[arg(long)]
    pub cmap: Option<String>,
    /// Map field values logarithmically.
    #[arg(long)]
    pub log: bool,
    /// Field range mapped by the colormap, `LO,HI` (default: the field's min and max).
    #[arg(long, value_parser = parse_pair, allow_hyphen_values = true)]
    pub range: Option<[f64; 2]>,
    /// Optical depth of a domain-wide slab at opacity 1 (colormap TF).
    #[arg(long, allow_hyphen_values = true)]
    pub opacity_scale: Option<f64>,
    /// Physical TF: radiance of a domain-wide slab at the reference density in its
    /// brightest channel, without absorption.
    #[arg(long, allow_hyphen_values = true)]
    pub emission_scale: Option<f64>,
    /// Physical TF: optical depth in B of a domain-wide slab at the reference density
    /// (0: emission only). Other channels get (λ_B/λ)^4 of it (Rayleigh).
    #[arg(long, allow_hyphen_values = true)]
    pub absorption_scale: Option<f64>,
    /// Physical TF: the filters of the R,G,B channels, from U,B,V,R,I (default R,V,B).
    #[arg(long, value_parser = parse_filter_list)]
    pub filters: Option<[Filter; 3]>,
    /// Physical TF: the temperature field, in kelvin (default "temperature").
    #[arg(long)]
    pub temperature_field: Option<String>,
    /// Physical TF: the density field (default "density").
    #[arg(long)]
    pub density_field: Option<String>,
    /// Physical TF: the reference density ρ_ref that emission and absorption scale
    /// with (default: the density field's maximum).
    #[arg(long, allow_hyphen_values = true)]
    pub density_ref: Option<f64>,
    /// Orthographic view along an axis, framing the whole domain, oriented like yt's
    /// projections: x (right +y, up +z), y (right +z, up +x), z (right +x, up +y).
    #[arg(long, value_enum)]
    pub view: Option<ViewAxis>,
    /// Camera position `X,Y,Z`.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    pub position: Option<[f64; 3]>,
    /// Point at the image centre `X,Y,Z`.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    pub look_at: Option<[f64; 3]>,
    /// Up direction `X,Y,Z` (replaced, with a note, when parallel to the view).
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    pub up: Option<[f64; 3]>,
    /// Perspective lens with this vertical field of view in degrees.
    #[arg(long, conflicts_with = "ortho_width", allow_hyphen_values = true)]
    pub fov: Option<f64>,
    /// Orthographic lens with this view width (physical units).
    #[arg(long, allow_hyphen_values = true)]
    pub ortho_width: Option<f64>,
    /// Image width in pixels.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (default: square pixels over the domain for --view, else
    /// the width).
    #[arg(long)]
    pub height: Option<u32>,
    /// Step in units of each level's cell size.
    #[arg(long, allow_hyphen_values = true)]
    pub step: Option<f64>,
    /// Sample reconstruction.
    #[arg(long, value_enum)]
    pub interp: Option<InterpKind>,
    /// Draw no level finer than this one (its region is drawn from the coarser levels
    /// beneath); the default draws every level.
    #[arg(long)]
    pub max_level: Option<u32>,
    /// Keep at most this much field data and bricks in memory (e.g. 2GiB, 512MiB),
    /// drawing each frame region by region; the image does not change.
    #[arg(long, value_parser = parse_budget, allow_hyphen_values = true)]
    pub memory_budget: Option<MemoryBudget>,
    /// Early ray termination opacity (1 disables it).
    #[arg(long, allow_hyphen_values = true)]
    pub termination: Option<f64>,
    /// Exposure multiplier for PNG output, or `auto` (99.5th luminance percentile to 1).
    #[arg(long, value_parser = parse_exposure, allow_hyphen_values = true)]
    pub exposure: Option<Exposure>,
    /// Background colour `R,G,B` (linear, 0..1) composited through the transmittance.
    #[arg(long, value_parser = parse_triple, allow_hyphen_values = true)]
    pub background: Option<[f64; 3]>,
    /// Renderer: cpu, gpu, or auto (the GPU when an adapter exists, else the CPU); the
    /// slice-based baseline: slices (on the GPU when an adapter exists, else the CPU),
    /// slices-gpu or slices-cpu.
    #[arg(long, default_value = "cpu", value_parser = backend_parser())]
    pub backend: Backend,
    /// Frame-buffer precision of the slice backends: f32, f16 (their default) or u8 (the
    /// 2006 default, RGBA8).
    #[arg(long, value_parser = slice_precision_parser())]
    pub slice_precision: Option<SlicePrecision>,
    /// Render the converged reference instead: the CPU ray caster's definition at step
    /// 0.05 in f64, early termination at 1 - 1e-6 (`--step` and `--termination` are
    /// replaced; slow).
    #[arg(long, conflicts_with_all = ["step", "termination"])]
    pub reference: bool,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

/// Transfer function kinds on the command line.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TfKind {
    /// Line integral of the field (like yt's projections).
    Projection,
    /// Colormap colour with a grey opacity ramp.
    Colormap,
    /// Blackbody colour of the temperature through three filters, emission and
    /// Rayleigh absorption proportional to density (the paper's model).
    Physical,
}

/// Axis views on the command line.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ViewAxis {
    /// Along x.
    X,
    /// Along y.
    Y,
    /// Along z.
    Z,
}

/// Interpolation on the command line.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum InterpKind {
    /// Nearest cell.
    Nearest,
    /// Trilinear.
    Trilinear,
}

fn parse_list<const N: usize>(s: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!("expected {N} comma-separated numbers, got {s:?}"));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(parts) {
        *o = p.parse().map_err(|_| format!("{p:?} is not a number"))?;
    }
    Ok(out)
}

fn parse_filter_list(s: &str) -> Result<[Filter; 3], String> {
    parse_filters(s).map_err(|e| e.to_string())
}

fn parse_pair(s: &str) -> Result<[f64; 2], String> {
    parse_list::<2>(s)
}

fn parse_triple(s: &str) -> Result<[f64; 3], String> {
    parse_list::<3>(s)
}

/// The parser of `--slice-precision`: the library's names, listed in `--help` and in the
/// error for any other value.
fn slice_precision_parser() -> impl clap::builder::TypedValueParser<Value = SlicePrecision> {
    use clap::builder::TypedValueParser;
    let names = SlicePrecision::ALL.map(SlicePrecision::name);
    clap::builder::PossibleValuesParser::new(names).try_map(|s| s.parse::<SlicePrecision>())
}

fn parse_budget(s: &str) -> Result<MemoryBudget, String> {
    s.parse()
}

fn parse_exposure(s: &str) -> Result<Exposure, String> {
    s.parse()
}

/// Run `amray render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    #[cfg(feature = "mpi")]
    if let Some(world) = crate::mpi::world() {
        return crate::mpi::render(args, world);
    }
    ImageFormat::from_path(&args.output)?;
    let outputs = amray::series::expand_outputs(&args.paths)?;
    if outputs.len() > 1 || args.label_time {
        if args.reference {
            bail!("--reference renders one image: name one dataset and leave out --label-time");
        }
        return super::movie::render_series(args, &outputs);
    }
    if args.reference && args.backend != Backend::Cpu {
        bail!("--reference renders on the CPU: leave out --backend or set it to cpu");
    }
    let base = load_scene(args.scene.as_deref())?;
    let data = data_source(args, outputs.first(), base.as_ref(), args.scene.as_deref())?;
    let start = std::time::Instant::now();
    let ds = data.open()?;
    let h = &ds.hierarchy;
    println!(
        "{}: {} levels, {} patches ({:.2} s)",
        h.origin(),
        h.levels().len(),
        h.num_patches(),
        start.elapsed().as_secs_f64()
    );
    dataset::print_found(&ds);
    let (mut scene, _) = build_scene(args, base, args.scene.as_deref(), data, h)?;
    let capped = amray::render::level_cap::for_max_level(h, scene.render.max_level)?;
    if capped.levels().len() < h.levels().len() {
        println!(
            "levels above {} left out: {} levels, {} patches drawn",
            capped.levels().len() - 1,
            capped.levels().len(),
            capped.num_patches()
        );
    }
    let residency = Residency::for_render(&scene.render);
    let (mut renderer, choice) = Renderer::with_residency(
        args.backend,
        args.gpu.options_under(scene.render.memory_budget),
        &capped,
        &scene.field,
        residency,
    )?;
    report_choice(args.backend, &choice);
    renderer.set_exposure(slice_exposure(args, &scene));
    let optics = renderer.optics(&scene.transfer_function)?;
    let frame = scene.camera.frame(scene.image.width, scene.image.height)?;
    if let Some(up) = frame.up_replaced {
        println!("note: the up vector is parallel to the view direction; using {up:?} instead");
    }
    let bar = progress::bar(
        if args.reference {
            "reference"
        } else {
            "rendering"
        },
        0,
    );
    let read_before = renderer.cpu().residency_stats().map_or(0, |s| s.bytes_read);
    let (image, stats) = if args.reference {
        let opts = amray::render::reference::reference_options(&scene.render);
        println!(
            "rendering the converged reference: step {} in f64, termination at {}",
            opts.step, opts.termination
        );
        renderer.cpu().render_reference_with_progress(
            &scene.camera,
            scene.image.width,
            scene.image.height,
            &optics,
            &scene.render,
            &progress::tiles(&bar),
        )?
    } else {
        renderer.render_with_progress(
            &scene.camera,
            scene.image.width,
            scene.image.height,
            &optics,
            &scene.render,
            &progress::tiles(&bar),
        )?
    };
    bar.finish_and_clear();
    if let Some(r) = renderer.cpu().residency_stats() {
        let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
        println!(
            "memory budget {}: field data read {:.1} MiB before the frame, {:.1} MiB by it; cache peak {:.1} MiB; process peak {}",
            MemoryBudget::unchecked(r.budget),
            mib(read_before),
            mib(r.bytes_read - read_before),
            mib(r.peak_resident),
            crate::memory::peak_rss().map_or("unknown".into(), |b| format!("{:.1} MiB", mib(b)))
        );
        if r.peak_resident > r.budget {
            println!(
                "note: one region's bricks and the patches they are made from took more than the budget; \
                 patches larger than the budget are read again for every region that needs them \
                 (amray convert --max-grid-size cuts them)"
            );
        }
    }
    write_output(args, &mut scene, h.origin(), &image)?;
    println!(
        "{}: {}x{} {} of {} in {:.3} s (kD-tree {:.3} s, bricks {:.3} s), {} samples ({:.1} Msamples/s), {} skipped",
        args.output.display(),
        scene.image.width,
        scene.image.height,
        scene.transfer_function.name(),
        scene.field,
        stats.seconds,
        renderer.cpu().partition_seconds,
        renderer.cpu().brick_seconds,
        stats.samples,
        stats.samples as f64 / stats.seconds / 1e6,
        stats.skipped
    );
    if let Some(path) = &args.save_scene {
        scene.save(path)?;
        println!("scene saved to {}", path.display());
    }
    Ok(())
}

/// Write `image` to `--output` with the scene's tone map, its exposure measured from the
/// image first where it is automatic.
pub(crate) fn write_output(
    args: &RenderArgs,
    scene: &mut Scene,
    origin: &str,
    image: &amray::Image,
) -> Result<()> {
    if auto_exposure(args, scene) {
        scene.tone_map.exposure = Exposure::Auto.resolve(image);
    }
    let fits = FitsHeader::for_view(
        origin,
        &scene.field,
        &scene.transfer_function,
        &scene.camera,
        image.width(),
        image.height(),
    );
    write_image_with(&args.output, image, &scene.tone_map, &fits)
        .with_context(|| format!("writing {}", args.output.display()))
}

/// The scene file named by `--scene`, read (its values are checked with the flags').
pub(crate) fn load_scene(path: Option<&std::path::Path>) -> Result<Option<Scene>> {
    Ok(match path {
        Some(p) => Some(Scene::load(p)?),
        None => None,
    })
}

/// The exposure the slice backends scale their frame buffer by: `auto` where the image's
/// exposure is measured, else the scene's.
pub(super) fn slice_exposure(args: &RenderArgs, scene: &Scene) -> Exposure {
    if auto_exposure(args, scene) {
        Exposure::Auto
    } else {
        Exposure::Fixed(scene.tone_map.exposure)
    }
}

/// Whether the exposure is measured from the image: `--exposure auto`, or where no
/// exposure is given, as the library's default policy says.
pub(crate) fn auto_exposure(args: &RenderArgs, scene: &Scene) -> bool {
    match args.exposure {
        Some(e) => e == Exposure::Auto,
        None => scene.auto_exposure_by_default(args.scene.is_some()),
    }
}

/// The dataset: `path` (one of the command line's), `--synth`, or the scene's.
pub(crate) fn data_source(
    args: &RenderArgs,
    path: Option<&PathBuf>,
    base: Option<&Scene>,
    base_file: Option<&std::path::Path>,
) -> Result<DataSource> {
    if path.is_some() || args.synth.is_some() {
        return Ok(DataSource {
            path: path.cloned(),
            synth: args.synth.clone(),
            seed: args.seed,
        });
    }
    match base {
        Some(s) => {
            let mut d = s.data.clone();
            let provenance = base_file.map_or_else(Provenance::defaults, Provenance::file);
            d.check().map_err(|e| e.into_error(&provenance))?;
            if args.seed.is_some() {
                d.seed = args.seed;
            }
            Ok(d)
        }
        None => bail!("name a dataset: a path, --synth PRESET, or --scene FILE"),
    }
}

/// The scene to render: the base scene (or the library's defaults for `h`) with the
/// flags applied, every value checked and named, when invalid, by its flag or its scene
/// file and key; and where each value came from, for later checks.
pub(crate) fn build_scene(
    args: &RenderArgs,
    base: Option<Scene>,
    base_file: Option<&std::path::Path>,
    data: DataSource,
    h: &amray::Hierarchy,
) -> Result<(Scene, Provenance)> {
    let mut provenance = base_file.map_or_else(Provenance::defaults, Provenance::file);
    let mut scene = base.unwrap_or_else(|| Scene::for_dataset(h, data.clone()));
    if args.synth.is_some() || !args.paths.is_empty() {
        provenance.set(
            "data",
            if args.synth.is_some() {
                "--synth"
            } else {
                "PATH"
            },
        );
    }
    scene.data = data;
    if let Some(f) = &args.field {
        scene.field = f.clone();
        provenance.set("field", "--field");
    }
    apply_tf(args, &mut scene.transfer_function, &mut provenance);
    apply_camera(args, &mut scene, h.geometry(), &mut provenance);
    if let Some(s) = args.step {
        scene.render.step = s;
        provenance.set("render.step", "--step");
    }
    if let Some(m) = args.max_level {
        scene.render.max_level = Some(m);
        provenance.set("render.max_level", "--max-level");
    }
    if let Some(b) = args.memory_budget {
        scene.render.memory_budget = Some(b);
        provenance.set("render.memory_budget", "--memory-budget");
    }
    if let Some(p) = args.slice_precision {
        scene.render.slice_precision = p;
        provenance.set("render.slice_precision", "--slice-precision");
    }
    if let Some(t) = args.termination {
        scene.render.termination = t;
        provenance.set("render.termination", "--termination");
    }
    if let Some(i) = args.interp {
        scene.render.interpolation = match i {
            InterpKind::Nearest => Interpolation::Nearest,
            InterpKind::Trilinear => Interpolation::Trilinear,
        };
    }
    match args.exposure {
        Some(Exposure::Fixed(e)) => scene.tone_map.exposure = e,
        // Measured after rendering: the scene's own value no longer matters.
        Some(Exposure::Auto) => scene.tone_map.exposure = 1.0,
        None => {}
    }
    if args.exposure.is_some() {
        provenance.set("tone_map.exposure", "--exposure");
    }
    if let Some(b) = args.background {
        scene.tone_map.background = b.map(|v| v as f32);
        provenance.set("tone_map.background", "--background");
    }
    scene.check(&provenance)?;
    scene.check_fields(h, &provenance)?;
    Ok((scene, provenance))
}

/// Record that flag `name` set `key` when `given`.
fn mark(p: &mut Provenance, given: bool, key: &str, name: &str) {
    if given {
        p.set(key, name);
    }
}

fn apply_tf(args: &RenderArgs, tf: &mut TransferFunction, p: &mut Provenance) {
    let wants_colormap =
        args.cmap.is_some() || args.log || args.range.is_some() || args.opacity_scale.is_some();
    let before = tf.name();
    match args.tf {
        Some(TfKind::Projection) => *tf = TransferFunction::Projection,
        Some(TfKind::Colormap) if !matches!(tf, TransferFunction::Colormap(_)) => {
            *tf = TransferFunction::Colormap(ColormapTf::default())
        }
        Some(TfKind::Physical) if !matches!(tf, TransferFunction::Physical(_)) => {
            *tf = TransferFunction::Physical(PhysicalTf::default())
        }
        None if wants_colormap && !matches!(tf, TransferFunction::Colormap(_)) => {
            *tf = TransferFunction::Colormap(ColormapTf::default())
        }
        _ => {}
    }
    // `--tf` names the values it set: all of them where it changed the kind, only the
    // kind where the scene file's transfer function was of that kind already.
    let replaced = tf.name() != before || p.scene_file().is_none();
    mark(
        p,
        args.tf.is_some() && replaced,
        "transfer_function",
        "--tf",
    );
    mark(p, args.tf.is_some(), "transfer_function.kind", "--tf");
    if let TransferFunction::Colormap(c) = tf {
        if let Some(name) = &args.cmap {
            c.colormap = name.clone();
        }
        if args.log {
            c.scale = Scale::Log;
        }
        if let Some(r) = args.range {
            c.range = Some(r);
        }
        if let Some(o) = args.opacity_scale {
            c.opacity_scale = o;
        }
        mark(
            p,
            args.cmap.is_some(),
            "transfer_function.colormap",
            "--cmap",
        );
        mark(p, args.log, "transfer_function.scale", "--log");
        mark(
            p,
            args.range.is_some(),
            "transfer_function.range",
            "--range",
        );
        let o = args.opacity_scale.is_some();
        mark(p, o, "transfer_function.opacity_scale", "--opacity-scale");
    }
    if let TransferFunction::Physical(phys) = tf {
        if let Some(v) = args.emission_scale {
            phys.emission_scale = v;
        }
        if let Some(v) = args.absorption_scale {
            phys.absorption_scale = v;
        }
        if let Some(f) = args.filters {
            phys.filters = f;
        }
        if let Some(f) = &args.temperature_field {
            phys.temperature_field = f.clone();
        }
        if let Some(f) = &args.density_field {
            phys.density_field = f.clone();
        }
        if let Some(r) = args.density_ref {
            phys.density_ref = Some(r);
        }
        for (given, key, name) in [
            (
                args.emission_scale.is_some(),
                "emission_scale",
                "--emission-scale",
            ),
            (
                args.absorption_scale.is_some(),
                "absorption_scale",
                "--absorption-scale",
            ),
            (args.filters.is_some(), "filters", "--filters"),
            (
                args.temperature_field.is_some(),
                "temperature_field",
                "--temperature-field",
            ),
            (
                args.density_field.is_some(),
                "density_field",
                "--density-field",
            ),
            (args.density_ref.is_some(), "density_ref", "--density-ref"),
        ] {
            mark(p, given, &format!("transfer_function.{key}"), name);
        }
    }
}

fn apply_camera(args: &RenderArgs, scene: &mut Scene, g: &amray::Geometry, p: &mut Provenance) {
    if let Some(v) = args.view {
        let axis = match v {
            ViewAxis::X => Axis::X,
            ViewAxis::Y => Axis::Y,
            ViewAxis::Z => Axis::Z,
        };
        let width = args.width.unwrap_or(scene.image.width);
        scene.set_axis_view(axis, g, width, args.height);
        p.set("camera", "--view");
        if args.height.is_none() {
            p.set("image.height", "--view");
        }
    } else {
        if let Some(w) = args.width {
            scene.image.width = w;
            scene.image.height = args.height.unwrap_or(w);
        }
        if let Some(hgt) = args.height {
            scene.image.height = hgt;
        }
    }
    let size_flags = match (args.width, args.height) {
        (Some(_), Some(_)) => Some("--width and --height"),
        (Some(_), None) => Some("--width"),
        (None, Some(_)) => Some("--height"),
        (None, None) => None,
    };
    if let Some(flags) = size_flags {
        p.set("image", flags);
    }
    mark(p, args.width.is_some(), "image.width", "--width");
    mark(p, args.height.is_some(), "image.height", "--height");
    if let Some(pos) = args.position {
        scene.camera.position = pos;
    }
    if let Some(l) = args.look_at {
        scene.camera.look_at = l;
    }
    if let Some(u) = args.up {
        scene.camera.up = u;
    }
    if let Some(f) = args.fov {
        scene.camera.lens = Lens::Perspective { fov_y: f };
    }
    if let Some(w) = args.ortho_width {
        scene.camera.lens = Lens::Orthographic { width: w };
    }
    mark(p, args.position.is_some(), "camera.position", "--position");
    mark(p, args.look_at.is_some(), "camera.look_at", "--look-at");
    mark(p, args.up.is_some(), "camera.up", "--up");
    mark(p, args.fov.is_some(), "camera.lens", "--fov");
    mark(
        p,
        args.ortho_width.is_some(),
        "camera.lens",
        "--ortho-width",
    );
}
