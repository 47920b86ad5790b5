//! `amray info`: what a dataset holds — levels, patches, cells, coverage, fields with
//! their ranges, and bytes of field data — as text or one JSON object.

use anyhow::{Context, Result};
use clap::Args;
use serde::Serialize;

use amray::io::Dataset;

use crate::dataset::{self, DatasetArgs, SynthArgs};

/// Arguments of `amray info`.
#[derive(Args, Debug)]
// A dataset is required unless `--gpu` asks about the adapter instead.
#[command(mut_group("DatasetArgs", |g| g.required(false)))]
pub struct InfoArgs {
    #[command(flatten)]
    data: DatasetArgs,
    #[command(flatten)]
    synth: SynthArgs,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Describe the GPU adapter (name, backend, driver, limits) instead of a dataset.
    #[arg(long, exclusive = true)]
    gpu: bool,
}

#[derive(Serialize)]
struct Info {
    origin: String,
    format: String,
    notes: Vec<String>,
    domain: [i64; 3],
    prob_lo: [f64; 3],
    prob_hi: [f64; 3],
    time: f64,
    centering: amray::Centering,
    levels: Vec<LevelInfo>,
    fields: Vec<FieldInfo>,
    patches: usize,
    field_bytes: u64,
    seconds: f64,
}

#[derive(Serialize)]
struct LevelInfo {
    level: usize,
    ratio_to_next: Option<i64>,
    patches: usize,
    cells: u64,
    covered_fraction: f64,
    dx: [f64; 3],
}

#[derive(Serialize)]
struct FieldInfo {
    name: String,
    min: f64,
    max: f64,
    non_finite: u64,
}

/// Run `amray info`.
pub fn run(args: &InfoArgs) -> Result<()> {
    if args.gpu {
        return super::gpu::info();
    }
    let start = std::time::Instant::now();
    if args.data.path.is_none() && args.data.synth.is_none() {
        anyhow::bail!("give a dataset path or --synth PRESET (or --gpu for the adapter)");
    }
    let ds = dataset::source(&args.data, &args.synth).open()?;
    let info = collect(&ds, start)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
    } else {
        print_text(&info);
    }
    Ok(())
}

fn collect(ds: &Dataset, start: std::time::Instant) -> Result<Info> {
    let h = &ds.hierarchy;
    let levels = h
        .levels()
        .iter()
        .enumerate()
        .map(|(l, lev)| LevelInfo {
            level: l,
            // Ratios are reported as one number, like yt and AMReX do, when isotropic.
            ratio_to_next: lev.ratio_to_next().map(|r| r[0]),
            patches: lev.patches().len(),
            cells: lev.num_cells(),
            covered_fraction: h.covered_fraction(l),
            dx: lev.dx(),
        })
        .collect();
    let mut fields = Vec::new();
    for (i, name) in h.fields().iter().enumerate() {
        let s = h
            .field_stats(i)
            .with_context(|| format!("reading field {name}"))?;
        fields.push(FieldInfo {
            name: name.clone(),
            min: s.min,
            max: s.max,
            non_finite: s.non_finite,
        });
    }
    let g = h.geometry();
    Ok(Info {
        origin: h.origin().to_string(),
        format: ds.format_name().to_string(),
        notes: ds.notes.clone(),
        domain: g.domain.size(),
        prob_lo: g.prob_lo,
        prob_hi: g.prob_hi,
        time: h.time(),
        centering: h.centering(),
        levels,
        fields,
        patches: h.num_patches(),
        field_bytes: h.field_bytes(4),
        seconds: start.elapsed().as_secs_f64(),
    })
}

fn print_text(info: &Info) {
    let [nx, ny, nz] = info.domain;
    println!("dataset   {}", info.origin);
    println!("format: {}", info.format);
    println!(
        "domain    {nx} x {ny} x {nz} cells on [{:?} .. {:?}], time {}",
        info.prob_lo, info.prob_hi, info.time
    );
    println!("centering {:?}", info.centering);
    for n in &info.notes {
        println!("note: {n}");
    }
    println!();
    println!("level  ratio  patches        cells   covered  dx");
    for l in &info.levels {
        let ratio = l.ratio_to_next.map_or("-".to_string(), |r| r.to_string());
        println!(
            "{:>5}  {:>5}  {:>7}  {:>11}  {:>7.3}%  {:.4e}",
            l.level,
            ratio,
            l.patches,
            l.cells,
            100.0 * l.covered_fraction,
            l.dx[0]
        );
    }
    let cells: u64 = info.levels.iter().map(|l| l.cells).sum();
    println!("total         {:>7}  {:>11}", info.patches, cells);
    println!();
    println!("field                 min             max   non-finite");
    for f in &info.fields {
        println!(
            "{:<12} {:>15.6e} {:>15.6e}   {}",
            f.name, f.min, f.max, f.non_finite
        );
    }
    println!();
    println!(
        "field data {} bytes as f32 ({:.1} MiB); read in {:.3} s",
        info.field_bytes,
        info.field_bytes as f64 / (1024.0 * 1024.0),
        info.seconds
    );
}
