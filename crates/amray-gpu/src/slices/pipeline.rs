//! The slice renderer's raster pipelines (`shaders/slices.wgsl` after `common.wgsl`):
//! the scene's group of the ray caster (group 0, the same bind group) and the slices'
//! own (group 1: the blocks' boxes and the scale), one pipeline per optics variant and
//! frame-buffer precision, compiled on first use, with the blending of §7.1 in the
//! target's format.

use amray::render::SlicePrecision;

use super::geometry::Vertex;
use crate::context::checked;
use crate::shader::{Specialisation, Variant};
use crate::{Error, Result};

/// The group of the slices' own bindings.
pub(crate) const SLICE_GROUP: u32 = 1;
pub(crate) const BOXES_BINDING: u32 = 0;
pub(crate) const SLICE_PARAMS_BINDING: u32 = 1;

/// The target format of a precision.
pub(crate) fn format(p: SlicePrecision) -> wgpu::TextureFormat {
    match p {
        SlicePrecision::F32 => wgpu::TextureFormat::Rgba32Float,
        SlicePrecision::F16 => wgpu::TextureFormat::Rgba16Float,
        SlicePrecision::U8 => wgpu::TextureFormat::Rgba8Unorm,
    }
}

/// Targets a frame of these optics blends into: one (grey opacity: C in RGB, T in
/// alpha) or three (the physical model: per channel C and T).
pub(crate) fn target_count(variant: Variant) -> usize {
    if variant.optics == 2 { 3 } else { 1 }
}

/// `C ← src + (1 − src.α) C`, `T ← (1 − src.α) T`.
const BLEND: wgpu::BlendState = wgpu::BlendState {
    color: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
    alpha: wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::Zero,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    },
};

/// The compiled module, the layouts, and the pipelines so far.
pub(crate) struct SlicePipelines {
    module: wgpu::ShaderModule,
    pub slice_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    compiled: Vec<((Variant, SlicePrecision), wgpu::RenderPipeline)>,
}

impl SlicePipelines {
    /// Compile the slice shader with the ray caster's constants `spec` over its scene
    /// layout.
    pub fn new(
        device: &wgpu::Device,
        spec: &Specialisation,
        scene_layout: &wgpu::BindGroupLayout,
    ) -> Result<SlicePipelines> {
        let module = checked(device, "slice shader compilation", || {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("amray slices"),
                source: wgpu::ShaderSource::Wgsl(spec.slices_source().into()),
            })
        })?;
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let slice_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("amray slices"),
            entries: &[
                entry(
                    BOXES_BINDING,
                    wgpu::BufferBindingType::Storage { read_only: true },
                ),
                entry(SLICE_PARAMS_BINDING, wgpu::BufferBindingType::Uniform),
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("amray slices"),
            bind_group_layouts: &[Some(scene_layout), Some(&slice_layout)],
            immediate_size: 0,
        });
        Ok(SlicePipelines {
            module,
            slice_layout,
            layout,
            compiled: Vec::new(),
        })
    }

    /// The pipeline of `variant` into targets of `precision`, compiled the first time.
    /// f32 targets need the device's `FLOAT32_BLENDABLE`.
    pub fn get(
        &mut self,
        device: &wgpu::Device,
        adapter: &str,
        variant: Variant,
        precision: SlicePrecision,
    ) -> Result<&wgpu::RenderPipeline> {
        let key = (variant, precision);
        if let Some(i) = self.compiled.iter().position(|(k, _)| *k == key) {
            return Ok(&self.compiled[i].1);
        }
        check_precision(device, adapter, precision)?;
        let n = target_count(variant);
        let targets = vec![
            Some(wgpu::ColorTargetState {
                format: format(precision),
                blend: Some(BLEND),
                write_mask: wgpu::ColorWrites::ALL,
            });
            n
        ];
        let constants = [
            ("OPTICS", variant.optics as f64),
            ("NEAREST", variant.nearest as u32 as f64),
        ];
        let options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        let attributes = wgpu::vertex_attr_array![0 => Float32x2, 1 => Uint32x2];
        let p = checked(device, "slice pipeline compilation", || {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("amray slices"),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module: &self.module,
                    entry_point: Some("vs"),
                    compilation_options: options.clone(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &self.module,
                    entry_point: Some(if n == 3 { "fs_physical" } else { "fs_grey" }),
                    compilation_options: options.clone(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        })?;
        self.compiled.push((key, p));
        Ok(&self.compiled[self.compiled.len() - 1].1)
    }
}

/// A typed error when the device cannot blend into targets of `precision`.
pub(crate) fn check_precision(
    device: &wgpu::Device,
    adapter: &str,
    precision: SlicePrecision,
) -> Result<()> {
    if precision == SlicePrecision::F32
        && !device
            .features()
            .contains(wgpu::Features::FLOAT32_BLENDABLE)
    {
        return Err(Error::MissingFeature {
            adapter: adapter.to_string(),
            feature: "FLOAT32_BLENDABLE",
            needed_for: "f32 slice frame buffers (Rgba32Float blending)",
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::BrickFormat;
    use crate::shader::Specialisation;
    use crate::storage::{Storage, TextureShape};

    /// The slice shader, as every renderer would specialise it, is valid WGSL.
    #[test]
    fn the_slice_shader_is_valid() {
        for (f64, storage) in [(true, Storage::Texture), (false, Storage::Buffer)] {
            let source = Specialisation {
                f64,
                stack: 8,
                workgroup: [8, 8],
                chunks: 2,
                format: BrickFormat::F16,
                storage,
                shape: TextureShape::new(&wgpu::Limits::default(), None),
            }
            .slices_source();
            let module = naga::front::wgsl::parse_str(&source).expect("the slice shader parses");
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .expect("the slice shader is valid");
        }
    }
}
