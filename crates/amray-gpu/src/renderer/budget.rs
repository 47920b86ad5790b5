//! Frames under a device budget ([`GpuOptions::device_budget`](super::GpuOptions)):
//! the bricks live in a fixed pool (`crate::pool`), and a frame is drawn region by
//! region in the view's order (docs/design.md §10.1, as the CPU's out-of-core frames):
//! per region, the bricks of its visible blocks that are not resident are uploaded
//! (evicting the least recently used), their block records pointed at their new
//! places, and one pass of the ray caster covers the region's pixel rectangle with the
//! node flags skipping everything outside the region, continuing each ray where the
//! pixel buffer holds it. A ray meets the regions in that order and every block with
//! the interval the whole-tree traversal gives it, so the image is the unbudgeted one.
//!
//! The passes are submitted as `prepare` goes (each region's writes must land between
//! two dispatches), so `encode` has no ray casting left to record for such a frame.

use amray::brick::Bricks;
use amray::camera::Frame;
use amray::optics::Optics;
use amray::partition::Node;
use amray::render::{Regions, RenderOptions};

use super::GpuRenderer;
use super::resources::BrickSet;
use crate::array::{Element, GpuArray};
use crate::context::ErrorScopes;
use crate::layout::BRICK_BINDINGS;
use crate::pool::{BrickPool, split};
use crate::shader::{OUTPUT_GROUP, SCENE_GROUP};
use crate::storage::{Storage, TextureShape};
use crate::uniform::Params;
use crate::{Error, Result};

/// What one budgeted frame did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BudgetFrame {
    /// Regions the frame was cut into.
    pub regions: u64,
    /// Passes of the ray caster (regions with visible blocks in view, or one).
    pub passes: u64,
    /// Brick bytes uploaded during the frame.
    pub uploaded_bytes: u64,
    /// Bytes of the bricks the frame read (every visible block's, once): what a frame
    /// with nothing resident must upload at least.
    pub needed_bytes: u64,
    /// Bricks evicted during the frame.
    pub evictions: u64,
}

/// A renderer's device budget and its pool.
pub(super) struct Budget {
    /// Bytes of brick storage on the device, at most.
    pub bytes: u64,
    /// Per field count (1, 2): the words of each pool array.
    lens: [Vec<u64>; 2],
    /// Per block, the words of its brick.
    words: Vec<u64>,
    /// Per block, the kD node of its leaf.
    leaf: Vec<u32>,
    /// Per field count, the regions a frame is cut into (made on first use).
    regions: [Option<Regions>; 2],
    /// The brick sets the pool holds (their `BrickSet::key`s) and its book.
    pool: Option<(Vec<usize>, BrickPool)>,
    /// The last budgeted frame.
    pub last: BudgetFrame,
}

impl Budget {
    /// The pool for `budget` bytes of bricks of `words` words each, over bindings of at
    /// most `binding_words` words (up to [`BRICK_BINDINGS`] of them), checked to hold
    /// the largest brick.
    pub fn new(
        budget: u64,
        words: Vec<u64>,
        part: &amray::partition::Partition,
        storage: Storage,
        shape: TextureShape,
        binding_words: u64,
    ) -> Result<Budget> {
        let one = split(
            storage,
            shape,
            budget,
            binding_words,
            BRICK_BINDINGS as usize,
        );
        // The second field's arrays mirror the first's, in as many bindings.
        let two = split(storage, shape, budget / 2, binding_words, one.len());
        let largest = one.iter().copied().max().unwrap_or(0);
        if let Some((i, &w)) = words.iter().enumerate().max_by_key(|&(_, &w)| w)
            && w > largest
        {
            return Err(Error::DeviceBudget {
                budget,
                what: format!("block {i}'s brick"),
                need: w * 4,
            });
        }
        let mut leaf = vec![0; part.blocks().len()];
        for (i, n) in part.nodes().iter().enumerate() {
            if let Node::Leaf { block } = *n {
                leaf[block as usize] = i as u32;
            }
        }
        Ok(Budget {
            bytes: budget,
            lens: [one, two],
            words,
            leaf,
            regions: [None, None],
            pool: None,
            last: BudgetFrame::default(),
        })
    }

