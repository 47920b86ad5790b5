//! What the renderer keeps across frames besides its pipelines: the bricks resident per
//! field and value space (uploaded lazily, never evicted), the per-transfer-function
//! words and table (recompiled only when the optics change), and the scene's bind group
//! over them (rebuilt only when one of its arrays is replaced).

use std::time::Instant;

use amray::brick::Bricks;
use amray::optics::Optics;
use amray::render::CpuRenderer;

use super::GpuRenderer;
use crate::array::{Element, GpuArray};
use crate::context::{ErrorScopes, checked};
use crate::layout::{BRICK_BINDINGS, TfWords};
use crate::shader::{
    FIRST_BRICK_BINDING, FRAME_BINDING, PARAMS_BINDING, PLANES_BINDING, TABLE_BINDING, TF_BINDING,
    WORDS_BINDING,
};
use crate::{Error, Result};

/// One field's bricks in one value space on the GPU.
pub(super) struct BrickSet {
    /// Which [`Bricks`](amray::brick::Bricks) of the CPU renderer these are: its address
    /// (the CPU renderer builds each field's bricks once and never moves them).
    key: usize,
    pub chunks: Vec<GpuArray>,
    resident: Vec<bool>,
    /// How many of `resident` are true (a frame with all resident checks nothing).
    resident_count: usize,
}

impl BrickSet {
    /// A set of pool arrays (`budget.rs`), whose residency the pool keeps.
    pub fn pooled(key: usize, chunks: Vec<GpuArray>) -> BrickSet {
        BrickSet {
            key,
            chunks,
            resident: Vec::new(),
            resident_count: 0,
        }
    }
}

/// The per-transfer-function words on the GPU, and what they were compiled from: a frame
/// with equal optics reuses them without recompiling (on data3, compiling takes ~2 ms of
/// host time, a large part of a frame at GPU speed).
pub(super) struct TfState {
    optics: Optics,
    pub words: TfWords,
    /// Node pruning and macrocell flags (a budgeted frame's passes write the node
    /// flags of each region).
    pub flags: GpuArray,
    table: GpuArray,
    /// Bumped whenever `flags` or `table` is a new array (the scene's bind group then
    /// binds the old one).
    pub generation: u64,
}

/// The scene's bind group and what it binds: the brick sets (primary, second) and the
/// transfer function's arrays by their generation.
pub(super) struct SceneGroup {
    key: (usize, Option<usize>, u64),
    pub group: wgpu::BindGroup,
}

