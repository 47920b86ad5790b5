//! [`GpuRenderer`]: the CPU renderer's partition and bricks, mirrored on the GPU and
//! rendered by one compute dispatch per frame (`shaders/raycast.wgsl`).
//!
//! Bricks are stored as f32 or as per-brick-quantised f16 ([`BrickFormat`], chosen in
//! [`GpuOptions`]; the format module derives the f16 error bound). They are uploaded
//! lazily (the paper's on-demand textures): a brick goes to the GPU
//! the first time a frame can read it — every brick whose value range is visible under
//! the transfer function, or every brick when empty-space skipping is off — and stays
//! there. The physical model samples two fields: its density bricks and its log10
//! temperature bricks (a second set, bound beside the first, laid out identically and
//! uploaded for the same blocks). Camera and transfer-function changes re-render
//! without re-uploading; only the small per-transfer-function words (table, pruned
//! subtrees, invisible macrocells) are rewritten, and only when they change.

use std::time::Instant;

use amray::brick::Bricks;
use amray::camera::Camera;
use amray::optics::{Optics, TransferFunction};
use amray::render::{CpuRenderer, Interpolation, RenderOptions, RenderStats};
use amray::{Centering, Hierarchy, Image};

use crate::array::{Element, GpuArray};
use crate::context::{ErrorScopes, GpuContext};
use crate::layout::{BRICK_BINDINGS, Layout, TfWords};
use crate::shader::{
    FIRST_BRICK_BINDING, Params, Pipelines, Specialisation, TABLE_BINDING, Variant, binding_counts,
};
use crate::storage::{Storage, TextureShape};
use crate::timer::KernelTimer;
use crate::{BrickFormat, Error, Result};

/// Bytes per pixel in the shader's output: radiance and transmittance, three f32 each.
const PIXEL_BYTES: u64 = 24;
/// Reals in the per-frame uniform (`FrameReals` in the shader).
const FRAME_REALS: usize = 160;

/// Choices made when the renderer is created.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct GpuOptions {
    /// Brick bindings of at most this many bytes (below the adapter's limit): to leave
    /// memory to others, or to exercise the split of a field over several bindings.
    pub max_binding_bytes: Option<u64>,
    /// Set up rays and traverse in f32 even where the adapter has f64, as on adapters
    /// without it (to measure that path).
    pub f32_setup: bool,
    /// How brick samples are stored: f32 (the default, exact) or f16 (half the memory,
    /// within the bound stated on [`BrickFormat`]).
    pub bricks: BrickFormat,
    /// Workgroup edges in pixels, x and y; `None`: 8 × 8. Images do not depend on it
    /// (every pixel is cast alone); speed does, differently per GPU.
    pub workgroup: Option<[u32; 2]>,
    /// Where the shader reads bricks, the kD-tree's words and the optics table from:
    /// linear textures (the default) or storage buffers. Images do not depend on it;
    /// speed does, per GPU.
    pub storage: Storage,
    /// Texture layers of at most this many rows (of 2048 texels; below the adapter's
    /// limit): to exercise fields that span several layers.
    pub max_texture_rows: Option<u32>,
}

/// What the renderer has moved to the GPU so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UploadStats {
    /// Bricks uploaded (each brick once per value space it is sampled in).
    pub bricks: u64,
    /// Brick bytes uploaded.
    pub bytes: u64,
    /// Seconds spent uploading bricks, waiting for the copies to finish included.
    pub seconds: f64,
    /// Bytes of GPU buffers allocated by the renderer (bricks, tree, tables, images).
    pub gpu_bytes: u64,
    /// The part of `gpu_bytes` in brick buffers (halved by f16 bricks).
    pub brick_gpu_bytes: u64,
}

/// One field's bricks in one value space on the GPU.
struct BrickSet {
    /// Which [`Bricks`](amray::brick::Bricks) of the CPU renderer these are: its address
    /// (the CPU renderer builds each field's bricks once and never moves them).
    key: usize,
    chunks: Vec<GpuArray>,
    resident: Vec<bool>,
}

