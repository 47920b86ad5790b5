//! `amray movie`, and the time series it shares with `amray render`: several outputs
//! opened and sorted by simulation time, the transfer function's range fixed across them
//! (the global min/max of the bricks each renderer builds anyway, so no field is read
//! twice), frames optionally labelled with their time.
//!
//! A movie is a camera path (`--orbit DEGREES` about the look-at point and up vector, or
//! `--from A.toml --to B.toml`) times the series: numbered PNG frames in a directory,
//! each written atomically, so that a rerun keeps the frames already on disk and renders
//! only the rest; then an MP4 when `ffmpeg` is on the PATH. `movie.toml` beside the
//! frames records what they depend on (`record`), and a rerun with other settings into
//! the same directory is refused rather than mixing frames.

mod record;

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use clap::Args;
use plotters::prelude::*;

use amray::Image;
use amray::camera::{Camera, Lens};
use amray::image::{ImageFormat, ToneMap, to_rgb8, write_image};
use amray::optics::{TransferFunction, ValueSpace};
use amray::scene::{DataSource, Scene};

use self::record::{MovieRecord, PathRecord};
use super::gpu::AnyRenderer;
use super::optics::{register_font, write_rgb_png};
use super::render::{self, RenderArgs};
use crate::dataset;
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

/// One output of a series, ready to render.
struct Output {
    source: DataSource,
    time: f64,
    /// A cosmological output's redshift: the label shows it in place of the time.
    redshift: Option<f64>,
    renderer: AnyRenderer,
}

/// Open every output, sort them by time, build the scene from the first and fix the
/// transfer function's range to the series' global one.
fn prepare(
    args: &RenderArgs,
    base: Option<Scene>,
    sources: Vec<DataSource>,
) -> Result<(Scene, Vec<Option<Output>>)> {
    let mut opened = Vec::new();
    for source in sources {
        let (h, found) = dataset::open_source_described(&source)?;
        println!(
            "{}: {}, t = {}{}, {} levels, {} patches",
            h.origin(),
            found.format,
            h.time(),
            redshift_suffix(found.redshift),
            h.levels().len(),
            h.num_patches()
        );
        for n in &found.notes {
            println!("note: {n}");
        }
        opened.push((source, h, found.redshift));
    }
    opened.sort_by(|a, b| a.1.time().total_cmp(&b.1.time()));
    let Some((first_source, first, _)) = opened.first() else {
        bail!("the series has no outputs");
    };
    let mut scene = render::build_scene(args, base, first_source.clone(), first)?;
    let range_field = match &scene.transfer_function {
        TransferFunction::Colormap(c) if c.range.is_none() => Some(scene.field.clone()),
        TransferFunction::Physical(p) if p.density_ref.is_none() => Some(p.density_field.clone()),
        _ => None,
    };
    let mut outputs = Vec::new();
    let mut global = [f64::INFINITY, f64::NEG_INFINITY];
    for (source, h, redshift) in opened {
        h.field_index(&scene.field)
            .with_context(|| format!("in {}", h.origin()))?;
        let renderer = AnyRenderer::new(args.backend, args.gpu, &h, &scene.field)?;
        if let Some(f) = &range_field {
            let index = h
                .field_index(f)
                .with_context(|| format!("in {}", h.origin()))?;
            let [lo, hi] = renderer
                .cpu()
                .field_bricks(index, ValueSpace::Linear)?
                .data_range();
            global = [global[0].min(lo), global[1].max(hi)];
        }
        outputs.push(Some(Output {
            source,
            time: h.time(),
            redshift,
            renderer,
        }));
    }
    if let Some(f) = &range_field {
        match &mut scene.transfer_function {
            TransferFunction::Colormap(c) => c.range = Some(global),
            TransferFunction::Physical(p) => p.density_ref = Some(global[1]),
            TransferFunction::Projection => {}
        }
        println!(
            "range of {f} over the {} outputs: [{:e}, {:e}], fixed for every frame",
            outputs.len(),
            global[0],
            global[1]
        );
    }
    Ok((scene, outputs))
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
) -> Result<Vec<DataSource>> {
    if outputs.is_empty() {
        return Ok(vec![render::data_source(args, None, base)?]);
    }
    outputs
        .iter()
        .map(|p| render::data_source(args, Some(p), base))
        .collect()
}

/// Render `out` from `camera` with the scene's transfer function and sampling.
fn render_image(out: &mut Output, scene: &Scene, camera: &Camera) -> Result<Image> {
    let optics = out.renderer.cpu().optics(&scene.transfer_function)?;
    let (image, _) = out.renderer.render_with_progress(
        camera,
        scene.image.width,
        scene.image.height,
        &optics,
        &scene.render,
        &|_, _| {},
    )?;
    Ok(image)
}

