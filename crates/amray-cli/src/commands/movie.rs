//! `amray movie`, and the time series it shares with `amray render`: the outputs opened
//! and put in time order, the transfer function's range fixed across them, frames
//! optionally labelled, all by `amray::series` (which builds one output's bricks at a
//! time: fixing the range builds each output's once, rendering again).
//!
//! A movie is a camera path (`--orbit DEGREES` about the look-at point and up vector, or
//! `--from A.toml --to B.toml`) times the series: numbered PNG frames in a directory,
//! each written atomically, so that a rerun keeps the frames already on disk and renders
//! only the rest; then an MP4 when `ffmpeg` is on the PATH. `movie.toml` beside the
//! frames records what they depend on (`record`), and a rerun with other settings into
//! the same directory is refused rather than mixing frames.

pub(crate) mod record;

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use clap::Args;
use plotters::prelude::*;

use amray::Image;
use amray::camera::{Camera, CameraPath};
use amray::image::{Exposure, FitsHeader, ImageFormat, ToneMap, to_rgb8, write_image_with};
use amray::optics::{Optics, TransferFunction};
use amray::scene::{DataSource, Scene};
use amray::series::{Series, expand_outputs, series_tone_map};
use amray_gpu::{Backend, GpuOptions, Renderer};

use self::record::{MovieRecord, PathRecord};
use super::gpu::report_choice;
use super::optics::{register_font, write_rgb_png};
use super::render::{self, RenderArgs};
use crate::progress;

/// Arguments of `amray movie`: those of `render` (`-o` names the frame directory), the
/// camera path and the frame count.
#[derive(Args, Debug)]
pub struct MovieArgs {
    #[command(flatten)]
    pub render: RenderArgs,
    /// Number of frames.
    #[arg(long, default_value_t = 48)]
    pub frames: u32,
    /// Orbit the camera position this many degrees about the look-at point, around the
    /// up vector, over the frames.
    #[arg(long, allow_hyphen_values = true, conflicts_with_all = ["from", "to"])]
    pub orbit: Option<f64>,
    /// Scene file of the first frame (data, transfer function, camera); the camera moves
    /// linearly to that of `--to`.
    #[arg(long, requires = "to", conflicts_with = "scene")]
    pub from: Option<PathBuf>,
    /// Scene file whose camera the last frame has.
    #[arg(long, requires = "from")]
    pub to: Option<PathBuf>,
}

/// A series ready to render: the scene (range fixed), the outputs in time order, and
/// the renderer of the one output whose frames are being rendered.
struct Prepared {
    scene: Scene,
    series: Series,
    /// The output being rendered: at most one output's bricks are resident.
    current: Option<Current>,
    backend: Backend,
    gpu: GpuOptions,
    /// The backend the first output's renderer took.
    first_backend: Backend,
    /// `--exposure`, if given.
    exposure: Option<Exposure>,
    /// The exposure the slice backends scale their frame buffers by.
    slice_exposure: Exposure,
    /// Whether the scene came from a file (`--scene` or `--from`), whose exposure stays.
    from_scene_file: bool,
}

/// The output whose frames are being rendered, with its renderer and the scene's
/// transfer function compiled for it (once, not per frame).
struct Current {
    index: usize,
    renderer: Renderer,
    optics: Optics,
}

impl Current {
    fn new(index: usize, renderer: Renderer, tf: &TransferFunction) -> Result<Current> {
        let optics = renderer.optics(tf)?;
        Ok(Current {
            index,
            renderer,
            optics,
        })
    }
}

impl Prepared {
    /// Output `k` ready to render, replacing another output.
    fn output(&mut self, k: usize) -> Result<&mut Current> {
        if self.current.as_ref().is_none_or(|c| c.index != k) {
            // Free the previous output's bricks before building the next one's.
            self.current = None;
            let budget = self.scene.render.memory_budget;
            let cpu = self.series.outputs()[k].renderer(&self.scene.field, budget)?;
            let (mut r, choice) = Renderer::from_cpu(self.backend, self.gpu, cpu)?;
            r.set_exposure(self.slice_exposure);
            if choice.backend != self.first_backend {
                // `auto` took another backend than for the first output: say so.
                println!("output {k}: {choice}");
            }
            self.current = Some(Current::new(k, r, &self.scene.transfer_function)?);
        }
        Ok(self.current.as_mut().expect("just set"))
    }
}

