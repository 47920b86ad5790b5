//! How evenly `Regions::assign` deals a preset's ray-casting cost (`ray_costs`) out to
//! processes: for 2 to 4 ranks and 1, 2, 4 or 8 regions per rank, the largest rank's
//! cost over the mean (1 is perfect), next to the partial images each frame composites.
//!
//! `cargo run --release -p amray --example region_balance -- data2 data3`

use amray::partition::Partition;
use amray::render::{Regions, ray_costs};
use amray::synth::{Preset, SynthOptions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let presets: Vec<String> = std::env::args().skip(1).collect();
    println!("| preset | ranks | regions per rank | max / mean cost | partial images |");
    println!("|---|---:|---:|---:|---:|");
    for name in &presets {
        let h = Preset::from_name(name)?.generate(&SynthOptions::default())?;
        let part = Partition::build(&h);
        let costs = ray_costs(&part);
        for ranks in 2..=4 {
            for per_rank in [1, 2, 4, 8] {
                let (regions, owned) = Regions::assign(&part, &costs, ranks, per_rank)?;
                let loads: Vec<f64> = owned
                    .iter()
                    .map(|o| o.iter().map(|&r| regions.cost(r) as f64).sum())
                    .collect();
                let mean = loads.iter().sum::<f64>() / ranks as f64;
                let max = loads.iter().cloned().fold(0.0, f64::max);
                println!(
                    "| {name} | {ranks} | {per_rank} | {:.3} | {} |",
                    max / mean,
                    regions.len()
                );
            }
        }
    }
    Ok(())
}