    /// The pool arrays' words for `fields` fields.
    pub fn lens(&self, fields: usize) -> &[u64] {
        &self.lens[fields - 1]
    }
}

/// One region's pass: its region, pixel rectangle and visible blocks.
struct Pass {
    region: usize,
    rect: [u32; 4],
    blocks: Vec<u32>,
}

impl GpuRenderer {
    /// The pool's brick sets for `optics` (primary, and second for two fields): kept if
    /// they hold the same fields, else the old ones freed and new empty ones made.
    pub(super) fn pool_sets(&mut self, optics: &Optics) -> Result<(usize, Option<usize>)> {
        let mut keys = vec![self.cpu.bricks(optics) as *const Bricks as usize];
        if matches!(optics, Optics::Physical(_)) {
            let Some(second) = self.cpu.secondary_bricks(optics) else {
                return Err(Error::Gpu {
                    during: "brick upload",
                    reason: "the transfer function's second field has no bricks".into(),
                });
            };
            keys.push(second as *const Bricks as usize);
        }
        let fields = keys.len();
        let second = (fields == 2).then_some(1);
        let Some(budget) = &mut self.budget else {
            return Err(Error::Gpu {
                during: "brick upload",
                reason: "no device budget".into(),
            });
        };
        if budget.pool.as_ref().is_some_and(|(k, _)| *k == keys) {
            return Ok((0, second));
        }
        // Free the old arrays before making new ones: the budget holds at every moment.
        budget.pool = None;
        self.scene = None;
        for set in self.sets.drain(..) {
            let bytes: u64 = set.chunks.iter().map(GpuArray::bytes).sum();
            self.uploads.gpu_bytes -= bytes;
            self.uploads.brick_gpu_bytes -= bytes;
        }
        let lens = budget.lens(fields).to_vec();
        let largest = lens.iter().copied().max().unwrap_or(0);
        if let Some((i, &w)) = budget.words.iter().enumerate().max_by_key(|&(_, &w)| w)
            && w > largest
        {
            return Err(Error::DeviceBudget {
                budget: budget.bytes,
                what: format!("block {i}'s bricks of two fields"),
                need: w * 4 * fields as u64,
            });
        }
        budget.pool = Some((keys.clone(), BrickPool::new(&lens, budget.words.len())));
        for (f, key) in keys.into_iter().enumerate() {
            let mut chunks = Vec::with_capacity(lens.len());
            for (i, &len) in lens.iter().enumerate() {
                let label = format!("brick pool {f} {i}");
                let device = &self.ctx.device;
                let chunk =
                    GpuArray::new(device, self.storage, self.shape, &label, Element::U32, len)?;
                self.uploads.gpu_bytes += chunk.bytes();
                self.uploads.brick_gpu_bytes += chunk.bytes();
                chunks.push(chunk);
            }
            self.sets.push(BrickSet::pooled(key, chunks));
        }
        self.uploads.peak_brick_gpu_bytes = self
            .uploads
            .peak_brick_gpu_bytes
            .max(self.uploads.brick_gpu_bytes);
        Ok((0, second))
    }

