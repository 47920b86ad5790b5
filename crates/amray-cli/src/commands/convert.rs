//! `amray convert`: write any readable dataset as an AMReX plotfile.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};

use amray::io::plotfile::{self, Precision};

use crate::dataset::{self, DatasetArgs, SynthArgs};

/// Arguments of `amray convert`.
#[derive(Args, Debug)]
pub struct ConvertArgs {
    #[command(flatten)]
    data: DatasetArgs,
    #[command(flatten)]
    synth: SynthArgs,
    /// Output plotfile directory (replaced atomically if it exists).
    #[arg(short, long)]
    output: PathBuf,
    /// Precision of the written values.
    #[arg(long, value_enum, default_value_t = PrecisionArg::F32)]
    precision: PrecisionArg,
    /// Split every patch into boxes of at most this many cells per side, as AMReX's
    /// max_grid_size does (a multiple of the refinement ratios keeps the levels aligned).
    #[arg(long)]
    max_grid_size: Option<i64>,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum PrecisionArg {
    F32,
    F64,
}

/// Run `amray convert`.
pub fn run(args: &ConvertArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let mut h = dataset::open(&args.data, &args.synth)?;
    if let Some(max) = args.max_grid_size {
        h = h
            .split_patches(max)
            .with_context(|| format!("--max-grid-size {max}"))?;
    }
    let precision = match args.precision {
        PrecisionArg::F32 => Precision::F32,
        PrecisionArg::F64 => Precision::F64,
    };
    plotfile::write(&h, &args.output, precision)
        .with_context(|| format!("writing plotfile {}", args.output.display()))?;
    println!(
        "wrote {} ({} levels, {} patches, {} fields) in {:.2} s",
        args.output.display(),
        h.levels().len(),
        h.num_patches(),
        h.fields().len(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
