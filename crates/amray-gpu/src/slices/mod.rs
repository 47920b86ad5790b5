//! [`SliceRenderer`]: the slice-based baseline (docs/design.md §7.1) on the GPU, a real
//! raster pipeline with hardware blending, over a [`GpuRenderer`]'s device, resident
//! bricks, optics tables and scene bind group (the ray caster's; both shaders share
//! `common.wgsl`).
//!
//! A frame: the ray caster's scene preparation (`GpuRenderer::prepare_scene`: uploads,
//! transfer-function words, uniforms), the slice polygons built on the host
//! (`geometry`), one render pass drawing them back to front into the precision's
//! targets (`pipeline`, `target`), and the read-back into an [`Image`] of radiance
//! (the buffer's colour divided by `scale`) and transmittance.
//!
//! Per-channel opacity without dual-source blending: each colour channel shares a target
//! with its transmittance, in alpha (one target for the grey optics, three for the
//! physical model; `shaders/slices.wgsl`). This needs no optional feature, and blends
//! in one pass; f32 targets need `FLOAT32_BLENDABLE` (lavapipe has it).

mod geometry;
mod pipeline;
mod target;

use std::time::Instant;

use amray::Image;
use amray::camera::Camera;
use amray::optics::Optics;
use amray::render::{BlendRounding, CpuRenderer, RenderOptions, RenderStats};

use crate::context::{ErrorScopes, checked};
use crate::{Error, GpuRenderer, Result};
use geometry::{SliceGeometry, Vertex};

/// Bytes of one slice vertex.
const VERTEX_BYTES: u64 = std::mem::size_of::<Vertex>() as u64;
/// The bytes of vertices a frame may build (see `max_vertices` for the peak).
const HOST_VERTEX_BYTES: u64 = 2 << 30;
use pipeline::{BOXES_BINDING, SLICE_PARAMS_BINDING, SlicePipelines, target_count};
use target::Targets;

/// The GPU slice renderer (see the module docs).
pub struct SliceRenderer {
    gpu: GpuRenderer,
    pipelines: SlicePipelines,
    /// The slices' bind group: the blocks' boxes and the scale.
    group: wgpu::BindGroup,
    slice_params: wgpu::Buffer,
    vertices: Option<wgpu::Buffer>,
    targets: Option<Targets>,
    /// Slices drawn in the last frame.
    slices: u64,
}

impl std::fmt::Debug for SliceRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SliceRenderer")
            .field("gpu", &self.gpu)
            .field("slices", &self.slices)
            .finish_non_exhaustive()
    }
}