/// Render one frame of `out` from `camera` and write it to `path` atomically, with the
/// time drawn on it when `label` is set.
fn render_frame(
    out: &mut Output,
    scene: &Scene,
    camera: &Camera,
    tone: &ToneMap,
    label: bool,
    path: &Path,
) -> Result<()> {
    let image = render_image(out, scene, camera)?;
    if label {
        let mut rgb = to_rgb8(&image, tone);
        let text = label_text(out.time, out.redshift);
        draw_label(&mut rgb, image.width(), image.height(), &text)?;
        write_rgb_png(path, &rgb, image.width(), image.height())?;
    } else {
        write_image(path, &image, tone).with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// The label of an output: "z = ..." for a cosmological one (as yt's timestamp with
/// redshift), else "t = ..." in code time.
fn label_text(time: f64, redshift: Option<f64>) -> String {
    match redshift {
        Some(z) => format!("z = {z:.3}"),
        None if time == 0.0 || (1e-3..1e5).contains(&time.abs()) => format!("t = {time:.4}"),
        None => format!("t = {time:.3e}"),
    }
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

/// The exposure of every frame: measured once (on the first frame) when `auto`, so that
/// frames stay comparable.
fn series_exposure(
    args: &RenderArgs,
    scene: &Scene,
    first: &mut Output,
    camera: &Camera,
) -> Result<ToneMap> {
    let mut tone = scene.tone_map;
    if render::auto_exposure(args, scene) {
        let image = render_image(first, scene, camera)?;
        tone.exposure = ToneMap::auto_exposure(&image, 99.5);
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
    let base = match &args.scene {
        Some(p) => Some(Scene::load(p)?),
        None => None,
    };
    let sources = sources(args, paths, base.as_ref())?;
    let (scene, mut outputs) = prepare(args, base, sources)?;
    if args.label_time {
        register_font()?;
    }
    let single = outputs.len() == 1;
    let first = outputs[0].as_mut().expect("present");
    let tone = series_exposure(args, &scene, first, &scene.camera)?;
    let bar = progress::bar("outputs", outputs.len() as u64);
    for (i, out) in outputs.iter_mut().enumerate() {
        let out = out.as_mut().expect("present");
        let path = if single {
            args.output.clone()
        } else {
            numbered(&args.output, i)
        };
        render_frame(out, &scene, &scene.camera, &tone, args.label_time, &path)?;
        bar.inc(1);
        bar.suspend(|| {
            println!(
                "{}: t = {}{} ({}), {} of {}, {}",
                path.display(),
                out.time,
                redshift_suffix(out.redshift),
                out.source
                    .path
                    .as_deref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "synthetic".into()),
                render::tf_name(&scene.transfer_function),
                scene.field,
                tf_range(&scene.transfer_function)
            )
        });
    }
    bar.finish_and_clear();
    if let Some(path) = &args.save_scene {
        scene.save(path)?;
        println!(
            "scene (first output, fixed range) saved to {}",
            path.display()
        );
    }
    Ok(())
}

fn lerp3(a: [f64; 3], b: [f64; 3], t: f64) -> [f64; 3] {
    [0, 1, 2].map(|k| a[k] + (b[k] - a[k]) * t)
}

/// `v` rotated by `angle` radians about the unit axis `k` (Rodrigues).
fn rotate(v: [f64; 3], k: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let cross = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    let dot = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    [0, 1, 2].map(|i| v[i] * c + cross[i] * s + k[i] * dot * (1.0 - c))
}

/// The camera path of a movie.
enum CameraPath {
    /// Orbit by this many degrees.
    Orbit { base: Camera, degrees: f64 },
    /// Interpolate between two cameras.
    Between { a: Camera, b: Camera },
}

impl CameraPath {
    /// The camera of frame `i` of `n`.
    fn camera(&self, i: u32, n: u32) -> Camera {
        match self {
            CameraPath::Orbit { base, degrees } => {
                // A whole number of turns would repeat the first frame at the end.
                let full = (degrees / 360.0).fract() == 0.0;
                let denom = if full || n < 2 { n } else { n - 1 };
                let angle = degrees.to_radians() * f64::from(i) / f64::from(denom.max(1));
                let norm = base.up.iter().map(|u| u * u).sum::<f64>().sqrt();
                let k = base.up.map(|u| u / norm);
                let rel = [0, 1, 2].map(|j| base.position[j] - base.look_at[j]);
                let r = rotate(rel, k, angle);
                Camera {
                    position: [0, 1, 2].map(|j| base.look_at[j] + r[j]),
                    ..*base
                }
            }
            CameraPath::Between { a, b } => {
                let t = if n < 2 {
                    0.0
                } else {
                    f64::from(i) / f64::from(n - 1)
                };
                let lens = match (a.lens, b.lens) {
                    (Lens::Perspective { fov_y: fa }, Lens::Perspective { fov_y: fb }) => {
                        Lens::Perspective {
                            fov_y: fa + (fb - fa) * t,
                        }
                    }
                    (Lens::Orthographic { width: wa }, Lens::Orthographic { width: wb }) => {
                        Lens::Orthographic {
                            width: wa + (wb - wa) * t,
                        }
                    }
                    (la, lb) => {
                        if t < 0.5 {
                            la
                        } else {
                            lb
                        }
                    }
                };
                Camera {
                    position: lerp3(a.position, b.position, t),
                    look_at: lerp3(a.look_at, b.look_at, t),
                    up: lerp3(a.up, b.up, t),
                    lens,
                }
            }
        }
    }
}

/// The file name of frame `i`.
fn frame_name(i: u32) -> String {
    format!("frame_{i:04}.png")
}

/// Remove temporary files an interrupted run left in the frame directory (atomic
/// writes name them `.frame_NNNN.png.tmp-PID`), returning how many.
fn remove_stale_temps(dir: &Path) -> Result<usize> {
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
fn encode_mp4(dir: &Path) -> Result<()> {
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

/// Run `amray movie`.
pub fn run(args: &MovieArgs) -> Result<()> {
    let r = &args.render;
    if args.frames == 0 {
        bail!("--frames must be at least 1");
    }
    let dir = &r.output;
    if dir.extension().is_some_and(|e| e == "png") {
        bail!(
            "-o names the frame directory, not an image: got {}",
            dir.display()
        );
    }
    let base = match (&args.from, &r.scene) {
        (Some(p), _) | (None, Some(p)) => Some(Scene::load(p)?),
        _ => None,
    };
    let paths = dataset::expand_outputs(&r.paths)?;
    let sources = sources(r, &paths, base.as_ref())?;
    let (scene, mut outputs) = prepare(r, base, sources)?;
    let path = match (&args.to, args.orbit) {
        (Some(to), _) => CameraPath::Between {
            a: scene.camera,
            b: Scene::load(to)?.camera,
        },
        (None, degrees) => CameraPath::Orbit {
            base: scene.camera,
            degrees: degrees.unwrap_or(0.0),
        },
    };
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let stale = remove_stale_temps(dir)?;
    if stale > 0 {
        println!("removed {stale} temporary files of an interrupted run");
    }
    let record = MovieRecord {
        frames: args.frames,
        label_time: r.label_time,
        path: match &path {
            CameraPath::Orbit { degrees, .. } => PathRecord::Orbit { degrees: *degrees },
            CameraPath::Between { b, .. } => PathRecord::To { camera: *b },
        },
        outputs: outputs.iter().flatten().map(|o| &o.source).collect(),
        scene: &scene,
    };
    let has_frames = (0..args.frames).any(|i| dir.join(frame_name(i)).is_file());
    record.claim(dir, has_frames)?;
    if r.label_time {
        register_font()?;
    }
    let n = args.frames;
    let m = outputs.len();
    let first = outputs[0].as_mut().expect("present");
    let tone = series_exposure(r, &scene, first, &path.camera(0, n))?;
    println!(
        "{n} frames over {m} outputs, {}x{} {} of {}, {}",
        scene.image.width,
        scene.image.height,
        render::tf_name(&scene.transfer_function),
        scene.field,
        tf_range(&scene.transfer_function)
    );
    let bar = progress::bar("frames", u64::from(n));
    let (mut reused, mut rendered) = (0, 0);
    for i in 0..n {
        // Frames spread evenly over the outputs, in time order.
        let k = (i as usize * m) / n as usize;
        // Outputs before k have all their frames: free their bricks.
        for o in outputs.iter_mut().take(k) {
            o.take();
        }
        let frame = dir.join(frame_name(i));
        if frame.is_file() {
            reused += 1;
        } else {
            let out = outputs[k]
                .as_mut()
                .expect("outputs are freed only once passed");
            render_frame(out, &scene, &path.camera(i, n), &tone, r.label_time, &frame)?;
            rendered += 1;
        }
        bar.inc(1);
    }
    bar.finish_and_clear();
    println!(
        "{}: {n} frames ({rendered} rendered, {reused} reused from an earlier run)",
        dir.display()
    );
    if let Some(p) = &r.save_scene {
        scene.save(p)?;
        println!("scene (first frame, fixed range) saved to {}", p.display());
    }
    encode_mp4(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_show_the_redshift_of_a_cosmological_output() {
        assert_eq!(label_text(2.5, Some(15.0)), "z = 15.000");
        assert_eq!(label_text(2.5, None), "t = 2.5000");
        assert_eq!(label_text(3.2e13, None), "t = 3.200e13");
    }

    #[test]
    fn a_quarter_orbit_about_z_turns_x_into_y() {
        let base = Camera {
            position: [1.0, 0.0, 0.0],
            look_at: [0.0, 0.0, 0.0],
            up: [0.0, 0.0, 2.0],
            lens: Lens::Perspective { fov_y: 30.0 },
        };
        let path = CameraPath::Orbit {
            base,
            degrees: 90.0,
        };
        let p = path.camera(1, 2).position;
        assert!((p[0]).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12 && p[2].abs() < 1e-12);
        // A full turn ends one step short of the start.
        let full = CameraPath::Orbit {
            base: path.camera(0, 2),
            degrees: 360.0,
        };
        let p = full.camera(2, 4).position;
        assert!((p[0] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn numbered_names_keep_the_extension() {
        assert_eq!(
            numbered(Path::new("a/out.png"), 3),
            PathBuf::from("a/out_0003.png")
        );
    }
}
