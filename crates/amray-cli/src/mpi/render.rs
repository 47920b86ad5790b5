//! `amray render` on several ranks: one image, rendered in parts and composited; rank 0
//! writes it (atomically, as the one-process command does) and prints the per-rank
//! report: time, bytes composited and peak memory.

use anyhow::{Result, bail};

use amray_gpu::Backend;
use amray_mpi::World;

use super::ranked::Ranked;
use crate::commands::render::{self as cmd, RenderArgs};

/// What the MPI path does not do (yet): refused on every rank alike.
pub(super) fn refuse_unsupported(args: &RenderArgs) -> Result<()> {
    if args.backend != Backend::Cpu {
        bail!("under mpirun each rank renders on the CPU: leave out --backend or set it to cpu");
    }
    if args.reference {
        bail!("--reference renders in one process: run it without mpirun");
    }
    Ok(())
}

/// Run `amray render` as one of several ranks.
pub fn render(args: &RenderArgs, world: &'static World) -> Result<()> {
    refuse_unsupported(args)?;
    amray::image::ImageFormat::from_path(&args.output)?;
    let outputs = amray::series::expand_outputs(&args.paths)?;
    if outputs.len() > 1 || args.label_time {
        bail!(
            "under mpirun, render takes one dataset (series and --label-time run in one process)"
        );
    }
    let base = cmd::load_scene(args.scene.as_deref())?;
    let data = cmd::data_source(args, outputs.first(), base.as_ref(), args.scene.as_deref())?;
    let ds = data.open()?;
    let h = &ds.hierarchy;
    let (mut scene, _) = cmd::build_scene(args, base, args.scene.as_deref(), data, h)?;
    let capped = amray::render::level_cap::for_max_level(h, scene.render.max_level)?;
    let ranked = Ranked::new(world, &capped, &scene.field, scene.render.memory_budget)?;
    let optics = ranked.optics(&scene.transfer_function)?;
    let size = [scene.image.width, scene.image.height];
    let frame = ranked.frame(world, &scene.camera, size, &optics, &scene.render)?;
    let figures = world.gather_on_root(frame.figures());
    let regions = world.gather_on_root(ranked.region_figures(world.rank()));
    let (Some(image), Some(figures), Some(regions)) = (frame.image, figures, regions) else {
        return Ok(());
    };
    // Rank 0 from here on.
    cmd::write_output(args, &mut scene, h.origin(), &image)?;
    let frame_us = figures.iter().map(|f| f[0]).max().unwrap_or(0);
    println!(
        "{}: {}x{} {} of {} on {} ranks in {:.3} s (the slowest rank's partial image, then compositing)",
        args.output.display(),
        size[0],
        size[1],
        scene.transfer_function.name(),
        scene.field,
        world.size(),
        frame_us as f64 * 1e-6,
    );
    print_report(&figures, &regions);
    if let Some(path) = &args.save_scene {
        scene.save(path)?;
        println!("scene saved to {}", path.display());
    }
    Ok(())
}

/// One line per rank: its region, times, bytes composited, and memory: the field data
/// and bricks it held at most, and its peak resident set.
pub(super) fn print_report(figures: &[[u64; 7]], regions: &[[u64; 5]]) {
    let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
    for (r, (f, g)) in figures.iter().zip(regions).enumerate() {
        println!(
            "rank {r}: {} blocks ({} samples), set-up {:.3} s, frame {:.3} s, tile loop {:.3} s ({:.1} Msamples/s), composite {:.3} s, sent {} B, received {} B, data held {:.1} MiB (read {:.1} MiB), peak RSS {:.1} MiB",
            g[0],
            g[1],
            g[2] as f64 * 1e-3,
            f[0] as f64 * 1e-6,
            f[1] as f64 * 1e-6,
            f[6] as f64 / f[1].max(1) as f64,
            f[2] as f64 * 1e-6,
            f[3],
            f[4],
            mib(g[3]),
            mib(g[4]),
            mib(f[5]),
        );
    }
}
