//! `amray info`: what a dataset holds — levels, patches, cells, coverage, fields with
//! their ranges, and bytes of field data — as text or one JSON object (the library's
//! `amray::info::DatasetInfo`, which the Python module's `Hierarchy.info()` shares).

use anyhow::Result;
use clap::Args;

use amray::info::DatasetInfo;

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
    let info = DatasetInfo::collect(&ds, start)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&info)?);
    } else {
        print_text(&info);
    }
    Ok(())
}

fn print_text(info: &DatasetInfo) {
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