/// Open every output, sort them by time, build the scene from the first and fix the
/// transfer function's range to the series' global one.
fn prepare(
    args: &RenderArgs,
    base: Option<Scene>,
    base_file: Option<&Path>,
    sources: Vec<DataSource>,
) -> Result<Prepared> {
    let series = Series::open(sources)?;
    for out in series.outputs() {
        let (h, ds) = (&out.dataset.hierarchy, &out.dataset);
        println!(
            "{}: {}, t = {}{}, {} levels, {} patches",
            h.origin(),
            ds.format_name(),
            h.time(),
            redshift_suffix(ds.redshift),
            h.levels().len(),
            h.num_patches()
        );
        for n in &ds.notes {
            println!("note: {n}");
        }
    }
    let first = series.first();
    let (mut scene, provenance) = render::build_scene(
        args,
        base,
        base_file,
        first.source.clone(),
        &first.dataset.hierarchy,
    )?;
    series.check_fields(&scene, &provenance)?;
    // The series builds its renderers over whole hierarchies.
    anyhow::ensure!(
        scene.render.max_level.is_none(),
        "render.max_level applies to single images: series and movies draw every level"
    );
    let bar = progress::bar("ranges", series.outputs().len() as u64);
    let (fixed, first_cpu) =
        series.fix_range(&mut scene, &|done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();
    if let Some(f) = &fixed {
        println!(
            "range of {} over the {} outputs: [{:e}, {:e}], fixed for every frame",
            f.field,
            series.outputs().len(),
            f.range[0],
            f.range[1]
        );
    }
    let gpu = args.gpu.options_under(scene.render.memory_budget);
    let (mut first_renderer, choice) = Renderer::from_cpu(args.backend, gpu, first_cpu)?;
    report_choice(args.backend, &choice);
    let slice_exposure = render::slice_exposure(args, &scene);
    first_renderer.set_exposure(slice_exposure);
    let current = Current::new(0, first_renderer, &scene.transfer_function)?;
    Ok(Prepared {
        scene,
        series,
        current: Some(current),
        backend: args.backend,
        gpu,
        first_backend: choice.backend,
        exposure: args.exposure,
        slice_exposure,
        from_scene_file: base_file.is_some(),
    })
}

/// The range the transfer function maps, as printed for each frame.
fn tf_range(tf: &TransferFunction) -> String {
    match tf {
        TransferFunction::Colormap(c) => match c.range {
            Some([lo, hi]) => format!("range [{lo:e}, {hi:e}]"),
            None => "range per output".into(),
        },
        TransferFunction::Physical(p) => match p.density_ref {
            Some(r) => format!("density_ref {r:e}"),
            None => "density_ref per output".into(),
        },
        TransferFunction::Projection => "no range".into(),
    }
}

/// The sources named by `args`: the expanded paths, or else `--synth` or the scene's.
fn sources(
    args: &RenderArgs,
    outputs: &[PathBuf],
    base: Option<&Scene>,
    base_file: Option<&Path>,
) -> Result<Vec<DataSource>> {
    if outputs.is_empty() {
        return Ok(vec![render::data_source(args, None, base, base_file)?]);
    }
    outputs
        .iter()
        .map(|p| render::data_source(args, Some(p), base, base_file))
        .collect()
}

/// Render output `k` from `camera` with the scene's transfer function and sampling.
fn render_image(p: &mut Prepared, k: usize, camera: &Camera) -> Result<Image> {
    let (width, height, opts) = (p.scene.image.width, p.scene.image.height, p.scene.render);
    let out = p.output(k)?;
    let (image, _) = out
        .renderer
        .render(camera, width, height, &out.optics, &opts)?;
    Ok(image)
}

/// Render one frame of output `k` from `camera` and write it to `path` atomically, with
/// its label drawn on it when `label` is set.
fn render_frame(
    p: &mut Prepared,
    k: usize,
    camera: &Camera,
    tone: &ToneMap,
    label: bool,
    path: &Path,
) -> Result<()> {
    let image = render_image(p, k, camera)?;
    if label {
        let mut rgb = to_rgb8(&image, tone);
        let text = p.series.outputs()[k].label();
        draw_label(&mut rgb, image.width(), image.height(), &text)?;
        write_rgb_png(path, &rgb, image.width(), image.height())?;
    } else {
        let fits = FitsHeader::for_view(
            p.series.outputs()[k].dataset.hierarchy.origin(),
            &p.scene.field,
            &p.scene.transfer_function,
            camera,
            image.width(),
            image.height(),
        );
        write_image_with(path, &image, tone, &fits)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// ", z = ..." after an output's time in the listings, where it has a redshift.
fn redshift_suffix(redshift: Option<f64>) -> String {
    redshift.map_or(String::new(), |z| format!(", z = {z}"))
}

/// Draw `text` in the top-left corner of an RGB8 image.
fn draw_label(rgb: &mut [u8], width: u32, height: u32, text: &str) -> Result<()> {
    let size = (height / 12).clamp(8, 32);
    let root = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    let font = ("sans-serif", size).into_font().color(&WHITE);
    root.draw(&Text::new(text, (4, 3), font))?;
    root.present()?;
    Ok(())
}

/// `out.png` numbered: `out_0003.png`.
fn numbered(path: &Path, i: usize) -> PathBuf {
    let stem = path.file_stem().unwrap_or_default().to_string_lossy();
    let name = match path.extension() {
        Some(ext) => format!("{stem}_{i:04}.{}", ext.to_string_lossy()),
        None => format!("{stem}_{i:04}"),
    };
    path.with_file_name(name)
}

/// The tone map of every frame: an `auto` exposure is measured once (on the first
/// frame), so that frames stay comparable.
fn series_tone(p: &mut Prepared, camera: &Camera) -> Result<ToneMap> {
    let exposure = match p.exposure {
        None if p.scene.auto_exposure_by_default(p.from_scene_file) => Some(Exposure::Auto),
        e => e,
    };
    let tone = series_tone_map(p.scene.tone_map, exposure, || render_image(p, 0, camera))?;
    // The slices' frame buffer holds radiance at the exposure every frame is shown with
    // (docs/design.md §7.1), measured once like it, not again per frame.
    p.slice_exposure = Exposure::Fixed(tone.exposure);
    if let Some(c) = p.current.as_mut() {
        c.renderer.set_exposure(p.slice_exposure);
    }
    if exposure == Some(Exposure::Auto) {
        println!(
            "exposure {:.4} (auto, from the first output), fixed for every frame",
            tone.exposure
        );
    }
    Ok(tone)
}

fn check_label(args: &RenderArgs, path: &Path) -> Result<()> {
    if args.label_time && ImageFormat::from_path(path)? != ImageFormat::Png {
        bail!(
            "--label-time draws on PNG images only, not {}",
            path.display()
        );
    }
    Ok(())
}

/// `amray render` of a time series: one image per output, in time order.
pub fn render_series(args: &RenderArgs, paths: &[PathBuf]) -> Result<()> {
    check_label(args, &args.output)?;
    let base_file = args.scene.as_deref();
    let base = render::load_scene(base_file)?;
    let sources = sources(args, paths, base.as_ref(), base_file)?;
    let mut p = prepare(args, base, base_file, sources)?;
    if args.label_time {
        register_font()?;
    }
    let n = p.series.outputs().len();
    let camera = p.scene.camera;
    let tone = series_tone(&mut p, &camera)?;
    let bar = progress::bar("outputs", n as u64);
    for i in 0..n {
        let path = if n == 1 {
            args.output.clone()
        } else {
            numbered(&args.output, i)
        };
        render_frame(&mut p, i, &camera, &tone, args.label_time, &path)?;
        bar.inc(1);
        let out = &p.series.outputs()[i];
        bar.suspend(|| {
            println!(
                "{}: t = {}{} ({}), {} of {}, {}",
                path.display(),
                out.time(),
                redshift_suffix(out.dataset.redshift),
                out.source
                    .path
                    .as_deref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "synthetic".into()),
                p.scene.transfer_function.name(),
                p.scene.field,
                tf_range(&p.scene.transfer_function)
            )
        });
    }
    bar.finish_and_clear();
    if let Some(path) = &args.save_scene {
        p.scene.save(path)?;
        println!(
            "scene (first output, fixed range) saved to {}",
            path.display()
        );
    }
    Ok(())
}

/// The file name of frame `i`.
pub(crate) fn frame_name(i: u32) -> String {
    format!("frame_{i:04}.png")
}

/// Remove temporary files an interrupted run left in the frame directory (atomic
/// writes name them `.frame_NNNN.png.tmp-PID`), returning how many.
pub(crate) fn remove_stale_temps(dir: &Path) -> Result<usize> {
    let mut n = 0;
    for e in std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))? {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(".frame_") && name.contains(".tmp-") {
            std::fs::remove_file(e.path())
                .with_context(|| format!("removing {}", e.path().display()))?;
            n += 1;
        }
    }
    Ok(n)
}