/// The per-transfer-function words on the GPU, and what they were compiled from: a frame
/// with equal optics reuses them without recompiling (on data3, compiling takes ~2 ms of
/// host time, a large part of a frame at GPU speed).
struct TfState {
    optics: Optics,
    words: TfWords,
    /// Node pruning and macrocell flags.
    flags: GpuArray,
    table: GpuArray,
}

/// Per-size output buffers.
struct Output {
    width: u32,
    height: u32,
    pixels: wgpu::Buffer,
    stats: wgpu::Buffer,
    read_pixels: wgpu::Buffer,
    read_stats: wgpu::Buffer,
}

/// Partition and bricks of one field on the GPU, ready to render from any view.
pub struct GpuRenderer {
    cpu: CpuRenderer,
    ctx: GpuContext,
    layout: Layout,
    /// Workgroup edges in pixels.
    wg: [u32; 2],
    storage: Storage,
    /// How linear textures map indices to texels.
    shape: TextureShape,
    f64: bool,
    pipelines: Pipelines,
    frame: wgpu::Buffer,
    params: wgpu::Buffer,
    planes: wgpu::Buffer,
    words: GpuArray,
    /// A one-word chunk bound to brick bindings the dataset does not use.
    dummy: GpuArray,
    /// The last transfer function's words, and the optics they were compiled from.
    tf: Option<TfState>,
    /// Bricks uploaded so far, per field and value space (the renderer's field linear
    /// and log10, the physical model's density and log10 temperature).
    sets: Vec<BrickSet>,
    output: Option<Output>,
    uploads: UploadStats,
    timer: Option<KernelTimer>,
    /// GPU time of the last frame's compute pass, where the adapter has timestamps.
    kernel_seconds: Option<f64>,
}

impl std::fmt::Debug for GpuRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuRenderer")
            .field("adapter", &self.ctx.report.name)
            .field("f64", &self.f64)
            .field("uploads", &self.uploads)
            .finish_non_exhaustive()
    }
}

/// Reals as the shader's `real` type: f64 bytes or f32 bytes.
fn real_bytes(values: &[f64], f64: bool) -> Vec<u8> {
    if f64 {
        bytemuck::cast_slice(values).to_vec()
    } else {
        let v: Vec<f32> = values.iter().map(|&x| x as f32).collect();
        bytemuck::cast_slice(&v).to_vec()
    }
}

impl GpuRenderer {
    /// Build the partition and bricks of field `field` of `h` (as [`CpuRenderer::new`])
    /// and prepare them on the best available adapter.
    pub fn new(h: &Hierarchy, field: &str) -> Result<GpuRenderer> {
        GpuRenderer::with_context(GpuContext::new()?, CpuRenderer::new(h, field)?)
    }

    /// Use an existing device and CPU-side renderer state.
    pub fn with_context(ctx: GpuContext, cpu: CpuRenderer) -> Result<GpuRenderer> {
        GpuRenderer::with_options(ctx, cpu, GpuOptions::default())
    }

