//! The command line of `amray view`: which data to open, on which backend, where
//! screenshots and saved scenes go, and the window's starting size.

use std::path::PathBuf;

use amray::scene::DataSource;
use amray_gpu::Backend;
use clap::Args;

/// Open a dataset in an interactive window.
#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// A dataset on disk: an AMReX plotfile directory, or an Enzo parameter file (or
    /// its DDxxxx directory).
    #[arg(required_unless_present = "synth", conflicts_with = "synth")]
    pub path: Option<PathBuf>,
    /// A built-in synthetic "first star" dataset: data1 (32³ root), data2 (64³), data3 (128³), data4 (256³).
    #[arg(long, value_name = "PRESET")]
    pub synth: Option<String>,
    /// Random seed of the synthetic dataset (its preset's default when absent).
    #[arg(long, requires = "synth")]
    pub seed: Option<u64>,
    /// Renderer: the GPU on the window's device, the CPU, or auto (the GPU when it
    /// works, else the CPU; the status bar says which and why).
    #[arg(long, default_value = "auto", value_parser = parse_backend)]
    pub backend: Backend,
    /// Where screenshots (S) and saved scenes (Ctrl+S) are written.
    #[arg(long, default_value = ".", value_name = "DIR")]
    pub out_dir: PathBuf,
    /// The window's starting size in points, WIDTHxHEIGHT.
    #[arg(long, default_value = "1024x720", value_parser = parse_size)]
    pub window: [u32; 2],
}

fn parse_backend(s: &str) -> Result<Backend, String> {
    let b: Backend = s.parse().map_err(|e: amray::Error| e.to_string())?;
    if b.is_slices() {
        return Err(format!(
            "the viewer draws with the ray casters (cpu, gpu, auto); {s} is the paper's \
             comparison baseline, for amray render and amray bench"
        ));
    }
    Ok(b)
}

fn parse_size(s: &str) -> Result<[u32; 2], String> {
    let bad = || format!("expected WIDTHxHEIGHT with sides 200 to 8192, got {s:?}");
    let (w, h) = s.split_once('x').ok_or_else(bad)?;
    let side = |v: &str| match v.trim().parse::<u32>() {
        Ok(v) if (200..=8192).contains(&v) => Ok(v),
        _ => Err(bad()),
    };
    Ok([side(w)?, side(h)?])
}

impl ViewArgs {
    /// The data source the arguments name.
    pub fn source(&self) -> DataSource {
        match (&self.path, &self.synth) {
            (Some(p), _) => DataSource::path(p.clone()),
            (None, Some(s)) => DataSource::synth(s, self.seed),
            // clap requires one of them; `open` refuses a source naming neither.
            (None, None) => DataSource {
                path: None,
                synth: None,
                seed: None,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        view: ViewArgs,
    }

    fn parse(args: &[&str]) -> Result<ViewArgs, clap::Error> {
        Cli::try_parse_from(std::iter::once("view").chain(args.iter().copied())).map(|c| c.view)
    }

    #[test]
    fn a_path_or_a_preset_is_required_and_not_both() {
        assert!(parse(&[]).is_err());
        assert!(parse(&["a.plt", "--synth", "data1"]).is_err());
        let a = parse(&["--synth", "data1", "--seed", "4"]).unwrap();
        assert_eq!(a.source(), DataSource::synth("data1", Some(4)));
        assert_eq!(a.backend, Backend::Auto);
        let p = parse(&["plt00010", "--backend", "cpu"]).unwrap();
        assert_eq!(p.source(), DataSource::path("plt00010"));
        assert_eq!(p.backend, Backend::Cpu);
    }

    #[test]
    fn bad_sizes_and_backends_name_the_rule() {
        let e = parse(&["--synth", "data1", "--window", "10x10"]).unwrap_err();
        assert!(e.to_string().contains("WIDTHxHEIGHT"), "{e}");
        let e = parse(&["--synth", "data1", "--backend", "vulkan"]).unwrap_err();
        assert!(e.to_string().contains("cpu, gpu, auto"), "{e}");
        for slices in ["slices", "slices-gpu", "slices-cpu"] {
            let e = parse(&["--synth", "data1", "--backend", slices]).unwrap_err();
            assert!(e.to_string().contains("ray casters"), "{slices}: {e}");
        }
        assert_eq!(
            parse(&["--synth", "data1", "--window", "800x600"])
                .unwrap()
                .window,
            [800, 600]
        );
    }
}
