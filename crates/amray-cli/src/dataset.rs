//! Choosing the input dataset on the command line: a path on disk (format detected from
//! it) or a built-in synthetic preset. Opening it is the library's
//! ([`amray::scene::DataSource::open`]); this module parses the arguments and prints
//! what the reader found.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use amray::Hierarchy;
use amray::io::Dataset;
use amray::scene::DataSource;
use amray::synth::SynthOptions;

/// Where the data come from: exactly one of a path or `--synth`.
#[derive(Args, Debug, Clone)]
#[group(required = true, multiple = false)]
pub struct DatasetArgs {
    /// A dataset on disk: an AMReX plotfile directory, or an Enzo parameter file (or
    /// its DDxxxx directory).
    pub path: Option<PathBuf>,
    /// A built-in synthetic "first star" dataset: data1 (32³ root), data2 (64³), data3 (128³), data4 (256³).
    #[arg(long, value_name = "PRESET")]
    pub synth: Option<String>,
}

/// Options of the synthetic generator, shown with `--synth`.
#[derive(Args, Debug, Clone)]
pub struct SynthArgs {
    /// Random seed of the synthetic dataset.
    #[arg(long, default_value_t = SynthOptions::default().seed)]
    pub seed: u64,
}

/// The source the user named.
pub fn source(data: &DatasetArgs, synth: &SynthArgs) -> DataSource {
    DataSource {
        path: data.path.clone(),
        synth: data.synth.clone(),
        seed: Some(synth.seed),
    }
}

/// Open the dataset the user named.
pub fn open(data: &DatasetArgs, synth: &SynthArgs) -> Result<Hierarchy> {
    Ok(source(data, synth).open()?.hierarchy)
}

/// Print the format a dataset was found in and the reader's notes, one line each.
pub fn print_found(ds: &Dataset) {
    println!("format: {}", ds.format_name());
    for n in &ds.notes {
        println!("note: {n}");
    }
}