    /// [`with_context`](Self::with_context) with explicit [`GpuOptions`].
    pub fn with_options(
        ctx: GpuContext,
        cpu: CpuRenderer,
        options: GpuOptions,
    ) -> Result<GpuRenderer> {
        let limits = ctx.device.limits();
        let adapter = ctx.report.name.clone();
        let (buffers, textures) = binding_counts(options.storage);
        for (what, have, need) in [
            (
                "max_storage_buffers_per_shader_stage",
                limits.max_storage_buffers_per_shader_stage,
                buffers,
            ),
            (
                "max_sampled_textures_per_shader_stage",
                limits.max_sampled_textures_per_shader_stage,
                textures,
            ),
        ] {
            if have < need {
                return Err(Error::Limit {
                    adapter,
                    what,
                    have: have as u64,
                    need: need as u64,
                });
            }
        }
        let shape = TextureShape::new(&limits, options.max_texture_rows);
        let binding_bytes = match options.storage {
            Storage::Buffer => limits
                .max_storage_buffer_binding_size
                .min(limits.max_buffer_size),
            Storage::Texture => shape.capacity().saturating_mul(4),
        }
        .min(options.max_binding_bytes.unwrap_or(u64::MAX));
        let layout = Layout::new(
            cpu.partition(),
            cpu.bricks(&Optics::Projection),
            options.bricks,
            binding_bytes,
            &adapter,
        )?;
        let wg = options.workgroup.unwrap_or([8, 8]);
        let wg_limits = [
            limits.max_compute_workgroup_size_x,
            limits.max_compute_workgroup_size_y,
        ];
        let invocations = wg[0] as u64 * wg[1] as u64;
        if wg.contains(&0)
            || wg[0] > wg_limits[0]
            || wg[1] > wg_limits[1]
            || invocations > limits.max_compute_invocations_per_workgroup as u64
        {
            return Err(Error::Unsupported {
                what: "workgroup size (invocations; each edge at most the adapter's)",
                have: invocations,
                max: limits.max_compute_invocations_per_workgroup as u64,
            });
        }
        let f64 = ctx.device.features().contains(wgpu::Features::SHADER_F64) && !options.f32_setup;
        let device = &ctx.device;
        let scopes = ErrorScopes::push(device, "renderer set-up");

        let pipelines = Pipelines::new(
            device,
            &Specialisation {
                f64,
                stack: layout.depth,
                workgroup: wg,
                chunks: layout.chunk_len.len(),
                format: layout.format,
                storage: options.storage,
                shape,
            },
        )?;

        let mut gpu_bytes = 0u64;
        let mut buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            let size = size.max(16).next_multiple_of(16);
            gpu_bytes += size;
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let real = if f64 { 8 } else { 4 };
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        let storage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let frame = buffer("frame", (FRAME_REALS * real) as u64, uniform);
        let params = buffer("params", std::mem::size_of::<Params>() as u64, uniform);
        let planes = buffer("planes", (layout.planes.len() * real) as u64, storage);
        let array = |label, element, len| {
            GpuArray::new(device, options.storage, shape, label, element, len)
        };
        let words = array("words", Element::U32x4, layout.words.len() as u64 / 4)?;
        let dummy = array("dummy", Element::U32, 1)?;
        gpu_bytes += words.bytes() + dummy.bytes();
        ctx.queue
            .write_buffer(&planes, 0, &real_bytes(&layout.planes, f64));
        words.write(&ctx.queue, 0, bytemuck::cast_slice(&layout.words));
        let timer = KernelTimer::new(device, &ctx.queue);
        gpu_bytes += timer.as_ref().map_or(0, KernelTimer::gpu_bytes);
        scopes.pop()?;
        Ok(GpuRenderer {
            cpu,
            ctx,
            layout,
            wg,
            storage: options.storage,
            shape,
            f64,
            pipelines,
            frame,
            params,
            planes,
            words,
            dummy,
            tf: None,
            sets: Vec::new(),
            output: None,
            uploads: UploadStats {
                gpu_bytes,
                ..UploadStats::default()
            },
            timer,
            kernel_seconds: None,
        })
    }

    /// The CPU-side state: partition, bricks, and a CPU renderer over the same data
    /// (for comparisons and fallbacks).
    pub fn cpu(&self) -> &CpuRenderer {
        &self.cpu
    }

    /// The device and adapter.
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Storage bindings the field's bricks are split over (at most four).
    pub fn binding_count(&self) -> usize {
        self.layout.chunk_len.len()
    }

    /// How brick samples are stored.
    pub fn brick_format(&self) -> BrickFormat {
        self.layout.format
    }

    /// Where the shader reads its read-only arrays from.
    pub fn storage(&self) -> Storage {
        self.storage
    }

    /// True when ray setup and traversal run in f64 (the adapter has SHADER_F64).
    pub fn uses_f64(&self) -> bool {
        self.f64
    }

    /// GPU time of the last frame's compute pass (the ray casting alone: no host set-up,
    /// no read-back), from timestamp queries; `None` where the adapter has none.
    pub fn kernel_seconds(&self) -> Option<f64> {
        self.kernel_seconds
    }

