//! `amray render`: one image of a dataset from a scene file and/or flags. Flags override
//! the scene file; `--save-scene` writes the scene actually rendered, so the image can be
//! reproduced exactly.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use amray::camera::{Axis, Camera, Lens};
use amray::image::{ImageFormat, ToneMap, write_image};
use amray::optics::physical::{Filter, PhysicalTf, parse_filters};
use amray::optics::{ColormapTf, Scale, TransferFunction};
use amray::render::{Interpolation, RenderOptions};
use amray::scene::{DataSource, ImageSize, Scene};

use super::gpu::{AnyRenderer, Backend, GpuArgs};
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
    /// A built-in synthetic dataset: data1, data2 or data3.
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
    #[arg(long)]
    pub opacity_scale: Option<f64>,
    /// Physical TF: radiance of a domain-wide slab at the reference density in its
    /// brightest channel, without absorption.
    #[arg(long)]
    pub emission_scale: Option<f64>,
    /// Physical TF: optical depth in B of a domain-wide slab at the reference density
    /// (0: emission only). Other channels get (λ_B/λ)^4 of it (Rayleigh).
    #[arg(long)]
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
    #[arg(long)]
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
    #[arg(long, conflicts_with = "ortho_width")]
    pub fov: Option<f64>,
    /// Orthographic lens with this view width (physical units).
    #[arg(long)]
    pub ortho_width: Option<f64>,
    /// Image width in pixels.
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height in pixels (default: square pixels over the domain for --view, else
    /// the width).
    #[arg(long)]
    pub height: Option<u32>,
    /// Step in units of each level's cell size.
    #[arg(long)]
    pub step: Option<f64>,
    /// Sample reconstruction.
    #[arg(long, value_enum)]
    pub interp: Option<InterpKind>,
    /// Early ray termination opacity (1 disables it).
    #[arg(long)]
    pub termination: Option<f64>,
    /// Exposure multiplier for PNG output, or `auto` (99.5th luminance percentile to 1).
    #[arg(long)]
    pub exposure: Option<String>,
    /// Background colour `R,G,B` (linear, 0..1) composited through the transmittance.
    #[arg(long, value_parser = parse_triple)]
    pub background: Option<[f64; 3]>,
    /// Renderer: cpu, gpu, or auto (the GPU when an adapter exists, else the CPU).
    #[arg(long, value_enum, default_value_t = Backend::Cpu)]
    pub backend: Backend,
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

/// Run `amray render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    ImageFormat::from_path(&args.output)?;
    let outputs = dataset::expand_outputs(&args.paths)?;
    if outputs.len() > 1 || args.label_time {
        return super::movie::render_series(args, &outputs);
    }
    let base = match &args.scene {
        Some(p) => Some(Scene::load(p)?),
        None => None,
    };
    let data = data_source(args, outputs.first(), base.as_ref())?;
    let start = std::time::Instant::now();
    let (h, found) = dataset::open_source_described(&data)?;
    println!(
        "{}: {} levels, {} patches ({:.2} s)",
        h.origin(),
        h.levels().len(),
        h.num_patches(),
        start.elapsed().as_secs_f64()
    );
    found.print();
    let mut scene = build_scene(args, base, data, &h)?;
    let mut renderer = AnyRenderer::new(args.backend, args.gpu, &h, &scene.field)?;
    let optics = renderer.cpu().optics(&scene.transfer_function)?;
    let frame = scene.camera.frame(scene.image.width, scene.image.height)?;
    if let Some(up) = frame.up_replaced {
        println!("note: the up vector is parallel to the view direction; using {up:?} instead");
    }
    let bar = progress::bar("rendering", 0);
    let (image, stats) = renderer.render_with_progress(
        &scene.camera,
        scene.image.width,
        scene.image.height,
        &optics,
        &scene.render,
        &progress::tiles(&bar),
    )?;
    bar.finish_and_clear();
    if auto_exposure(args, &scene) {
        scene.tone_map.exposure = ToneMap::auto_exposure(&image, 99.5);
    }
    write_image(&args.output, &image, &scene.tone_map)
        .with_context(|| format!("writing {}", args.output.display()))?;
    println!(
        "{}: {}x{} {} of {} in {:.3} s (kD-tree {:.3} s, bricks {:.3} s), {} samples ({:.1} Msamples/s), {} skipped",
        args.output.display(),
        scene.image.width,
        scene.image.height,
        tf_name(&scene.transfer_function),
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

/// Whether the exposure is measured from the image: `--exposure auto`, or a projection
/// with neither an exposure nor a scene given.
pub(super) fn auto_exposure(args: &RenderArgs, scene: &Scene) -> bool {
    args.exposure.as_deref() == Some("auto")
        || (args.exposure.is_none()
            && args.scene.is_none()
            && scene.transfer_function == TransferFunction::Projection)
}

pub(super) fn tf_name(tf: &TransferFunction) -> &'static str {
    match tf {
        TransferFunction::Projection => "projection",
        TransferFunction::Colormap(_) => "colormap",
        TransferFunction::Physical(_) => "physical",
    }
}

/// The dataset: `path` (one of the command line's), `--synth`, or the scene's.
pub(super) fn data_source(
    args: &RenderArgs,
    path: Option<&PathBuf>,
    base: Option<&Scene>,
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
            if args.seed.is_some() {
                d.seed = args.seed;
            }
            Ok(d)
        }
        None => bail!("name a dataset: a path, --synth PRESET, or --scene FILE"),
    }
}