/// Encode the frames as `movie.mp4` with ffmpeg, or say that it is missing.
pub(crate) fn encode_mp4(dir: &Path) -> Result<()> {
    let run = Command::new("ffmpeg")
        .current_dir(dir)
        .args([
            "-y",
            "-loglevel",
            "error",
            "-framerate",
            "24",
            "-i",
            "frame_%04d.png",
        ])
        // yuv420p needs even sizes: pad odd ones by a pixel.
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-pix_fmt",
            "yuv420p",
        ])
        .arg("movie.mp4")
        .status();
    match run {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            println!("ffmpeg is not on the PATH: frames only, no movie.mp4");
            Ok(())
        }
        Err(e) => Err(e).context("running ffmpeg"),
        Ok(s) if s.success() => {
            println!("wrote {}", dir.join("movie.mp4").display());
            Ok(())
        }
        Ok(s) => bail!("ffmpeg failed ({s}) encoding {}", dir.display()),
    }
}

/// The frame directory, after the checks of the arguments that need no data.
pub(crate) fn frame_dir(args: &MovieArgs) -> Result<&Path> {
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    if args.render.reference {
        bail!("--reference renders one image (amray render); a movie's frames use the ray casters");
    }
    let dir = &args.render.output;
    if dir.extension().is_some_and(|e| e == "png") {
        bail!(
            "-o names the frame directory, not an image: got {}",
            dir.display()
        );
    }
    Ok(dir)
}

