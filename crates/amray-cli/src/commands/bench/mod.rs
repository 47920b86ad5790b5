//! `amray bench`: the speed suite of issue 15 §3. Presets data1–data4 × backends (CPU
//! and GPU ray casting, CPU and GPU slices) on the bench view at the paper's 760×700,
//! each measurement repeated after a warm-up (median and spread), with the kD build per
//! preset. Writes `bench/results/<machine>.json`, `bench/paper.md` (the paper's Table 1
//! next to ours) and `bench/paper-fps.png`. Everything is measured in one process so
//! ratios between backends and presets are meaningful.
//!
//! `--json` prints the report on stdout and writes nothing; with `--backend gpu` alone it
//! is the GPU-next-to-CPU report that bench/device/run.sh reads (`device`).

mod cpu_detail;
mod device;
mod machine;
mod paper;
mod plot;
mod report;
mod stats;
mod suite;

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};

use amray::synth::Preset;

use super::gpu::GpuArgs;
use crate::progress;

/// Arguments of `amray bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Renderers to measure, comma-separated (default: all; GPU ones are skipped with a
    /// reason when no adapter works).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = SuiteBackend::ALL)]
    backend: Vec<SuiteBackend>,
    /// Presets to run, comma-separated (default: data1 to data4).
    #[arg(long, value_delimiter = ',', value_parser = parse_preset)]
    preset: Vec<Preset>,
    /// Timed frames per measurement, after one warm-up frame.
    #[arg(long, visible_alias = "frames", default_value_t = 5,
          value_parser = clap::value_parser!(u32).range(1..=1000))]
    repeat: u32,
    /// Stop repeating a measurement once its timed frames took this many seconds (the
    /// first frame always runs; each spread says how many ran).
    #[arg(long, default_value_t = 20.0)]
    budget: f64,
    /// Image width.
    #[arg(long, default_value_t = 760, value_parser = clap::value_parser!(u32).range(1..=16384))]
    width: u32,
    /// Image height.
    #[arg(long, default_value_t = 700, value_parser = clap::value_parser!(u32).range(1..=16384))]
    height: u32,
    /// The name of this machine in `results/<machine>.json` (default: the host name).
    #[arg(long)]
    machine: Option<String>,
    /// Where `results/`, `paper.md` and `paper-fps.png` go (and where `quality.md` and
    /// `yt.md` are read from).
    #[arg(long, default_value = "bench")]
    out: PathBuf,
    /// Print the report as JSON on stdout and write no files (with `--backend gpu` alone:
    /// the GPU-next-to-CPU report, also at 1920x1080, that bench/device/run.sh reads).
    #[arg(long)]
    json: bool,
    /// The GPU renderer's options.
    #[command(flatten)]
    gpu: GpuArgs,
}

/// A backend the suite measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SuiteBackend {
    /// The CPU ray caster.
    Cpu,
    /// The GPU ray caster.
    Gpu,
    /// The slice-based baseline on the CPU (docs/design.md §7.1).
    SlicesCpu,
    /// The slice-based baseline rasterised on the GPU.
    SlicesGpu,
}

impl SuiteBackend {
    /// Every backend, in the order the suite runs them by default.
    pub const ALL: [SuiteBackend; 4] = [
        SuiteBackend::Cpu,
        SuiteBackend::SlicesCpu,
        SuiteBackend::Gpu,
        SuiteBackend::SlicesGpu,
    ];

    /// The name on the command line and in the reports.
    pub fn name(self) -> &'static str {
        match self {
            SuiteBackend::Cpu => "cpu",
            SuiteBackend::Gpu => "gpu",
            SuiteBackend::SlicesCpu => "slices-cpu",
            SuiteBackend::SlicesGpu => "slices-gpu",
        }
    }
}

fn parse_preset(s: &str) -> Result<Preset, String> {
    s.parse::<Preset>().map_err(|e| e.to_string())
}