/// The scene to render: the base scene (or defaults for `h`) with the flags applied.
pub(super) fn build_scene(
    args: &RenderArgs,
    base: Option<Scene>,
    data: DataSource,
    h: &amray::Hierarchy,
) -> Result<Scene> {
    let g = h.geometry();
    let default_field = if h.fields().iter().any(|f| f == "density") {
        "density".to_string()
    } else {
        h.fields().first().cloned().unwrap_or_default()
    };
    let mut scene = base.unwrap_or_else(|| Scene {
        data: data.clone(),
        field: default_field,
        image: ImageSize {
            width: 512,
            height: 512,
        },
        camera: Camera::overview(g, 40.0),
        transfer_function: TransferFunction::default(),
        render: RenderOptions::default(),
        tone_map: ToneMap::default(),
    });
    scene.data = data;
    if let Some(f) = &args.field {
        scene.field = f.clone();
    }
    h.field_index(&scene.field)?;
    apply_tf(args, &mut scene.transfer_function);
    apply_camera(args, &mut scene, g);
    if let Some(s) = args.step {
        scene.render.step = s;
    }
    if let Some(t) = args.termination {
        scene.render.termination = t;
    }
    if let Some(i) = args.interp {
        scene.render.interpolation = match i {
            InterpKind::Nearest => Interpolation::Nearest,
            InterpKind::Trilinear => Interpolation::Trilinear,
        };
    }
    if !(scene.render.step > 0.0 && scene.render.step.is_finite()) {
        bail!(
            "--step must be a positive number, got {}",
            scene.render.step
        );
    }
    if let Some(e) = args.exposure.as_deref().filter(|e| *e != "auto") {
        scene.tone_map.exposure = e
            .parse()
            .with_context(|| format!("--exposure must be a number or auto, got {e:?}"))?;
    }
    if let Some(b) = args.background {
        scene.tone_map.background = b.map(|v| v as f32);
    }
    Ok(scene)
}

fn apply_tf(args: &RenderArgs, tf: &mut TransferFunction) {
    let wants_colormap =
        args.cmap.is_some() || args.log || args.range.is_some() || args.opacity_scale.is_some();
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
    }
    if let TransferFunction::Physical(p) = tf {
        if let Some(v) = args.emission_scale {
            p.emission_scale = v;
        }
        if let Some(v) = args.absorption_scale {
            p.absorption_scale = v;
        }
        if let Some(f) = args.filters {
            p.filters = f;
        }
        if let Some(f) = &args.temperature_field {
            p.temperature_field = f.clone();
        }
        if let Some(f) = &args.density_field {
            p.density_field = f.clone();
        }
        if let Some(r) = args.density_ref {
            p.density_ref = Some(r);
        }
    }
}

fn apply_camera(args: &RenderArgs, scene: &mut Scene, g: &amray::Geometry) {
    if let Some(v) = args.view {
        let axis = match v {
            ViewAxis::X => Axis::X,
            ViewAxis::Y => Axis::Y,
            ViewAxis::Z => Axis::Z,
        };
        scene.camera = Camera::axis_view(axis, g);
        let width = args.width.unwrap_or(scene.image.width);
        scene.image = ImageSize {
            width,
            height: args
                .height
                .unwrap_or_else(|| Camera::axis_view_height(axis, g, width)),
        };
    } else {
        if let Some(w) = args.width {
            scene.image.width = w;
            scene.image.height = args.height.unwrap_or(w);
        }
        if let Some(hgt) = args.height {
            scene.image.height = hgt;
        }
    }
    if let Some(p) = args.position {
        scene.camera.position = p;
    }
    if let Some(p) = args.look_at {
        scene.camera.look_at = p;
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
}