/// Run `amray movie`.
pub fn run(args: &MovieArgs) -> Result<()> {
    #[cfg(feature = "mpi")]
    if let Some(world) = crate::mpi::world() {
        return crate::mpi::movie(args, world);
    }
    let r = &args.render;
    let dir = frame_dir(args)?;
    let base_file = args.from.as_deref().or(r.scene.as_deref());
    let base = render::load_scene(base_file)?;
    let paths = expand_outputs(&r.paths)?;
    let sources = sources(r, &paths, base.as_ref(), base_file)?;
    let mut p = prepare(r, base, base_file, sources)?;
    if let Some(d) = args.orbit.filter(|d| !d.is_finite()) {
        bail!("--orbit must be a finite number of degrees, got {d}");
    }
    let path = match (&args.to, args.orbit) {
        (Some(to), _) => CameraPath::Between {
            a: p.scene.camera,
            b: Scene::load_checked(to)?.camera,
        },
        (None, degrees) => CameraPath::Orbit {
            base: p.scene.camera,
            degrees: degrees.unwrap_or(0.0),
        },
    };
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let stale = remove_stale_temps(dir)?;
    if stale > 0 {
        println!("removed {stale} temporary files of an interrupted run");
    }
    // A memory budget changes where bricks live, not the frames: left out of the record.
    let mut recorded = p.scene.clone();
    recorded.render.memory_budget = None;
    let record = MovieRecord {
        renderer: r.backend.is_slices().then_some("slices"),
        frames: args.frames,
        label_time: r.label_time,
        path: match &path {
            CameraPath::Orbit { degrees, .. } => PathRecord::Orbit { degrees: *degrees },
            CameraPath::Between { b, .. } => PathRecord::To { camera: *b },
        },
        outputs: p.series.outputs().iter().map(|o| &o.source).collect(),
        scene: &recorded,
    };
    let has_frames = (0..args.frames).any(|i| dir.join(frame_name(i)).is_file());
    record.claim(dir, has_frames)?;
    if r.label_time {
        register_font()?;
    }
    let n = args.frames;
    let m = p.series.outputs().len();
    let tone = series_tone(&mut p, &path.camera(0, n))?;
    println!(
        "{n} frames over {m} outputs, {}x{} {} of {}, {}",
        p.scene.image.width,
        p.scene.image.height,
        p.scene.transfer_function.name(),
        p.scene.field,
        tf_range(&p.scene.transfer_function)
    );
    let bar = progress::bar("frames", u64::from(n));
    let (mut reused, mut rendered) = (0, 0);
    for i in 0..n {
        // Frames spread evenly over the outputs, in time order.
        let k = (i as usize * m) / n as usize;
        let frame = dir.join(frame_name(i));
        if frame.is_file() {
            reused += 1;
        } else {
            render_frame(&mut p, k, &path.camera(i, n), &tone, r.label_time, &frame)?;
            rendered += 1;
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!(
        "{}: {n} frames ({rendered} rendered, {reused} reused from an earlier run)",
        dir.display()
    );
    if let Some(file) = &r.save_scene {
        p.scene.save(file)?;
        println!(
            "scene (first frame, fixed range) saved to {}",
            file.display()
        );
    }
    encode_mp4(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbered_names_keep_the_extension() {
        assert_eq!(
            numbered(Path::new("a/out.png"), 3),
            PathBuf::from("a/out_0003.png")
        );
    }
}
