//! The display pass ([`TonePass`]): the ray caster's radiance and transmittance
//! tone-mapped into a caller's storage texture as [`amray::image::ToneMap`] does on the
//! CPU (`shaders/tone_map.wgsl`), for a window that shows the frame without reading it
//! back.
//!
//! A second pass rather than the ray caster writing the texture: the ray caster keeps
//! one output (linear f32 radiance and transmittance, what read-back and the CPU
//! comparisons use) and one pipeline per optics variant, not one per texture format
//! too; a change of exposure or background re-runs only this pass (one read of 24
//! bytes and one store a pixel), not the rays; and the texture's format is the
//! caller's choice among those every adapter can store to.

use amray::image::ToneMap;

use crate::context::checked;
use crate::renderer::PIXEL_BYTES;
use crate::{Error, Result};

/// The formats the pass writes: those WebGPU lets every adapter store to, in the
/// texture's spelling and WGSL's.
const FORMATS: [(wgpu::TextureFormat, &str); 3] = [
    (wgpu::TextureFormat::Rgba8Unorm, "rgba8unorm"),
    (wgpu::TextureFormat::Rgba16Float, "rgba16float"),
    (wgpu::TextureFormat::Rgba32Float, "rgba32float"),
];

/// Workgroup edge of the pass (`@workgroup_size` in the WGSL).
const WG: u32 = 8;

/// The pass's uniform (`Tone` in the WGSL).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct ToneUniform {
    pub exposure: f32,
    pub background: [f32; 3],
    pub srgb: u32,
    pub width: u32,
    pub height: u32,
    pub pad0: u32,
}

const _: () = assert!(std::mem::size_of::<ToneUniform>() == 32);

/// What the last frame's pass was bound to, and the bind group.
struct Bound {
    pixels: wgpu::Buffer,
    texture: wgpu::Texture,
    group: wgpu::BindGroup,
}

/// The pass's pipelines (one per texture format, compiled on first use), its uniform,
/// and the last bind group (kept while the texture and the pixels stay the same).
pub(crate) struct TonePass {
    pipelines: Vec<(
        wgpu::TextureFormat,
        wgpu::BindGroupLayout,
        wgpu::ComputePipeline,
    )>,
    uniform: wgpu::Buffer,
    last: Option<ToneUniform>,
    bound: Option<Bound>,
}

/// Check that `texture` can take a `width` x `height` frame.
pub(crate) fn check_texture(texture: &wgpu::Texture, width: u32, height: u32) -> Result<()> {
    let what = || format!("the target texture ({:?})", texture.format());
    let broken = |rule: String| Err(Error::Target { what: what(), rule });
    if !FORMATS.iter().any(|f| f.0 == texture.format()) {
        return broken(format!(
            "the renderer writes {}",
            FORMATS.map(|f| format!("{:?}", f.0)).join(", ")
        ));
    }
    if !texture
        .usage()
        .contains(wgpu::TextureUsages::STORAGE_BINDING)
    {
        return broken("needs the STORAGE_BINDING usage".into());
    }
    let size = texture.size();
    if texture.dimension() != wgpu::TextureDimension::D2
        || texture.sample_count() != 1
        || size.depth_or_array_layers != 1
    {
        return broken("must be one 2D layer, not multisampled".into());
    }
    if (size.width, size.height) != (width, height) {
        return broken(format!(
            "is {}x{}, the frame {width}x{height}",
            size.width, size.height
        ));
    }
    Ok(())
}

/// The pass's WGSL for textures of the WGSL format `wgsl`.
fn source(wgsl: &str) -> String {
    include_str!("../shaders/tone_map.wgsl").replace(
        "texture_storage_2d<rgba8unorm, write>",
        &format!("texture_storage_2d<{wgsl}, write>"),
    )
}

impl TonePass {
    /// The pass's uniform; nothing compiled yet.
    pub fn new(device: &wgpu::Device) -> TonePass {
        TonePass {
            pipelines: Vec::new(),
            uniform: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("amray tone map"),
                size: std::mem::size_of::<ToneUniform>() as u64,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            last: None,
            bound: None,
        }
    }

    /// Bytes of GPU memory it holds.
    pub fn gpu_bytes(&self) -> u64 {
        self.uniform.size()
    }

