//! The command line of `amray view`: which data to open (one dataset, or the outputs of
//! a time series), which field, on which backend, where screenshots and saved scenes
//! go, and the window's starting size.

use std::path::PathBuf;

use amray_gpu::Backend;
use clap::Args;

use crate::open::OpenRequest;

/// Open a dataset in an interactive window.
#[derive(Args, Debug, Clone)]
pub struct ViewArgs {
    /// A dataset on disk: an AMReX plotfile directory, or an Enzo parameter file (or
    /// its DDxxxx directory). Several paths, or a quoted pattern (`'out/plt*'`), open
    /// a time series, in time order, with a slider and play (Space).
    #[arg(required_unless_present = "synth", conflicts_with = "synth")]
    pub paths: Vec<PathBuf>,
    /// A built-in synthetic "first star" dataset: data1 (32³ root), data2 (64³), data3 (128³), data4 (256³).
    #[arg(long, value_name = "PRESET")]
    pub synth: Option<String>,
    /// Random seed of the synthetic dataset (its preset's default when absent).
    #[arg(long, requires = "synth")]
    pub seed: Option<u64>,
    /// The field to show (the dataset's default when absent).
    #[arg(long, value_name = "NAME")]
    pub field: Option<String>,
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
    /// What the arguments ask to open.
    pub fn request(&self) -> OpenRequest {
        OpenRequest {
            paths: self.paths.clone(),
            synth: self.synth.clone().map(|s| (s, self.seed)),
            field: self.field.clone(),
            size: self.window,
            field_setting: "--field",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amray::scene::DataSource;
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
        assert_eq!(
            a.request().sources().unwrap(),
            [DataSource::synth("data1", Some(4))]
        );
        assert_eq!(a.backend, Backend::Auto);
        let p = parse(&["plt00010", "--backend", "cpu", "--field", "Density"]).unwrap();
        assert_eq!(
            p.request().sources().unwrap(),
            [DataSource::path("plt00010")]
        );
        assert_eq!(p.backend, Backend::Cpu);
        assert_eq!(p.request().field.as_deref(), Some("Density"));
        let s = parse(&["plt00010", "plt00020"]).unwrap();
        assert_eq!(s.request().sources().unwrap().len(), 2, "a series");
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
