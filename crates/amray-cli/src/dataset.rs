//! Choosing the input dataset: a path on disk (format detected from it) or a built-in
//! synthetic preset. Shared by every subcommand that reads data.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use amray::Hierarchy;
use amray::scene::DataSource;
use amray::synth::{Preset, SynthOptions};

/// Where the data come from: exactly one of a path or `--synth`.
#[derive(Args, Debug, Clone)]
#[group(required = true, multiple = false)]
pub struct DatasetArgs {
    /// A dataset on disk: an AMReX plotfile directory, or an Enzo parameter file (or
    /// its DDxxxx directory).
    pub path: Option<PathBuf>,
    /// A built-in synthetic "first star" dataset: data1 (32³ root), data2 (64³), data3 (128³).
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

/// Open the dataset the user named.
pub fn open(data: &DatasetArgs, synth: &SynthArgs) -> Result<Hierarchy> {
    open_source(&DataSource {
        path: data.path.clone(),
        synth: data.synth.clone(),
        seed: Some(synth.seed),
    })
}

/// What opening a dataset found out besides the hierarchy: the format and the
/// reader's notes (fields it derived, and how).
#[derive(Debug, Clone)]
pub struct Found {
    /// The format's name ("AMReX plotfile", "Enzo (packed HDF5)", "synthetic").
    pub format: String,
    /// One line each.
    pub notes: Vec<String>,
    /// A cosmological output's redshift, where the format gives it.
    pub redshift: Option<f64>,
}

impl Found {
    /// Print the format and the notes, one line each.
    pub fn print(&self) {
        println!("format: {}", self.format);
        for n in &self.notes {
            println!("note: {n}");
        }
    }
}

/// Open the dataset the user named, and say what was found.
pub fn open_described(data: &DatasetArgs, synth: &SynthArgs) -> Result<(Hierarchy, Found)> {
    open_source_described(&DataSource {
        path: data.path.clone(),
        synth: data.synth.clone(),
        seed: Some(synth.seed),
    })
}

/// Open a dataset described as in a scene file, and say what was found.
pub fn open_source_described(data: &DataSource) -> Result<(Hierarchy, Found)> {
    match (&data.synth, &data.path) {
        (None, Some(path)) => {
            let ds = amray::io::open_dataset(path)
                .with_context(|| format!("reading {}", path.display()))?;
            let found = Found {
                format: ds.format.name().to_string(),
                notes: ds.notes,
                redshift: ds.redshift,
            };
            Ok((ds.hierarchy, found))
        }
        _ => {
            let found = Found {
                format: "synthetic".into(),
                notes: Vec::new(),
                redshift: None,
            };
            Ok((open_source(data)?, found))
        }
    }
}

/// Open a dataset described as in a scene file.
pub fn open_source(data: &DataSource) -> Result<Hierarchy> {
    if let Some(name) = &data.synth {
        let preset = Preset::from_name(name)?;
        let opts = SynthOptions {
            seed: data.seed.unwrap_or(SynthOptions::default().seed),
            ..SynthOptions::default()
        };
        return preset
            .generate(&opts)
            .with_context(|| format!("generating synthetic preset {name}"));
    }
    let Some(path) = &data.path else {
        anyhow::bail!("the scene names no dataset: give a path or --synth PRESET");
    };
    amray::io::open(path).with_context(|| format!("reading {}", path.display()))
}

/// Expand the dataset paths of a time series: a path is kept as given, a shell-style
/// pattern (`*`, `?`, `[`) is expanded with `glob`. A pattern's matches that are no
/// dataset (`DD*/DD*` also matches `.hierarchy` and `.cpuNNNN` files) are dropped, and
/// an Enzo output matched through several of its files counts once.
pub fn expand_outputs(paths: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let mut out: Vec<PathBuf> = Vec::new();
    for path in paths {
        let text = path.to_string_lossy();
        if !text.contains(['*', '?', '[']) {
            out.push(path.clone());
            continue;
        }
        let matches = glob::glob(&text)
            .with_context(|| format!("bad pattern {text:?}"))?
            .collect::<std::result::Result<Vec<_>, _>>()
            .with_context(|| format!("expanding {text:?}"))?;
        let mut found = Vec::new();
        for m in &matches {
            let key = match amray::io::detect(m) {
                Ok(amray::io::Format::Enzo) => amray::io::enzo::parameter_file_for(m),
                Ok(_) => Some(m.clone()),
                Err(_) => None,
            };
            if let Some(k) = key.filter(|k| !found.contains(k) && !out.contains(k)) {
                found.push(k);
            }
        }
        if found.is_empty() {
            anyhow::bail!(
                "no dataset matches {text:?} ({} paths matched, none an AMReX plotfile or Enzo \
                 output)",
                matches.len()
            );
        }
        out.extend(found);
    }
    Ok(out)
}
