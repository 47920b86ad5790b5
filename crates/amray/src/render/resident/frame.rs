//! One frame drawn region by region: the regions in the view's order, each one's
//! visible bricks assembled from the store, and one pass of the CPU ray caster over the
//! pixels the region can cover, continuing every ray where the previous region left it.

use super::BrickStore;
use crate::brick::Bricks;
use crate::camera::Frame;
use crate::integrator::RayState;
use crate::optics::{Optics, ValueSpace};
use crate::partition::{Node, Partition};
use crate::render::cpu::{self, Volume};
use crate::render::regions::Regions;
use crate::render::{CpuRenderer, RenderOptions, RenderStats};
use crate::{Image, Result};

/// Render `frame` through `renderer`'s store: every region in view order, rays carried
/// from one to the next, into one image; or, with a share, each owned region from the
/// identity into its own partial image, returned with the region's index.
pub(in crate::render) fn render_regions(
    renderer: &CpuRenderer,
    store: &BrickStore,
    frame: &Frame,
    optics: &Optics,
    opts: &RenderOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Vec<(usize, Image)>, RenderStats)> {
    let start = std::time::Instant::now();
    let part = renderer.partition();
    let summary = renderer.volume(optics)?;
    let fields = renderer.sampled(optics);
    let (regions, drawn, apart): (&Regions, Vec<usize>, bool) = match store.share() {
        Some(s) => (&s.regions, s.owned.clone(), true),
        None => {
            let planned = store.regions(part, fields.len() as u64);
            (planned, planned.order(part, frame), false)
        }
    };
    let pruned = summary.pruned(opts);
    let leaf = leaf_nodes(part);
    let (w, h) = (frame.width(), frame.height());
    let fresh = || vec![RayState::default(); w as usize * h as usize];
    let mut states = fresh();
    let mut images = Vec::new();
    let mut stats = RenderStats::default();
    for (done, &r) in drawn.iter().enumerate() {
        progress(done as u64, drawn.len() as u64);
        if apart && done > 0 {
            images.push((
                drawn[done - 1],
                to_image(w, h, std::mem::replace(&mut states, fresh())),
            ));
        }
        let skipped = |n: u32| pruned.get(n as usize).copied().unwrap_or(false);
        let Some(rect) = regions
            .pixels(frame, r)
            .filter(|_| !skipped(regions.root(r)))
        else {
            continue;
        };
        let blocks: Vec<u32> = regions
            .blocks(r)
            .iter()
            .copied()
            .filter(|&b| !skipped(leaf[b as usize]))
            .collect();
        let sets = region_sets(renderer, store, &summary, &fields, &blocks)?;
        let volume = Volume::with_classification(
            part,
            &sets[0],
            sets.get(1),
            optics,
            summary.classes.clone(),
        )?;
        let mut skip = regions.outside(part, r);
        for (s, &p) in skip.iter_mut().zip(pruned) {
            *s |= p;
        }
        let pass = cpu::render_pass(&volume, frame, opts, &skip, rect, &mut states);
        stats.samples += pass.samples;
        stats.skipped += pass.skipped;
    }
    progress(drawn.len() as u64, drawn.len() as u64);
    let last = if apart {
        drawn.last().copied().unwrap_or(0)
    } else {
        0
    };
    images.push((last, to_image(w, h, states)));
    stats.seconds = start.elapsed().as_secs_f64();
    Ok((images, stats))
}

fn to_image(w: u32, h: u32, states: Vec<RayState>) -> Image {
    let (radiance, transmittance) = states
        .into_iter()
        .map(|s| (s.radiance, s.transmittance))
        .unzip();
    Image::from_parts(w, h, radiance, transmittance)
}

/// The brick sets of `fields` (primary, then secondary) with `blocks`' bricks loaded
/// over the summaries of the rest.
pub(in crate::render) fn region_sets(
    renderer: &CpuRenderer,
    store: &BrickStore,
    summary: &Volume,
    fields: &[(usize, ValueSpace)],
    blocks: &[u32],
) -> Result<Vec<Bricks>> {
    let mut sets = Vec::with_capacity(2);
    for (i, &key) in fields.iter().enumerate() {
        let bricks = store.bricks(renderer.hierarchy(), renderer.partition(), key, blocks)?;
        let base = if i == 0 {
            summary.bricks
        } else {
            summary.secondary.unwrap_or(summary.bricks)
        };
        sets.push(base.with_replaced(bricks));
    }
    Ok(sets)
}

/// Per block, the kD node of its leaf.
pub(in crate::render) fn leaf_nodes(part: &Partition) -> Vec<u32> {
    let mut leaf = vec![0; part.blocks().len()];
    for (i, n) in part.nodes().iter().enumerate() {
        if let Node::Leaf { block } = *n {
            leaf[block as usize] = i as u32;
        }
    }
    leaf
}
