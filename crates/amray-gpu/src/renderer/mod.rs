//! [`GpuRenderer`]: the CPU renderer's partition and bricks, mirrored on the GPU and
//! rendered by one compute dispatch per frame (`shaders/raycast.wgsl`).
//!
//! A frame is three steps, so that a window can drive the renderer with its own device,
//! encoder and texture, and a batch render can read the image back:
//! - [`prepare`](GpuRenderer::prepare) (`prepare.rs`): uploads what the frame needs
//!   that is not resident yet, writes the frame's uniforms, and makes sure of its
//!   pipeline, buffers and bind groups;
//! - [`encode`](GpuRenderer::encode) (`encode.rs`): records the frame into the
//!   caller's command encoder, writing a [`Target`]: the renderer's own buffer, a
//!   caller's storage buffer, or a caller's texture through the display pass (`tone`);
//! - [`read_back`](GpuRenderer::read_back) (`readback.rs`): the image and statistics,
//!   for batch renders. [`render`](GpuRenderer::render) is the three at once.
//!
//! What lives across frames is kept apart from what a frame does, as rerun's
//! re_renderer does: pipelines, resident bricks, the kD-tree, the transfer function's
//! words and the bind groups over them (`resources.rs`), and per size the output
//! buffers (`output.rs`); a frame in which only the camera moved writes the frame's
//! reals (one uniform) and records one dispatch.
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
//!
//! Under a device budget ([`GpuOptions::device_budget`], `budget.rs`) the bricks live in
//! a fixed pool instead, evicted least recently used, and `prepare` draws the frame
//! region by region (one pass per region, the rays continued in the pixel buffer), so
//! `encode` only copies or tone-maps it: the same image, bit for bit.

mod budget;
mod encode;
mod output;
mod prepare;
mod readback;
mod resources;

pub use budget::BudgetFrame;
pub use encode::Target;
pub(crate) use output::PIXEL_BYTES;
pub use prepare::PreparedFrame;

use amray::camera::Camera;
use amray::optics::{Optics, TransferFunction};
use amray::render::{CpuRenderer, RenderOptions, RenderStats};
use amray::{Hierarchy, Image};

use crate::array::{Element, GpuArray};
use crate::context::{ErrorScopes, GpuContext};
use crate::layout::{Layout, brick_words};
use crate::pool::layer_rows;
use crate::shader::{Pipelines, Specialisation, binding_counts};
use crate::storage::{Storage, TextureShape};
use crate::timer::KernelTimer;
use crate::tone::TonePass;
use crate::uniform::{Params, UNIFORM_BYTES, real_bytes};
use crate::{BrickFormat, Error, Result};
use budget::Budget;
use output::Output;
use resources::{BrickSet, SceneGroup, TfState};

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
    /// Bytes of brick storage the renderer may hold on the device (`None`: every brick
    /// the frames read, resident for good). Under a budget the bricks live in a pool of
    /// that size (split between the two fields of the physical model), and each frame
    /// is drawn region by region in the view's order, uploading the bricks each region
    /// reads that are not resident and evicting the least recently used: the same
    /// image, bit for bit, with more uploads. Needed when the CPU renderer is out of
    /// core (`amray::render::Residency::memory_budget`); a budget smaller than the
    /// largest brick is [`Error::DeviceBudget`].
    pub device_budget: Option<u64>,
}

/// What the renderer has moved to the GPU so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UploadStats {
    /// Bricks uploaded (each brick once per value space it is sampled in).
    pub bricks: u64,
    /// Brick bytes uploaded.
    pub bytes: u64,
    /// Seconds spent uploading bricks, waiting for the copies to finish included (under
    /// a device budget: the host's part only, making and staging the bricks).
    pub seconds: f64,
    /// Bytes of GPU buffers allocated by the renderer (bricks, tree, tables, images).
    pub gpu_bytes: u64,
    /// The part of `gpu_bytes` in brick buffers (halved by f16 bricks).
    pub brick_gpu_bytes: u64,
    /// The most bytes `brick_gpu_bytes` has been (under a device budget, at most the
    /// budget).
    pub peak_brick_gpu_bytes: u64,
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
    /// The scene's bind group, and what it binds.
    scene: Option<SceneGroup>,
    /// The device budget and its brick pool, if there is one.
    budget: Option<Budget>,
    /// The last `Params` written (a frame with equal ones writes none).
    last_params: Option<Params>,
    output: Option<Output>,
    /// The display pass, for frames encoded into a caller's texture.
    tone: TonePass,
    /// The serial number of the last prepared frame.
    serial: u64,
    /// The frame whose rays the renderer's own buffer holds, if any.
    encoded: Option<u64>,
    uploads: UploadStats,
    timer: Option<KernelTimer>,
    /// GPU time of the last frame's compute pass, where the adapter has timestamps.
    kernel_seconds: Option<f64>,
}

// A window keeps the renderer in state shared with its paint callbacks (egui's are
// `Send + Sync`).
const _: fn() = || {
    fn shareable<T: Send + Sync>() {}
    shareable::<GpuRenderer>();
};

