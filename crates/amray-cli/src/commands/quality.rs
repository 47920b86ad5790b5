//! `amray quality`: image quality against the converged reference (issue 15 §2) on a
//! synthetic preset's bench view: ray casting at several steps and the slice baseline
//! at each frame-buffer precision, RMSE and PSNR (linear and 8-bit, whole image and
//! inside the level-boundary mask), written as `results/quality-<preset>.json`,
//! `quality.md` and the Figure 6 PNG `figure6.png` under `--out-dir`. The measurement
//! itself is the library's (`amray::quality::measure`); this module shows its progress
//! and writes its files.

mod figure;
mod markdown;

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::Args;

use amray::io::write_atomic;
use amray::quality::{QualitySpec, measure};
use amray::render::{CpuRenderer, bench_view};
use amray::synth::{Preset, SynthOptions};

use crate::progress;

/// Arguments of `amray quality`.
#[derive(Args, Debug)]
pub struct QualityArgs {
    /// The synthetic preset measured (data1, data2, data3, data4).
    #[arg(long, default_value = "data2")]
    pub preset: String,
    /// Where quality.md, figure6.png and results/quality-<preset>.json go.
    #[arg(long, default_value = "bench")]
    pub out_dir: PathBuf,
    /// Image width.
    #[arg(long, default_value_t = 760)]
    pub width: u32,
    /// Image height.
    #[arg(long, default_value_t = 700)]
    pub height: u32,
}

/// Run `amray quality`.
pub fn run(args: &QualityArgs) -> Result<()> {
    if args.width == 0 || args.height == 0 {
        bail!("--width and --height must be at least 1");
    }
    let preset = Preset::from_name(&args.preset)?;
    let start = std::time::Instant::now();
    let h = preset.generate(&SynthOptions::default())?;
    let renderer = CpuRenderer::new(&h, "density")?;
    let camera = bench_view::camera(h.geometry());
    let spec = QualitySpec {
        width: args.width,
        height: args.height,
        ..QualitySpec::default()
    };
    let bar = progress::bar("quality", 0);
    let measured = measure(&renderer, &camera, &spec, &|stage, done, total| {
        bar.set_message(stage.to_string());
        bar.set_length(total);
        bar.set_position(done);
    })?;
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let results = args.out_dir.join("results");
    std::fs::create_dir_all(&results).with_context(|| format!("creating {}", results.display()))?;
    let json = results.join(format!("quality-{}.json", preset.name()));
    let report = serde_json::json!({
        "preset": preset.name(),
        "patches": h.num_patches(),
        "levels": h.levels().len(),
        "blocks": renderer.partition().blocks().len(),
        "threads": rayon::current_num_threads(),
        "seconds": seconds,
        "quality": measured.report,
    });
    write_atomic(&json, serde_json::to_string_pretty(&report)?.as_bytes())
        .with_context(|| format!("writing {}", json.display()))?;
    let figure_path = args.out_dir.join("figure6.png");
    let fig = match &measured.images {
        Some(images) => {
            let tf = measured
                .report
                .transfer_functions
                .iter()
                .find(|t| t.name == images.name)
                .context("the kept images' transfer function is in the report")?;
            Some(figure::write(&figure_path, images, tf, &camera, &renderer)?)
        }
        None => None,
    };
    let md = args.out_dir.join("quality.md");
    let text = markdown::render(args, preset, &h, &measured, fig.as_ref(), seconds);
    write_atomic(&md, text.as_bytes()).with_context(|| format!("writing {}", md.display()))?;
    for tf in &measured.report.transfer_functions {
        for row in &tf.rows {
            match (&row.whole, &row.boundary) {
                (Some(w), Some(b)) => println!(
                    "{:<9} {:<13} PSNR {:>6} dB linear, {:>6} dB 8-bit; in the mask {:>6} / {:>6} dB",
                    tf.name,
                    row.label(),
                    markdown::db(w.linear.psnr),
                    markdown::db(w.rgb8.psnr),
                    markdown::db(b.linear.psnr),
                    markdown::db(b.rgb8.psnr),
                ),
                _ => println!(
                    "{:<9} {:<13} not measured: {}",
                    tf.name,
                    row.label(),
                    row.note.as_deref().unwrap_or("no image")
                ),
            }
        }
    }
    println!(
        "wrote {}, {}{} in {seconds:.1} s",
        json.display(),
        md.display(),
        if fig.is_some() {
            format!(", {}", figure_path.display())
        } else {
            String::new()
        }
    );
    Ok(())
}
