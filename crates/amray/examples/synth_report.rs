//! Generate the synthetic presets, print their refinement reports, and time generation
//! plus the min/max of every field (what `amray info --synth` does).
//!
//! `cargo run --release --example synth_report [data1|data2|data3] [seed]`
//! (set `SYNTH_NO_STATS` to time generation alone).

use std::time::Instant;

use amray::synth::{Preset, SynthOptions};

fn main() -> amray::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let presets = match args.first() {
        Some(name) => vec![Preset::from_name(name)?],
        None => Preset::ALL.to_vec(),
    };
    let mut opts = SynthOptions::default();
    if let Some(seed) = args.get(1) {
        opts.seed = seed.parse().expect("seed must be an integer");
    }
    for p in presets {
        let t0 = Instant::now();
        let (h, report) = p.generate_with_report(&opts)?;
        let t_gen = t0.elapsed();
        let t1 = Instant::now();
        let mut stats = Vec::new();
        let fields = if std::env::var_os("SYNTH_NO_STATS").is_some() {
            0
        } else {
            h.fields().len()
        };
        for f in 0..fields {
            stats.push((h.fields()[f].clone(), h.field_stats(f)?));
        }
        let t_stats = t1.elapsed();
        println!("{p} (seed {}):\n{report}", opts.seed);
        for (name, s) in stats {
            println!(
                "  {name:12} min {:.4e} max {:.4e} ({} values)",
                s.min, s.max, s.count
            );
        }
        println!(
            "  generate {:.3} s, field stats {:.3} s, total {:.3} s\n",
            t_gen.as_secs_f64(),
            t_stats.as_secs_f64(),
            (t_gen + t_stats).as_secs_f64()
        );
    }
    Ok(())
}
