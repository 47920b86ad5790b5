//! The level-boundary mask (issue 15 §2): the pixels whose ray, between entering and
//! leaving the domain, visits visible blocks of more than one level, i.e. crosses a
//! level boundary somewhere the transfer function shows. That is where the paper says
//! slice-based rendering fails (slice edges and spacings change at level boundaries).

use rayon::prelude::*;

use crate::Result;
use crate::camera::Camera;
use crate::optics::Optics;
use crate::render::CpuRenderer;
use crate::render::cpu::ray_origin;

/// One flag per pixel, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Mask {
    width: u32,
    height: u32,
    pixels: Vec<bool>,
}

impl Mask {
    /// A mask from its flags (`width * height` of them); `None` if the count differs.
    pub fn from_pixels(width: u32, height: u32, pixels: Vec<bool>) -> Option<Mask> {
        (pixels.len() == width as usize * height as usize).then_some(Mask {
            width,
            height,
            pixels,
        })
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The flags, row-major.
    pub fn pixels(&self) -> &[bool] {
        &self.pixels
    }

    /// How many pixels are set.
    pub fn count(&self) -> u64 {
        self.pixels.iter().filter(|&&p| p).count() as u64
    }
}

/// The level-boundary mask of `renderer`'s hierarchy seen through `camera` at
/// `width` x `height` under `optics`: a pixel is set when consecutive visible blocks
/// along its ray (through the whole domain, no early termination) are of different
/// levels. A block is invisible when the optics make its brick's whole value range
/// invisible (`Optics::is_invisible`, the classification empty-space skipping uses);
/// invisible blocks are ignored, so a fine patch in empty space draws no boundary.
pub fn level_boundary_mask(
    renderer: &CpuRenderer,
    camera: &Camera,
    width: u32,
    height: u32,
    optics: &Optics,
) -> Result<Mask> {
    let frame = camera.frame(width, height)?;
    let partition = renderer.partition();
    let bricks = renderer.bricks(optics);
    let visible: Vec<bool> = bricks
        .all()
        .iter()
        .map(|b| !optics.is_invisible(b.min, b.max))
        .collect();
    let levels: Vec<u32> = partition.blocks().iter().map(|b| b.level).collect();
    let pixels = (0..width as usize * height as usize)
        .into_par_iter()
        .map(|i| {
            let (x, y) = ((i % width as usize) as f64, (i / width as usize) as f64);
            let (o, d) = frame.ray(x + 0.5, y + 0.5);
            let o = ray_origin(partition, &frame, o, d);
            let mut last = None;
            let mut crosses = false;
            partition.traverse(o, d, 0.0, f64::INFINITY, |b, _, _| {
                let b = b as usize;
                if visible[b] {
                    crosses = last.is_some_and(|l| l != levels[b]);
                    last = Some(levels[b]);
                }
                !crosses
            });
            crosses
        })
        .collect();
    Ok(Mask {
        width,
        height,
        pixels,
    })
}