impl GpuRenderer {
    /// The bricks `optics` samples first, or (`second`) those of its second field.
    fn field_bricks<'a>(cpu: &'a CpuRenderer, optics: &Optics, second: bool) -> Option<&'a Bricks> {
        if second {
            cpu.secondary_bricks(optics)
        } else {
            Some(cpu.bricks(optics))
        }
    }

    /// Upload the bricks `optics` samples first (or, `second`, those of its second
    /// field) that are not resident yet: those the transfer function's words mark as
    /// needed, or (`skip_empty` off) all; the index of their set.
    pub(super) fn make_resident(
        &mut self,
        optics: &Optics,
        second: bool,
        skip_empty: bool,
    ) -> Result<usize> {
        let Some(bricks) = Self::field_bricks(&self.cpu, optics, second) else {
            return Err(Error::Gpu {
                during: "brick upload",
                reason: "the transfer function's second field has no bricks".into(),
            });
        };
        if !bricks.same_layout(self.cpu.bricks(&Optics::Projection)) {
            return Err(Error::Gpu {
                during: "brick upload",
                reason: "the transfer function's fields are not laid out as the renderer's".into(),
            });
        }
        let key = bricks as *const Bricks as usize;
        let slot = match self.sets.iter().position(|s| s.key == key) {
            Some(i) => i,
            None => {
                let device = &self.ctx.device;
                let label = if second { "second" } else { "primary" };
                let mut chunks = Vec::with_capacity(self.layout.chunk_len.len());
                for (i, &len) in self.layout.chunk_len.iter().enumerate() {
                    let label = format!("bricks {label} {i}");
                    let chunk =
                        GpuArray::new(device, self.storage, self.shape, &label, Element::U32, len)?;
                    self.uploads.gpu_bytes += chunk.bytes();
                    self.uploads.brick_gpu_bytes += chunk.bytes();
                    chunks.push(chunk);
                }
                self.uploads.peak_brick_gpu_bytes = self.uploads.brick_gpu_bytes;
                self.sets.push(BrickSet {
                    key,
                    chunks,
                    resident: vec![false; self.layout.places.len()],
                    resident_count: 0,
                });
                self.sets.len() - 1
            }
        };
        let set = &mut self.sets[slot];
        if set.resident_count == set.resident.len() {
            return Ok(slot);
        }
        let needed = match &self.tf {
            Some(tf) if skip_empty => Some(&tf.words.needed),
            _ => None,
        };
        let missing: Vec<usize> = (0..set.resident.len())
            .filter(|&i| needed.is_none_or(|n| n[i]) && !set.resident[i])
            .collect();
        if missing.is_empty() {
            return Ok(slot);
        }
        // The arrays were allocated under their own scopes; these are for the writes (a
        // frame whose bricks are all resident pushes none).
        let scopes = ErrorScopes::push(&self.ctx.device, "brick upload");
        let start = Instant::now();
        // Runs of consecutive bricks in one binding go up in one write.
        let mut i = 0;
        let format = self.layout.format;
        let mut staged: Vec<u32> = Vec::new();
        while i < missing.len() {
            let first = missing[i];
            let chunk = self.layout.places[first].chunk;
            let mut j = i;
            staged.clear();
            loop {
                let b = missing[j];
                format.encode(&bricks.get(b).values, &mut staged);
                set.resident[b] = true;
                set.resident_count += 1;
                self.uploads.bricks += 1;
                let next = missing.get(j + 1).copied();
                match next {
                    Some(n) if n == b + 1 && self.layout.places[n].chunk == chunk => j += 1,
                    _ => break,
                }
            }
            set.chunks[chunk as usize].write(
                &self.ctx.queue,
                self.layout.places[first].offset,
                bytemuck::cast_slice(&staged),
            );
            self.uploads.bytes += staged.len() as u64 * 4;
            i = j + 1;
        }
        self.ctx.queue.submit([]);
        scopes.pop()?;
        self.wait("brick upload")?;
        self.uploads.seconds += start.elapsed().as_secs_f64();
        Ok(slot)
    }

    /// The per-transfer-function words of `optics`: compiled and uploaded unless the
    /// last frame's optics were equal; the flags and the table are replaced only when
    /// they are too small.
    pub(super) fn prepare_tf(&mut self, optics: &Optics) -> Result<&TfWords> {
        let old = match self.tf.take() {
            Some(t) if &t.optics == optics => return Ok(&self.tf.insert(t).words),
            old => old,
        };
        let words = TfWords::new(
            self.cpu.partition(),
            self.cpu.bricks(optics),
            optics,
            &self.layout,
        )?;
        let (flag_len, table_len) = (words.words.len() as u64, words.entries.len() as u64);
        let (old_flags, old_table, generation) = match old {
            Some(o) => {
                let replaced = o.flags.len() < flag_len || o.table.len() < table_len;
                (Some(o.flags), Some(o.table), o.generation + replaced as u64)
            }
            None => (None, None, 0),
        };
        let flags =
            self.reuse_or_new(old_flags, "transfer function flags", Element::U32, flag_len)?;
        flags.write(&self.ctx.queue, 0, bytemuck::cast_slice(&words.words));
        let table = self.reuse_or_new(old_table, "optics table", Element::F32x4, table_len)?;
        table.write(&self.ctx.queue, 0, bytemuck::cast_slice(&words.entries));
        let state = self.tf.insert(TfState {
            optics: optics.clone(),
            words,
            flags,
            table,
            generation,
        });
        Ok(&state.words)
    }

    /// The scene's bind group over brick sets `primary` and `second` and the transfer
    /// function's arrays: the last frame's if it binds the same, else a new one.
    pub(super) fn scene_group(&mut self, primary: usize, second: Option<usize>) -> Result<()> {
        let Some(tf) = &self.tf else {
            return Err(Error::Gpu {
                during: "binding the scene",
                reason: "no transfer function words".into(),
            });
        };
        let key = (primary, second, tf.generation);
        if self.scene.as_ref().is_some_and(|s| s.key == key) {
            return Ok(());
        }
        let mut entries = vec![
            (FRAME_BINDING, self.frame.as_entire_binding()),
            (PARAMS_BINDING, self.params.as_entire_binding()),
            (PLANES_BINDING, self.planes.as_entire_binding()),
            (WORDS_BINDING, self.words.binding()),
            (TF_BINDING, tf.flags.binding()),
            (TABLE_BINDING, tf.table.binding()),
        ];
        let sets = [Some(&self.sets[primary]), second.map(|i| &self.sets[i])];
        for (first, set) in [FIRST_BRICK_BINDING, FIRST_BRICK_BINDING + BRICK_BINDINGS]
            .into_iter()
            .zip(sets)
        {
            for i in 0..BRICK_BINDINGS {
                let chunk = set
                    .and_then(|s| s.chunks.get(i as usize))
                    .unwrap_or(&self.dummy);
                entries.push((first + i, chunk.binding()));
            }
        }
        let entries: Vec<_> = entries
            .into_iter()
            .map(|(binding, resource)| wgpu::BindGroupEntry { binding, resource })
            .collect();
        let device = &self.ctx.device;
        let group = checked(device, "binding the scene", || {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("amray scene"),
                layout: &self.pipelines.scene_layout,
                entries: &entries,
            })
        })?;
        self.scene = Some(SceneGroup { key, group });
        Ok(())
    }

    /// `old` if it has room for `len` elements, else a new array (the GPU memory count
    /// follows).
    fn reuse_or_new(
        &mut self,
        old: Option<GpuArray>,
        label: &str,
        element: Element,
        len: u64,
    ) -> Result<GpuArray> {
        match old {
            Some(old) if old.len() >= len => Ok(old),
            old => {
                if let Some(old) = old {
                    self.uploads.gpu_bytes -= old.bytes();
                }
                let device = &self.ctx.device;
                let new = GpuArray::new(device, self.storage, self.shape, label, element, len)?;
                self.uploads.gpu_bytes += new.bytes();
                Ok(new)
            }
        }
    }
}