/// A `--machine` name is a file name: letters, digits, `.`, `_` and `-`, not starting
/// with a dot.
fn check_machine(name: &str) -> Result<()> {
    let ok = !name.is_empty()
        && name.len() <= 100
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if !ok {
        bail!(
            "--machine {name:?}: must be 1 to 100 letters, digits, '.', '_' or '-', \
             not starting with '.' (it names results/<machine>.json)"
        );
    }
    Ok(())
}

/// Run `amray bench`.
pub fn run(args: &BenchArgs) -> Result<()> {
    if let Some(m) = &args.machine {
        check_machine(m)?;
    }
    if !(args.budget.is_finite() && args.budget >= 0.0) {
        bail!(
            "--budget must be a number of seconds, 0 or more; got {}",
            args.budget
        );
    }
    let presets = if args.preset.is_empty() {
        Preset::ALL.to_vec()
    } else {
        dedup(&args.preset)
    };
    let backends = dedup(&args.backend);
    if args.json && backends == [SuiteBackend::Gpu] {
        return device::bench(&presets, args.repeat, (args.width, args.height), args.gpu);
    }
    let settings = suite::Settings {
        presets,
        backends,
        repeat: args.repeat,
        size: (args.width, args.height),
        gpu: args.gpu,
        machine: args.machine.clone(),
        budget_s: args.budget,
    };
    let bar = progress::bar("bench", suite::steps(&settings));
    let report = suite::run(&settings, &bar)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    print_summary(&report);
    write_outputs(&report, &args.out)
}

/// `items` without repeats, in first-seen order.
fn dedup<T: PartialEq + Copy>(items: &[T]) -> Vec<T> {
    let mut out = Vec::new();
    for &i in items {
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out
}

fn print_summary(report: &report::SuiteReport) {
    for p in &report.presets {
        println!(
            "{:<6} {:>6} patches {:>6} leaves | kD build {} ms",
            p.preset,
            p.patches,
            p.leaves,
            p.kd_build_ms.describe(stats::sig3)
        );
        for row in &p.rows {
            match &row.fps {
                Some(fps) => println!(
                    "       {:<10} {} fps, {:.1} Msamples/s",
                    row.backend,
                    fps.describe(stats::sig3),
                    row.msamples_per_s.unwrap_or(0.0)
                ),
                None => println!(
                    "       {:<10} {}",
                    row.backend,
                    row.note.as_deref().unwrap_or("")
                ),
            }
        }
    }
    println!("suite: {:.1} s", report.total_s);
}

/// The JSON, paper.md and the plot under `out`.
fn write_outputs(report: &report::SuiteReport, out: &Path) -> Result<()> {
    let results = out.join("results");
    std::fs::create_dir_all(&results).with_context(|| format!("creating {}", results.display()))?;
    let json = results.join(format!("{}.json", report.machine.machine));
    report.write(&json)?;
    const PLOT: &str = "paper-fps.png";
    plot::write(report, &out.join(PLOT))?;
    let md = out.join("paper.md");
    amray::io::write_atomic(&md, paper::markdown(report, out, PLOT).as_bytes())
        .with_context(|| format!("writing {}", md.display()))?;
    println!(
        "wrote {}, {} and {}",
        json.display(),
        md.display(),
        out.join(PLOT).display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn machine_names_are_file_names() {
        for ok in ["vm", "epyc-2x", "h100.lent_1"] {
            assert!(check_machine(ok).is_ok(), "{ok}");
        }
        for bad in ["", ".hidden", "a/b", "..", "x y", &"a".repeat(101)] {
            let e = check_machine(bad).unwrap_err().to_string();
            assert!(e.contains("--machine"), "{e}");
        }
    }

    #[test]
    fn dedup_keeps_first_order() {
        assert_eq!(dedup(&[3, 1, 3, 2, 1]), [3, 1, 2]);
    }
}
