//! One rank's renderer: the split of the domain into regions dealt out to the ranks
//! (the same on every rank: the partition and the costs are deterministic), this rank's
//! share of the data behind a `CpuRenderer`, and a frame made of its regions' partial
//! images composited with every other rank's.

use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;

use amray::camera::Camera;
use amray::optics::{Optics, TransferFunction};
use amray::partition::Partition;
use amray::render::{
    CpuRenderer, MemoryBudget, Regions, RenderOptions, Residency, Share, ray_costs,
};
use amray::{Hierarchy, Image};
use amray_mpi::World;
use amray_mpi::direct_send::direct_send;
use amray_mpi::memory::peak_rss_bytes;
use amray_mpi::traffic::Traffic;

/// Regions per rank: a kD-tree's splits are where the data put them, so one subtree per
/// rank cannot balance (two ranks would get the root's children); more regions balance
/// better and cost a partial image each to composite (bench/mpi.md).
pub const REGIONS_PER_RANK: usize = 2;

/// This rank's renderer over its regions.
pub struct Ranked {
    renderer: CpuRenderer,
    regions: Regions,
    /// Per rank, the regions it owns.
    owned: Vec<Vec<usize>>,
    /// Seconds to build the partition, split it and build this rank's renderer.
    pub setup_seconds: f64,
}

/// One composited frame as this rank saw it.
pub struct RankFrame {
    /// The whole image, on rank 0 only.
    pub image: Option<Image>,
    /// Seconds from every rank's start to the composited image: the slowest rank's
    /// partial image (with the classification of the bricks for new optics), then
    /// compositing.
    pub frame_seconds: f64,
    /// Seconds in the tile loop of this rank's partial image.
    pub render_seconds: f64,
    /// Samples this rank's rays took.
    pub samples: u64,
    /// Seconds compositing.
    pub composite_seconds: f64,
    /// What this rank sent and received.
    pub traffic: Traffic,
}

impl Ranked {
    /// Split `h` into one region per rank and build this rank's renderer of `field`.
    pub fn new(
        world: &'static World,
        h: &Hierarchy,
        field: &str,
        memory_budget: Option<MemoryBudget>,
    ) -> Result<Ranked> {
        let start = Instant::now();
        // The renderer builds the same partition again; the split needs it first.
        let partition = Partition::build(h);
        let costs = ray_costs(&partition);
        let (regions, owned) = Regions::assign(&partition, &costs, world.size(), REGIONS_PER_RANK)?;
        let share = Share {
            regions: regions.clone(),
            owned: owned[world.rank()].clone(),
            // Called by every rank in the same order (once per field sampled).
            range: Arc::new(move |local| Ok(world.global_range(local))),
        };
        let renderer = CpuRenderer::with_residency(
            h,
            field,
            Residency {
                memory_budget,
                share: Some(share),
            },
        )?;
        Ok(Ranked {
            renderer,
            regions,
            owned,
            setup_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// `tf` compiled for the global range.
    pub fn optics(&self, tf: &TransferFunction) -> Result<Optics> {
        Ok(self.renderer.optics(tf)?)
    }

    /// Render this rank's partial image and composite every rank's, front to back in
    /// the view's kD order.
    pub fn frame(
        &self,
        world: &World,
        camera: &Camera,
        size: [u32; 2],
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<RankFrame> {
        // Every rank starts together and composites together, so that the times say
        // what a frame, the tile loops and compositing cost.
        world.barrier();
        let frame_start = Instant::now();
        let (partials, stats) =
            self.renderer
                .render_partials(camera, size[0], size[1], optics, opts, &|_, _| {})?;
        world.barrier();
        let start = Instant::now();
        let frame = camera.frame(size[0], size[1])?;
        let order = self.regions.order(self.renderer.partition(), &frame);
        let c = direct_send(world, partials, &self.owned, &order)?;
        Ok(RankFrame {
            image: c.image,
            frame_seconds: frame_start.elapsed().as_secs_f64(),
            // The tile loop's time, as `amray render` reports it in one process.
            render_seconds: stats.seconds,
            samples: stats.samples,
            composite_seconds: start.elapsed().as_secs_f64(),
            traffic: c.traffic,
        })
    }

    /// What rank 0 prints of this rank's region: its blocks, its cost (samples), the
    /// milliseconds it took to set up (partition, split, bricks of its share), and the
    /// bytes of field data and bricks it held at most and read.
    pub fn region_figures(&self, rank: usize) -> [u64; 5] {
        let held = self.renderer.residency_stats().unwrap_or_default();
        let mine = &self.owned[rank];
        [
            mine.iter()
                .map(|&r| self.regions.blocks(r).len() as u64)
                .sum(),
            mine.iter().map(|&r| self.regions.cost(r)).sum(),
            (self.setup_seconds * 1e3) as u64,
            held.peak_resident,
            held.bytes_read,
        ]
    }
}

impl RankFrame {
    /// What rank 0 prints for this rank: microseconds for the frame, rendering and
    /// compositing, bytes sent and received, peak resident bytes, and samples.
    pub fn figures(&self) -> [u64; 7] {
        [
            (self.frame_seconds * 1e6) as u64,
            (self.render_seconds * 1e6) as u64,
            (self.composite_seconds * 1e6) as u64,
            self.traffic.sent,
            self.traffic.received,
            peak_rss_bytes().unwrap_or(0),
            self.samples,
        ]
    }
}