    /// Draw `frame` region by region into the renderer's own pixel buffer with
    /// `pipeline` (prepared by `prepare_scene`: words, pool sets, bind groups, uniforms
    /// of the whole frame in `params`); `groups` are the whole image's workgroups.
    pub(super) fn draw_regions(
        &mut self,
        frame: &Frame,
        optics: &Optics,
        opts: &RenderOptions,
        params: Params,
        pipeline: usize,
        groups: [u32; 2],
    ) -> Result<()> {
        let fields = self.sets.len();
        let (Some(budget), Some(tf)) = (&mut self.budget, &self.tf) else {
            return Err(Error::Gpu {
                during: "render",
                reason: "no device budget or transfer function words".into(),
            });
        };
        let part = self.cpu.partition();
        let slot = &mut budget.regions[fields - 1];
        let regions = match slot {
            Some(r) => r,
            None => {
                // Half the pool per region, so that the bricks of the region before stay
                // resident beside it (no eviction between neighbours).
                let max = budget.lens[fields - 1].iter().sum::<u64>() / 2;
                slot.insert(Regions::at_most(part, &budget.words, max))
            }
        };
        let nodes = part.nodes().len();
        let pruned: Vec<bool> = if opts.skip_empty {
            tf.words.words[..nodes].iter().map(|&f| f != 0).collect()
        } else {
            vec![false; nodes]
        };
        let passes: Vec<Pass> = regions
            .order(part, frame)
            .into_iter()
            .filter(|&r| !pruned[regions.root(r) as usize])
            .filter_map(|r| {
                let rect = regions.pixels(frame, r)?;
                let blocks: Vec<u32> = regions
                    .blocks(r)
                    .iter()
                    .copied()
                    .filter(|&b| !pruned[budget.leaf[b as usize] as usize])
                    .collect();
                (!blocks.is_empty()).then_some(Pass {
                    region: r,
                    rect: [rect.x0, rect.y0, rect.x1, rect.y1],
                    blocks,
                })
            })
            .collect();
        let mut stats = BudgetFrame {
            regions: regions.len() as u64,
            passes: passes.len().max(1) as u64,
            needed_bytes: passes
                .iter()
                .flat_map(|p| &p.blocks)
                .map(|&b| budget.words[b as usize] * 4 * fields as u64)
                .sum(),
            ..BudgetFrame::default()
        };
        let flags: Vec<Vec<u32>> = passes
            .iter()
            .map(|p| {
                let outside = regions.outside(part, p.region);
                outside
                    .iter()
                    .zip(&pruned)
                    .map(|(&o, &q)| (o || q) as u32)
                    .collect()
            })
            .collect();
        let evictions_before = budget.pool.as_ref().map_or(0, |(_, p)| p.evictions);
        let scopes = ErrorScopes::push(&self.ctx.device, "budgeted frame");
        let mut previous = None;
        if passes.is_empty() {
            // Nothing visible in view: one pass that starts every ray and skips the root.
            self.region_pass(params, pipeline, groups, &vec![1; nodes])?;
        }
        for (i, pass) in passes.iter().enumerate() {
            stats.uploaded_bytes += self.upload_region(optics, &pass.blocks, previous.take())?;
            // The first pass covers the whole image and starts every ray; the others
            // continue them over their region's rectangle.
            let [x0, y0, x1, y1] = pass.rect;
            let (p, g) = if i == 0 {
                (params, groups)
            } else {
                let g = [
                    (x1 - x0).div_ceil(self.wg[0]),
                    (y1 - y0).div_ceil(self.wg[1]),
                ];
                let p = Params {
                    origin_x: x0,
                    origin_y: y0,
                    end_x: x1,
                    end_y: y1,
                    resume: 1,
                    ..params
                };
                (p, g)
            };
            previous = Some(self.region_pass(p, pipeline, g, &flags[i])?);
        }
        scopes.pop()?;
        let budget = self.budget.as_mut().expect("checked above");
        let evictions = budget.pool.as_ref().map_or(0, |(_, p)| p.evictions);
        stats.evictions = evictions - evictions_before;
        budget.last = stats;
        self.uploads.bytes += stats.uploaded_bytes;
        // `params` now holds the last pass's: the next frame writes its own.
        self.last_params = None;
        Ok(())
    }