    /// What has been uploaded so far, and the GPU memory allocated.
    pub fn uploads(&self) -> UploadStats {
        self.uploads
    }

    /// Compile `tf` against this field's range and domain size (as the CPU renderer).
    pub fn optics(&self, tf: &TransferFunction) -> Result<Optics> {
        Ok(self.cpu.optics(tf)?)
    }

    fn gpu_err(during: &'static str) -> impl Fn(String) -> Error {
        move |reason| Error::Gpu { during, reason }
    }

    /// The bricks `optics` samples first, or (`second`) those of its second field.
    fn field_bricks<'a>(cpu: &'a CpuRenderer, optics: &Optics, second: bool) -> Option<&'a Bricks> {
        if second {
            cpu.secondary_bricks(optics)
        } else {
            Some(cpu.bricks(optics))
        }
    }

    /// Upload the bricks `optics` samples first (or, `second`, those of its second
    /// field) that `needed` marks and that are not resident yet; the index of their set.
    fn make_resident(&mut self, optics: &Optics, second: bool, needed: &[bool]) -> Result<usize> {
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
                self.sets.push(BrickSet {
                    key,
                    chunks,
                    resident: vec![false; self.layout.places.len()],
                });
                self.sets.len() - 1
            }
        };
        let set = &mut self.sets[slot];
        let missing: Vec<usize> = (0..set.resident.len())
            .filter(|&i| needed[i] && !set.resident[i])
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
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Gpu {
                during: "brick upload",
                reason: e.to_string(),
            })?;
        self.uploads.seconds += start.elapsed().as_secs_f64();
        Ok(slot)
    }

    /// The per-transfer-function words of `optics`: compiled and uploaded unless the
    /// last frame's optics were equal; the flags and the table are replaced only when
    /// they are too small.
    fn prepare_tf(&mut self, optics: &Optics) -> Result<&TfWords> {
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
        let (old_flags, old_table) = match old {
            Some(o) => (Some(o.flags), Some(o.table)),
            None => (None, None),
        };
        let (flag_len, table_len) = (words.words.len() as u64, words.entries.len() as u64);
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
        });
        Ok(&state.words)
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

    /// Allocate the output buffers of a `width` x `height` frame now rather than in the
    /// first frame of that size (so that a benchmark times frames, not allocations).
    pub fn reserve_output(&mut self, width: u32, height: u32) -> Result<()> {
        self.ensure_output(width, height)
    }

    fn ensure_output(&mut self, width: u32, height: u32) -> Result<()> {
        if let Some(o) = &self.output {
            if o.width == width && o.height == height {
                return Ok(());
            }
            self.uploads.gpu_bytes -=
                o.pixels.size() + o.stats.size() + o.read_pixels.size() + o.read_stats.size();
        }
        let device = &self.ctx.device;
        let scopes = ErrorScopes::push(device, "allocating the image");
        let px = (width as u64 * height as u64 * PIXEL_BYTES).next_multiple_of(16);
        let groups = (width.div_ceil(self.wg[0]) as u64 * height.div_ceil(self.wg[1]) as u64 * 8)
            .next_multiple_of(16);
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let src = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let dst = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
        let o = Output {
            width,
            height,
            pixels: mk("pixels", px, src),
            stats: mk("workgroup stats", groups, src),
            read_pixels: mk("read pixels", px, dst),
            read_stats: mk("read stats", groups, dst),
        };
        scopes.pop()?;
        self.uploads.gpu_bytes += 2 * (px + groups);
        self.output = Some(o);
        Ok(())
    }

    /// Render a `width` x `height` image of the field through `optics` (compiled by
    /// [`optics`](Self::optics)), as [`CpuRenderer::render`] would.
    pub fn render(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<(Image, RenderStats)> {
        let start = Instant::now();
        let frame = camera.frame(width, height)?;
        let limits = self.ctx.device.limits();
        let max_groups = limits.max_compute_workgroups_per_dimension as u64;
        let groups = [width.div_ceil(self.wg[0]), height.div_ceil(self.wg[1])];
        for (edge, (what, pixels)) in [
            ("image width in pixels", width),
            ("image height in pixels", height),
        ]
        .into_iter()
        .enumerate()
        {
            if groups[edge] as u64 > max_groups {
                return Err(Error::Unsupported {
                    what,
                    have: pixels as u64,
                    max: max_groups * self.wg[edge] as u64,
                });
            }
        }
        let px_bytes = width as u64 * height as u64 * PIXEL_BYTES;
        if px_bytes
            > limits
                .max_storage_buffer_binding_size
                .min(limits.max_buffer_size)
        {
            return Err(Error::TooLarge {
                adapter: self.ctx.report.name.clone(),
                what: format!("a {width}x{height} image"),
                need_bytes: px_bytes,
                binding_bytes: limits.max_storage_buffer_binding_size,
                bindings: 1,
                available_bytes: limits.max_storage_buffer_binding_size,
            });
        }

        let tf = self.prepare_tf(optics)?;
        let needed = if opts.skip_empty {
            tf.needed.clone()
        } else {
            vec![true; self.layout.places.len()]
        };
        let primary = self.make_resident(optics, false, &needed)?;
        let second = match optics {
            Optics::Physical(_) => Some(self.make_resident(optics, true, &needed)?),
            _ => None,
        };
        self.ensure_output(width, height)?;

        // Per frame: camera reals and parameters.
        let mut reals = vec![0.0f64; FRAME_REALS];
        let (hw, hh) = frame.half_extent();
        reals[0..3].copy_from_slice(&frame.position());
        reals[4..7].copy_from_slice(&frame.right());
        reals[8..11].copy_from_slice(&frame.up());
        reals[12..15].copy_from_slice(&frame.forward());
        reals[16] = hw;
        reals[17] = hh;
        reals[18] = width as f64;
        reals[19] = height as f64;
        let part = self.cpu.partition();
        let (lo, hi) = part.domain_bounds();
        reals[20..23].copy_from_slice(&lo);
        reals[24..27].copy_from_slice(&hi);
        for (l, dx) in part.level_dx().iter().enumerate() {
            let at = 32 + 4 * l;
            reals[at..at + 3].copy_from_slice(dx);
            // Exactly the CPU's step expression.
            reals[at + 3] = opts.step * dx[0].min(dx[1]).min(dx[2]);
        }
        let centred = self.cpu.bricks(optics).centering() == Centering::Cell;
        let phys = match optics {
            Optics::Physical(p) => Some(p),
            _ => None,
        };
        let colour = phys.map_or((0.0, 0.0, 0.0), |p| p.colours().mapping());
        let variant = Variant {
            optics: match optics {
                Optics::Projection => 0,
                Optics::Table(_) => 1,
                Optics::Physical(_) => 2,
            },
            nearest: opts.interpolation == Interpolation::Nearest && centred,
            skip: opts.skip_empty,
        };
        let pipeline = self.pipelines.compile(&self.ctx.device, variant)?;

        let set = &self.sets[primary];
        let second = second.map(|i| &self.sets[i]);
        let (Some(out), Some(tf)) = (&self.output, &self.tf) else {
            return Err(Error::Gpu {
                during: "render",
                reason: "buffers missing".into(),
            });
        };
        let params = Params {
            width,
            height,
            perspective: frame.is_perspective() as u32,
            root: part.root(),
            block_base: self.layout.block_base,
            table_lo: tf.words.table_lo,
            table_inv_span: tf.words.table_inv_span,
            stop_below: (1.0 - opts.termination) as f32,
            shift: if centred { 0.5 } else { 0.0 },
            macro_base: tf.words.macro_base,
            table_len: tf.words.table_len,
            emission_per_density: phys.map_or(0.0, |p| p.emission_per_density()),
            extinction: phys.map_or([0.0; 3], |p| p.extinction_per_density()),
            density_limit: phys.map_or(0.0, |p| p.density_limit()),
            colour_lo: colour.0,
            colour_inv_step: colour.1,
            colour_last: colour.2,
        };
        let q = &self.ctx.queue;
        q.write_buffer(&self.frame, 0, &real_bytes(&reals, self.f64));
        q.write_buffer(&self.params, 0, bytemuck::bytes_of(&params));
        let mut entries = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: self.frame.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: self.params.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: self.planes.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: self.words.binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: tf.flags.binding(),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: out.pixels.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: out.stats.as_entire_binding(),
            },
        ];
        entries.push(wgpu::BindGroupEntry {
            binding: TABLE_BINDING,
            resource: tf.table.binding(),
        });
        let first = FIRST_BRICK_BINDING;
        for (first, set) in [(first, Some(set)), (first + BRICK_BINDINGS, second)] {
            for i in 0..BRICK_BINDINGS {
                let chunk = set
                    .and_then(|s| s.chunks.get(i as usize))
                    .unwrap_or(&self.dummy);
                entries.push(wgpu::BindGroupEntry {
                    binding: first + i,
                    resource: chunk.binding(),
                });
            }
        }
        let device = &self.ctx.device;
        let scopes = ErrorScopes::push(device, "render");
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("amray raycast"),
            layout: &self.pipelines.bind_layout,
            entries: &entries,
        });
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("amray frame"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("raycast"),
                timestamp_writes: self.timer.as_ref().map(KernelTimer::pass_writes),
            });
            pass.set_pipeline(self.pipelines.at(pipeline));
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(groups[0], groups[1], 1);
        }
        enc.copy_buffer_to_buffer(&out.pixels, 0, &out.read_pixels, 0, out.pixels.size());
        enc.copy_buffer_to_buffer(&out.stats, 0, &out.read_stats, 0, out.stats.size());
        if let Some(t) = &self.timer {
            t.resolve(&mut enc);
        }
        q.submit([enc.finish()]);
        scopes.pop()?;

        let (tx, rx) = std::sync::mpsc::channel();
        let mut reads = vec![&out.read_pixels, &out.read_stats];
        reads.extend(self.timer.as_ref().map(KernelTimer::read_buffer));
        for b in &reads {
            let tx = tx.clone();
            b.map_async(wgpu::MapMode::Read, .., move |r| {
                let _ = tx.send(r);
            });
        }
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Self::gpu_err("render")(e.to_string()))?;
        for _ in 0..reads.len() {
            rx.recv()
                .map_err(|e| Self::gpu_err("read back")(e.to_string()))?
                .map_err(|e| Self::gpu_err("read back")(e.to_string()))?;
        }
        let n = width as usize * height as usize;
        let (radiance, transmittance) = {
            let view = out
                .read_pixels
                .get_mapped_range(..)
                .map_err(|e| Self::gpu_err("read back")(e.to_string()))?;
            let px: &[[f32; 3]] = bytemuck::try_cast_slice(&view[..PIXEL_BYTES as usize * n])
                .map_err(|e| Self::gpu_err("read back")(e.to_string()))?;
            (px[..n].to_vec(), px[n..].to_vec())
        };
        let mut stats = RenderStats::default();
        {
            let view = out
                .read_stats
                .get_mapped_range(..)
                .map_err(|e| Self::gpu_err("read back")(e.to_string()))?;
            let s: &[u32] = bytemuck::cast_slice(&view);
            let groups = groups[0] as usize * groups[1] as usize;
            for g in s[..2 * groups].chunks_exact(2) {
                stats.samples += g[0] as u64;
                stats.skipped += g[1] as u64;
            }
        }
        out.read_pixels.unmap();
        out.read_stats.unmap();
        self.kernel_seconds = match &self.timer {
            Some(t) => t
                .seconds()
                .map_err(|e| Self::gpu_err("read back")(e.to_string()))?,
            None => None,
        };
        stats.seconds = start.elapsed().as_secs_f64();
        Ok((
            Image::from_parts(width, height, radiance, transmittance),
            stats,
        ))
    }
}