impl SliceRenderer {
    /// Slices over `gpu`'s device and resources.
    pub fn new(gpu: GpuRenderer) -> Result<SliceRenderer> {
        let device = &gpu.context().device;
        let scopes = ErrorScopes::push(device, "slice renderer set-up");
        let pipelines = SlicePipelines::new(device, &gpu.specialisation(), gpu.scene_layout())?;
        let part = gpu.cpu().partition();
        let boxes: Vec<[i32; 4]> = part
            .blocks()
            .iter()
            .flat_map(|b| {
                let c = |v: [i64; 3]| {
                    let [x, y, z] = v.map(|x| x.clamp(i32::MIN as i64, i32::MAX as i64) as i32);
                    [x, y, z, 0]
                };
                [c(b.bx.lo), c(b.bx.hi)]
            })
            .collect();
        let buffer = |label, size: u64, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16),
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let box_bytes: &[u8] = bytemuck::cast_slice(&boxes);
        let boxes_buf = buffer(
            "amray slices boxes",
            box_bytes.len() as u64,
            wgpu::BufferUsages::STORAGE,
        );
        gpu.context().queue.write_buffer(&boxes_buf, 0, box_bytes);
        let slice_params = buffer("amray slices params", 16, wgpu::BufferUsages::UNIFORM);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("amray slices"),
            layout: &pipelines.slice_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: BOXES_BINDING,
                    resource: boxes_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: SLICE_PARAMS_BINDING,
                    resource: slice_params.as_entire_binding(),
                },
            ],
        });
        scopes.pop()?;
        Ok(SliceRenderer {
            gpu,
            pipelines,
            group,
            slice_params,
            vertices: None,
            targets: None,
            slices: 0,
        })
    }

    /// The most vertices a frame may draw: what one vertex buffer on this device holds,
    /// a draw call can count (u32), and at most 2 GiB of vertices (a frame's peak host
    /// memory is a few times that: the growing list, its bytes, and on a software
    /// adapter the buffer itself; 7.8 GB measured at the cap).
    fn max_vertices(&self) -> usize {
        let device = self.gpu.context().device.limits().max_buffer_size / VERTEX_BYTES;
        device
            .min(u32::MAX as u64)
            .min(HOST_VERTEX_BYTES / VERTEX_BYTES) as usize
    }

    /// The GPU renderer whose resources the slices use (its ray caster renders too).
    pub fn gpu(&self) -> &GpuRenderer {
        &self.gpu
    }

    /// The ray caster, mutably (to render with it between slice frames).
    pub fn gpu_mut(&mut self) -> &mut GpuRenderer {
        &mut self.gpu
    }

    /// How this device's blend unit rounds, as far as it is known (docs/design.md §7.1):
    /// llvmpipe's measured rounding on Mesa's software rasteriser, IEEE nearest-even
    /// elsewhere. The CPU slices reproduce this device's images with it.
    pub fn blend_rounding(&self) -> BlendRounding {
        if self.gpu.context().report.name.contains("llvmpipe") {
            BlendRounding::Llvmpipe
        } else {
            BlendRounding::NearestEven
        }
    }

    /// The CPU-side state.
    pub fn cpu(&self) -> &CpuRenderer {
        self.gpu.cpu()
    }

    /// Slices drawn in the last frame.
    pub fn slices(&self) -> u64 {
        self.slices
    }

    /// Render `optics` seen by `camera` with the slice-based baseline into a frame buffer
    /// of `opts.slice_precision` holding radiance × `scale`, as
    /// [`CpuRenderer::render_slices`] does on the CPU; the image is in the ray caster's
    /// units. `RenderStats::samples` is 0 (fragments are not counted).
    pub fn render(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        optics: &Optics,
        opts: &RenderOptions,
        scale: f32,
    ) -> Result<(Image, RenderStats)> {
        let start = Instant::now();
        if !(scale.is_finite() && scale > 0.0) {
            return Err(Error::Amray(amray::Error::InvalidSetting {
                setting: "exposure".into(),
                what: format!("the slices' scale must be positive and finite, got {scale}"),
            }));
        }
        let frame = camera.frame(width, height)?;
        let precision = opts.slice_precision;
        if let Some(budget) = self.gpu.device_budget() {
            return Err(Error::DeviceBudget {
                budget,
                what: "the slice renderer, which draws every block in one pass,".into(),
                need: self.gpu.brick_bytes(optics),
            });
        }
        let (variant, _) = self
            .gpu
            .prepare_scene(camera, width, height, optics, opts)?;
        let adapter = self.gpu.context().report.name.clone();
        let count = target_count(variant);
        let keep = self.targets.as_ref().is_some_and(|t| {
            (t.width, t.height, t.precision, t.views.len()) == (width, height, precision, count)
        });
        if !keep {
            self.targets = None;
            let device = &self.gpu.context().device;
            let t = checked(device, "slice targets", || {
                Targets::new(device, &adapter, width, height, precision, count)
            })??;
            self.targets = Some(t);
        }
        let geometry = {
            let visible = self.gpu.visible_blocks();
            let draw = |b: u32| !opts.skip_empty || visible.is_none_or(|v| v[b as usize]);
            SliceGeometry::build(
                self.gpu.cpu().partition(),
                &frame,
                opts.step,
                self.max_vertices(),
                draw,
            )
        };
        self.slices = geometry.slices;
        let ctx = self.gpu.context();
        let (device, queue) = (&ctx.device, &ctx.queue);
        let vertex_bytes: &[u8] = bytemuck::cast_slice(&geometry.vertices);
        let need = (vertex_bytes.len() as u64).max(16);
        if geometry.over_budget {
            return Err(Error::TooLarge {
                adapter,
                what: format!(
                    "more than {} slice vertices (the step {} is too fine for this view)",
                    self.max_vertices(),
                    opts.step
                ),
                need_bytes: (self.max_vertices() as u64 + 1) * VERTEX_BYTES,
                binding_bytes: device.limits().max_buffer_size,
                bindings: 1,
                available_bytes: self.max_vertices() as u64 * VERTEX_BYTES,
            });
        }
        if need > device.limits().max_buffer_size {
            return Err(Error::TooLarge {
                adapter,
                what: format!("{} slices' vertices", geometry.slices),
                need_bytes: need,
                binding_bytes: device.limits().max_buffer_size,
                bindings: 1,
                available_bytes: device.limits().max_buffer_size,
            });
        }
        if self.vertices.as_ref().is_none_or(|b| b.size() < need) {
            self.vertices = Some(checked(device, "slice vertices", || {
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("amray slices vertices"),
                    size: need
                        .next_power_of_two()
                        .min(device.limits().max_buffer_size),
                    usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                    mapped_at_creation: false,
                })
            })?);
        }
        let scopes = ErrorScopes::push(device, "slice render");
        let Some(vertices) = &self.vertices else {
            return Err(Error::Gpu {
                during: "slice render",
                reason: "no vertex buffer".into(),
            });
        };
        queue.write_buffer(vertices, 0, vertex_bytes);
        queue.write_buffer(
            &self.slice_params,
            0,
            bytemuck::cast_slice(&[scale, 0.0, 0.0, 0.0]),
        );
        let pipeline = self.pipelines.get(device, &adapter, variant, precision)?;
        let (Some(targets), Some(scene)) = (&self.targets, self.gpu.scene_bind_group()) else {
            return Err(Error::Gpu {
                during: "slice render",
                reason: "no targets or scene bind group".into(),
            });
        };
        let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("amray slices"),
        });
        {
            let attachments: Vec<_> = targets
                .views
                .iter()
                .map(|view| {
                    Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: wgpu::Operations {
                            // C = 0, T = 1.
                            load: wgpu::LoadOp::Clear(wgpu::Color {
                                r: 0.0,
                                g: 0.0,
                                b: 0.0,
                                a: 1.0,
                            }),
                            store: wgpu::StoreOp::Store,
                        },
                    })
                })
                .collect();
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("amray slices"),
                color_attachments: &attachments,
                ..Default::default()
            });
            let n = geometry.vertices.len() as u32;
            if n > 0 {
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, scene, &[]);
                pass.set_bind_group(pipeline::SLICE_GROUP, &self.group, &[]);
                pass.set_vertex_buffer(0, vertices.slice(..vertex_bytes.len() as u64));
                pass.draw(0..n, 0..1);
            }
        }
        targets.encode_copies(&mut enc);
        queue.submit([enc.finish()]);
        scopes.pop()?;
        let image = targets.read(device, scale)?;
        let stats = RenderStats {
            seconds: start.elapsed().as_secs_f64(),
            ..RenderStats::default()
        };
        Ok((image, stats))
    }
}

// The vertex layout's stride is the struct's.
const _: () = assert!(std::mem::size_of::<Vertex>() == 16);