    /// Place `blocks`' bricks in the pool and upload those not resident (after waiting
    /// for `previous`, the last pass, whose bricks they may overwrite being done, so that
    /// the host's staging holds one region's bricks at a time); their bytes.
    fn upload_region(
        &mut self,
        optics: &Optics,
        blocks: &[u32],
        previous: Option<wgpu::SubmissionIndex>,
    ) -> Result<u64> {
        let budget = self.budget.as_mut().expect("a budgeted renderer");
        let Some((_, pool)) = &mut budget.pool else {
            return Err(Error::Gpu {
                during: "brick upload",
                reason: "no brick pool".into(),
            });
        };
        let Some(upload) = pool.place(blocks, &budget.words) else {
            let fields = self.sets.len() as u64;
            let need = blocks
                .iter()
                .map(|&b| budget.words[b as usize])
                .sum::<u64>();
            return Err(Error::DeviceBudget {
                budget: budget.bytes,
                what: format!("one region's {} bricks", blocks.len()),
                need: need * 4 * fields,
            });
        };
        let places: Vec<_> = upload
            .iter()
            .map(|&b| (b, pool.place_of(b).expect("just placed")))
            .collect();
        if upload.is_empty() {
            return Ok(0);
        }
        let start = std::time::Instant::now();
        // The host's bricks first (made on demand out of core), while the GPU runs the
        // pass before.
        let (primary, second) = self.cpu.region_bricks(optics, &upload)?;
        let made = start.elapsed();
        if let Some(index) = previous {
            self.ctx
                .device
                .poll(wgpu::PollType::Wait {
                    submission_index: Some(index),
                    timeout: None,
                })
                .map_err(|e| Error::Gpu {
                    during: "brick upload",
                    reason: e.to_string(),
                })?;
        }
        // Host time only: the wait for the pass before is the GPU's.
        let writes = std::time::Instant::now();
        let format = self.layout.format;
        let mut staged = Vec::new();
        let mut bytes = 0;
        for (set, bricks) in [Some(&primary), second.as_ref()].into_iter().enumerate() {
            let Some(bricks) = bricks else { continue };
            for &(b, place) in &places {
                let brick = bricks.get(b as usize);
                let samples: usize = brick.dims().iter().product();
                if brick.values.len() != samples {
                    return Err(Error::Gpu {
                        during: "brick upload",
                        reason: format!(
                            "the CPU renderer gave block {b}'s brick without its values"
                        ),
                    });
                }
                staged.clear();
                format.encode(&brick.values, &mut staged);
                self.sets[set].chunks[place.chunk as usize].write(
                    &self.ctx.queue,
                    place.offset,
                    bytemuck::cast_slice(&staged),
                );
                bytes += staged.len() as u64 * 4;
                self.uploads.bricks += 1;
            }
        }
        // The moved blocks' records, in one write from the first to the last.
        for &(b, place) in &places {
            self.layout.set_place(b, place);
        }
        let (lo, hi) = (upload.iter().min(), upload.iter().max());
        if let (Some(&lo), Some(&hi)) = (lo, hi) {
            let first = self.layout.record_element(lo);
            let end = self.layout.record_element(hi + 1);
            let words = &self.layout.words[first as usize * 4..end as usize * 4];
            self.words
                .write(&self.ctx.queue, first, bytemuck::cast_slice(words));
        }
        self.uploads.seconds += (made + writes.elapsed()).as_secs_f64();
        Ok(bytes)
    }

    /// Submit one pass: `params`, the node `flags`, and a dispatch of `groups`.
    fn region_pass(
        &mut self,
        params: Params,
        pipeline: usize,
        groups: [u32; 2],
        flags: &[u32],
    ) -> Result<wgpu::SubmissionIndex> {
        let (Some(tf), Some(scene), Some(out)) = (&self.tf, &self.scene, &self.output) else {
            return Err(Error::Gpu {
                during: "render",
                reason: "the frame is not prepared".into(),
            });
        };
        let q = &self.ctx.queue;
        q.write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        tf.flags.write(q, 0, bytemuck::cast_slice(flags));
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("amray region pass"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("raycast region"),
                timestamp_writes: None,
            });
            pass.set_pipeline(self.pipelines.at(pipeline));
            pass.set_bind_group(SCENE_GROUP, &scene.group, &[]);
            pass.set_bind_group(OUTPUT_GROUP, &out.own, &[]);
            pass.dispatch_workgroups(groups[0], groups[1], 1);
        }
        Ok(q.submit([enc.finish()]))
    }
}
