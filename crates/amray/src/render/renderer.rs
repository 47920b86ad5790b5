//! A long-lived CPU renderer for one field of one hierarchy: the partition and bricks
//! are built once, while camera, transfer function and sampling may change every frame
//! without rebuilding them.

use std::sync::OnceLock;

use super::cpu::{self, Volume};
use super::{RenderOptions, RenderStats};
use crate::brick::Bricks;
use crate::camera::Camera;
use crate::optics::{Optics, TransferFunction, ValueSpace};
use crate::partition::Partition;
use crate::{Hierarchy, Image, Result};

/// Partition and bricks of one field, ready to render from any view.
#[derive(Debug)]
pub struct CpuRenderer {
    partition: Partition,
    bricks: Bricks,
    /// The bricks in log10, made the first time a log-scaled transfer function asks.
    log_bricks: OnceLock<Bricks>,
    domain_length: f64,
    /// Seconds spent building the kD-tree.
    pub partition_seconds: f64,
    /// Seconds spent reading the field and filling bricks.
    pub brick_seconds: f64,
}

impl CpuRenderer {
    /// Build the partition of `h` and the bricks of field `field`.
    pub fn new(h: &Hierarchy, field: &str) -> Result<CpuRenderer> {
        let index = h.field_index(field)?;
        let start = std::time::Instant::now();
        let partition = Partition::build(h);
        let partition_seconds = start.elapsed().as_secs_f64();
        let start = std::time::Instant::now();
        // One ghost layer serves both nearest (which never reads it) and trilinear.
        let bricks = Bricks::build(h, &partition, index, 1)?;
        let brick_seconds = start.elapsed().as_secs_f64();
        let domain_length = h.geometry().extent().into_iter().fold(0.0, f64::max);
        Ok(CpuRenderer {
            partition,
            bricks,
            log_bricks: OnceLock::new(),
            domain_length,
            partition_seconds,
            brick_seconds,
        })
    }

    /// The kD-tree.
    pub fn partition(&self) -> &Partition {
        &self.partition
    }

    /// The bricks of the field in the space `optics` samples in.
    pub fn bricks(&self, optics: &Optics) -> &Bricks {
        match optics.value_space() {
            ValueSpace::Linear => &self.bricks,
            ValueSpace::Log10 => self
                .log_bricks
                .get_or_init(|| self.bricks.mapped(ValueSpace::Log10)),
        }
    }

    /// Compile `tf` against this field's range and domain size.
    pub fn optics(&self, tf: &TransferFunction) -> Result<Optics> {
        Optics::compile(tf, self.bricks.data_range(), self.domain_length)
    }

    /// Render a `width` x `height` image.
    pub fn render(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<(Image, RenderStats)> {
        self.render_with_progress(camera, width, height, optics, opts, &|_, _| {})
    }

    /// Render, reporting `progress(done, total)` in tiles.
    pub fn render_with_progress(
        &self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) -> Result<(Image, RenderStats)> {
        let frame = camera.frame(width, height)?;
        let volume = Volume::new(&self.partition, self.bricks(optics), optics);
        Ok(cpu::render_with_progress(&volume, &frame, opts, progress))
    }
}