    /// The pipeline (and its layout) for `format`, compiled the first time.
    fn pipeline(&mut self, device: &wgpu::Device, format: wgpu::TextureFormat) -> Result<usize> {
        if let Some(i) = self.pipelines.iter().position(|p| p.0 == format) {
            return Ok(i);
        }
        let wgsl = FORMATS
            .iter()
            .find(|f| f.0 == format)
            .map_or("rgba8unorm", |f| f.1);
        let source = source(wgsl);
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        };
        let buffer = |ty| wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let (layout, pipeline) = checked(device, "display pass compilation", || {
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("amray tone map"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("amray tone map"),
                entries: &[
                    entry(
                        0,
                        buffer(wgpu::BufferBindingType::Storage { read_only: true }),
                    ),
                    entry(1, buffer(wgpu::BufferBindingType::Uniform)),
                    entry(
                        2,
                        wgpu::BindingType::StorageTexture {
                            access: wgpu::StorageTextureAccess::WriteOnly,
                            format,
                            view_dimension: wgpu::TextureViewDimension::D2,
                        },
                    ),
                ],
            });
            let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some("amray tone map"),
                bind_group_layouts: &[Some(&layout)],
                immediate_size: 0,
            });
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some("amray tone map"),
                layout: Some(&pipeline_layout),
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            (layout, pipeline)
        })?;
        self.pipelines.push((format, layout, pipeline));
        Ok(self.pipelines.len() - 1)
    }

    /// Encode the pass: `pixels` (a `width` x `height` frame of the ray caster,
    /// written earlier in `enc`) through `tone` into `texture` (checked by
    /// [`check_texture`]). The uniform goes through the queue, so it takes effect at
    /// the next submission: one frame per submission.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        enc: &mut wgpu::CommandEncoder,
        pixels: &wgpu::Buffer,
        texture: &wgpu::Texture,
        tone: &ToneMap,
        [width, height]: [u32; 2],
    ) -> Result<()> {
        let i = self.pipeline(device, texture.format())?;
        let uniform = ToneUniform {
            exposure: tone.exposure,
            background: tone.background,
            srgb: tone.srgb as u32,
            width,
            height,
            pad0: 0,
        };
        if self.last != Some(uniform) {
            queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&uniform));
            self.last = Some(uniform);
        }
        let (_, layout, pipeline) = &self.pipelines[i];
        let bound = match self.bound.take() {
            Some(b) if &b.pixels == pixels && &b.texture == texture => b,
            _ => {
                let view = texture.create_view(&wgpu::TextureViewDescriptor {
                    label: Some("amray display"),
                    mip_level_count: Some(1),
                    ..Default::default()
                });
                let px_bytes = width as u64 * height as u64 * PIXEL_BYTES;
                let entries = [
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                            buffer: pixels,
                            offset: 0,
                            size: std::num::NonZeroU64::new(px_bytes),
                        }),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: self.uniform.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::TextureView(&view),
                    },
                ];
                let group = checked(device, "display pass binding", || {
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("amray tone map"),
                        layout,
                        entries: &entries,
                    })
                })?;
                Bound {
                    pixels: pixels.clone(),
                    texture: texture.clone(),
                    group,
                }
            }
        };
        let bound = self.bound.insert(bound);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("amray tone map"),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bound.group, &[]);
        pass.dispatch_workgroups(width.div_ceil(WG), height.div_ceil(WG), 1);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::mem::{offset_of, size_of};

    use super::{FORMATS, ToneUniform};
    use crate::uniform::tests::members;

    /// The WGSL's `Tone` is our uniform, and the shader is valid for every format.
    #[test]
    fn tone_uniform_matches_the_shader() {
        for (_, wgsl) in FORMATS {
            let source = super::source(wgsl);
            assert!(source.contains(&format!("texture_storage_2d<{wgsl}, write>")));
            let module = naga::front::wgsl::parse_str(&source).expect("the shader parses");
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .expect("valid");
            let (shader, span) = members(&module, "Tone");
            let bg = offset_of!(ToneUniform, background);
            let host: Vec<(String, usize)> = [
                ("exposure", offset_of!(ToneUniform, exposure)),
                ("background_r", bg),
                ("background_g", bg + 4),
                ("background_b", bg + 8),
                ("srgb", offset_of!(ToneUniform, srgb)),
                ("width", offset_of!(ToneUniform, width)),
                ("height", offset_of!(ToneUniform, height)),
                ("pad0", offset_of!(ToneUniform, pad0)),
            ]
            .iter()
            .map(|&(n, o)| (n.to_string(), o))
            .collect();
            assert_eq!(shader, host);
            assert_eq!(span, size_of::<ToneUniform>());
        }
    }
}
