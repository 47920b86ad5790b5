//! The `amray` command-line tool: parses arguments and dispatches to one module per
//! subcommand. Library errors are wrapped with context here and printed once.

mod commands;
mod dataset;
mod memory;
#[cfg(feature = "mpi")]
mod mpi;
mod progress;

use clap::{Parser, Subcommand};

/// Volume rendering of block-structured AMR simulation output.
#[derive(Parser, Debug)]
#[command(name = "amray", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print the levels, patches, fields and sizes of a dataset.
    Info(commands::info::InfoArgs),
    /// Write a dataset as an AMReX plotfile.
    Convert(commands::convert::ConvertArgs),
    /// Render the built-in first-star dataset to demo.png.
    Demo(commands::demo::DemoArgs),
    /// Render an image of a dataset (PNG, EXR or NPY).
    Render(Box<commands::render::RenderArgs>),
    /// Render a movie: a camera path (orbit or between two scenes) over a time series,
    /// as numbered PNG frames in a directory (and an MP4 when ffmpeg is on the PATH).
    Movie(Box<commands::movie::MovieArgs>),
    /// Plot the physical model's temperature colours, or render its reddening strip.
    Optics(commands::optics::OpticsArgs),
    /// Measure rendering speed on the synthetic presets.
    Bench(commands::bench::BenchArgs),
    /// Explore a dataset in an interactive window (F1 lists the shortcuts).
    View(Box<commands::view::ViewArgs>),
    /// Measure image quality against the converged reference (PSNR tables, Figure 6).
    Quality(commands::quality::QualityArgs),
}

fn main() {
    let cli = Cli::parse();
    #[cfg(feature = "mpi")]
    let mpi = mpi::start();
    let result = match cli.command {
        Command::Info(args) => commands::info::run(&args),
        Command::Convert(args) => commands::convert::run(&args),
        Command::Demo(args) => commands::demo::run(&args),
        Command::Render(args) => commands::render::run(&args),
        Command::Movie(args) => commands::movie::run(&args),
        Command::Optics(args) => commands::optics::run(&args),
        Command::Bench(args) => commands::bench::run(&args),
        Command::View(args) => commands::view::run(*args),
        Command::Quality(args) => commands::quality::run(&args),
    };
    // MPI ends (or, on an error on one of several ranks, aborts) before `exit`.
    #[cfg(feature = "mpi")]
    let result = mpi.finish(result);
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