impl std::fmt::Debug for GpuRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuRenderer")
            .field("adapter", &self.ctx.report.name)
            .field("f64", &self.f64)
            .field("uploads", &self.uploads)
            .finish_non_exhaustive()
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
        let summaries = cpu.bricks(&Optics::Projection);
        let words = brick_words(summaries, options.bricks);
        // A pool never takes more than the data need: twice the bricks of one field
        // (the physical model's two fields share the budget half and half), and a
        // largest brick of slack for the rounding to layers.
        let needed = 4 * (2 * words.iter().sum::<u64>() + words.iter().copied().max().unwrap_or(0));
        let device_budget = options.device_budget.map(|b| b.min(needed.max(1)));
        // A pool rounds down to whole layers: under a budget, layers small enough that
        // little is lost.
        let pool_rows = device_budget.map(|b| layer_rows(b, limits.max_texture_array_layers));
        let shape = TextureShape::new(&limits, options.max_texture_rows.or(pool_rows));
        let binding_bytes = match options.storage {
            Storage::Buffer => limits
                .max_storage_buffer_binding_size
                .min(limits.max_buffer_size),
            Storage::Texture => shape.capacity().saturating_mul(4),
        }
        .min(options.max_binding_bytes.unwrap_or(u64::MAX));
        if cpu.is_out_of_core() && options.device_budget.is_none() {
            return Err(Error::NeedsDeviceBudget {
                memory_budget: cpu.residency_stats().map_or(0, |s| s.budget),
            });
        }
        let budget = match device_budget {
            Some(bytes) => Some(Budget::new(
                bytes,
                words,
                cpu.partition(),
                options.storage,
                shape,
                (binding_bytes / 4).min(u32::MAX as u64),
            )?),
            None => None,
        };
        let layout = Layout::new(
            cpu.partition(),
            summaries,
            options.bricks,
            binding_bytes,
            &adapter,
            budget.as_ref().map(|b| b.lens(1)),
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

        let spec = Specialisation {
            f64,
            stack: layout.depth,
            workgroup: wg,
            chunks: layout.chunk_len.len(),
            format: layout.format,
            storage: options.storage,
            shape,
        };
        let pipelines = Pipelines::new(device, &spec)?;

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
        let frame = buffer("frame", UNIFORM_BYTES / 8 * real, uniform);
        let params = buffer("params", std::mem::size_of::<Params>() as u64, uniform);
        let planes = buffer("planes", layout.planes.len() as u64 * real, storage);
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
        let tone = TonePass::new(device);
        gpu_bytes += tone.gpu_bytes();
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
            scene: None,
            budget,
            last_params: None,
            output: None,
            tone,
            serial: 0,
            encoded: None,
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

    /// GPU time of the last read-back frame's compute pass (the ray casting alone: no
    /// host set-up, no read-back), from timestamp queries; `None` where the device has
    /// none. Frames encoded without a read-back are timed too, but not read.
    pub fn kernel_seconds(&self) -> Option<f64> {
        self.kernel_seconds
    }

    /// What has been uploaded so far, and the GPU memory allocated.
    pub fn uploads(&self) -> UploadStats {
        self.uploads
    }

    /// The device budget ([`GpuOptions::device_budget`]), in bytes.
    pub fn device_budget(&self) -> Option<u64> {
        self.budget.as_ref().map(|b| b.bytes)
    }

    /// Bytes of the bricks `optics` samples first, all of them, as the device stores them.
    pub(crate) fn brick_bytes(&self, optics: &Optics) -> u64 {
        brick_words(self.cpu.bricks(optics), self.layout.format)
            .iter()
            .sum::<u64>()
            * 4
    }

    /// What the last frame under a device budget did (regions, passes, uploads against
    /// the least it could upload, evictions); `None` without a budget.
    pub fn budget_frame(&self) -> Option<BudgetFrame> {
        self.budget.as_ref().map(|b| b.last)
    }

    /// The shader constants this renderer compiles its shaders with (the slice
    /// renderer's too, so that both read the scene's group alike).
    pub(crate) fn specialisation(&self) -> Specialisation {
        Specialisation {
            f64: self.f64,
            stack: self.layout.depth,
            workgroup: self.wg,
            chunks: self.layout.chunk_len.len(),
            format: self.layout.format,
            storage: self.storage,
            shape: self.shape,
        }
    }

    /// The scene's bind group layout.
    pub(crate) fn scene_layout(&self) -> &wgpu::BindGroupLayout {
        &self.pipelines.scene_layout
    }

    /// The scene's bind group of the last [`prepare_scene`](Self::prepare_scene).
    pub(crate) fn scene_bind_group(&self) -> Option<&wgpu::BindGroup> {
        self.scene.as_ref().map(|s| &s.group)
    }

    /// Per block, whether the last prepared transfer function can show it (its brick is
    /// then resident); `None` before the first frame.
    pub(crate) fn visible_blocks(&self) -> Option<&[bool]> {
        self.tf.as_ref().map(|t| t.words.needed.as_slice())
    }

    /// Compile `tf` against this field's range and domain size (as the CPU renderer).
    pub fn optics(&self, tf: &TransferFunction) -> Result<Optics> {
        Ok(self.cpu.optics(tf)?)
    }

    /// Wait for the GPU to finish what was submitted (a lost device is an error during
    /// `during`).
    fn wait(&self, during: &'static str) -> Result<()> {
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| Error::Gpu {
                during,
                reason: e.to_string(),
            })
    }

    /// Render a `width` x `height` image of the field through `optics` (compiled by
    /// [`optics`](Self::optics)), as [`CpuRenderer::render`] would: [`prepare`](Self::prepare),
    /// [`encode`](Self::encode) into the renderer's own buffer and
    /// [`read_back`](Self::read_back), in one submission.
    pub fn render(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
    ) -> Result<(Image, RenderStats)> {
        let frame = self.prepare(camera, width, height, optics, opts)?;
        let device = &self.ctx.device;
        let scopes = ErrorScopes::push(device, "render");
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("amray frame"),
        });
        self.encode(&frame, &mut enc, Target::ReadBack)?;
        self.encode_copies(&frame, &mut enc)?;
        self.ctx.queue.submit([enc.finish()]);
        scopes.pop()?;
        self.map_frame(&frame)
    }
}
