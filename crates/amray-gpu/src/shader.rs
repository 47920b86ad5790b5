//! The ray-casting shader's interface (`shaders/raycast.wgsl`): its source specialised
//! by text constants, its bindings, its `Params` uniform, and its pipelines, one per
//! combination of pipeline constants, compiled the first time a frame needs it.
//!
//! Specialisation is where the speed is: a field that fits one brick binding loads
//! without choosing its binding, and a frame's sample loop holds only the code of its
//! optics and reconstruction (on lavapipe each cut the kernel time by a third or more;
//! `bench/gpu-lavapipe.md`).

use crate::array::Element;
use crate::context::checked;
use crate::layout::BRICK_BINDINGS;
use crate::storage::{Storage, TextureShape};
use crate::{BrickFormat, Result};

/// The first brick binding (`data0`); the second field's follow the primary's.
pub(crate) const FIRST_BRICK_BINDING: u32 = 7;

/// The binding of the optics table.
pub(crate) const TABLE_BINDING: u32 = FIRST_BRICK_BINDING + 2 * BRICK_BINDINGS;

/// The read-only arrays in the shader ([`crate::array::GpuArray`]s): binding, name,
/// element.
const ARRAYS: [(u32, &str, Element); 11] = [
    (3, "words", Element::U32x4),
    (4, "tf", Element::U32),
    (FIRST_BRICK_BINDING, "data0", Element::U32),
    (FIRST_BRICK_BINDING + 1, "data1", Element::U32),
    (FIRST_BRICK_BINDING + 2, "data2", Element::U32),
    (FIRST_BRICK_BINDING + 3, "data3", Element::U32),
    (FIRST_BRICK_BINDING + 4, "temp0", Element::U32),
    (FIRST_BRICK_BINDING + 5, "temp1", Element::U32),
    (FIRST_BRICK_BINDING + 6, "temp2", Element::U32),
    (FIRST_BRICK_BINDING + 7, "temp3", Element::U32),
    (TABLE_BINDING, "tf_table", Element::F32x4),
];

/// Storage buffers and textures the shader binds: planes, pixels and stats are buffers;
/// the read-only arrays (words, tf, the eight brick bindings, the table) are what
/// `storage` says.
pub(crate) fn binding_counts(storage: Storage) -> (u32, u32) {
    let arrays = ARRAYS.len() as u32;
    match storage {
        Storage::Buffer => (3 + arrays, 0),
        Storage::Texture => (3, arrays),
    }
}

/// The shader's `Params` uniform (checked against the WGSL by the test below).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Params {
    pub width: u32,
    pub height: u32,
    pub perspective: u32,
    pub root: u32,
    pub block_base: u32,
    pub table_lo: f32,
    pub table_inv_span: f32,
    pub stop_below: f32,
    pub shift: f32,
    pub macro_base: u32,
    pub table_len: u32,
    pub emission_per_density: f32,
    pub extinction: [f32; 3],
    pub density_limit: f32,
    pub colour_lo: f32,
    pub colour_inv_step: f32,
    pub colour_last: f32,
}

/// What the host writes into the source: fixed for one renderer.
pub(crate) struct Specialisation {
    /// Ray set-up and traversal in f64 (else f32).
    pub f64: bool,
    /// Nodes on the tree's longest path: the traversal stack's size.
    pub stack: usize,
    /// Workgroup edges in pixels.
    pub workgroup: [u32; 2],
    /// Brick bindings the field uses (1 to [`BRICK_BINDINGS`]).
    pub chunks: usize,
    pub format: BrickFormat,
    /// Where the read-only arrays are read from, and the adapter's texture shape.
    pub storage: Storage,
    pub shape: TextureShape,
}

impl Specialisation {
    /// The WGSL source with these constants.
    pub fn source(&self) -> String {
        let [wx, wy] = self.workgroup;
        let mut source = include_str!("../shaders/raycast.wgsl")
            .replace(
                "alias real = f64;",
                if self.f64 {
                    "alias real = f64;"
                } else {
                    "alias real = f32;"
                },
            )
            .replace(
                "const STACK: u32 = 64u;",
                &format!("const STACK: u32 = {}u;", self.stack.max(1)),
            )
            .replace(
                "const WG_X: u32 = 8u;",
                &format!("const WG_X: u32 = {wx}u;"),
            )
            .replace(
                "const WG_Y: u32 = 8u;",
                &format!("const WG_Y: u32 = {wy}u;"),
            )
            .replace(
                "const CHUNKS: u32 = 4u;",
                &format!("const CHUNKS: u32 = {}u;", self.chunks),
            )
            .replace(
                "const F16: bool = false;",
                &format!("const F16: bool = {};", self.format == BrickFormat::F16),
            )
            .replace(
                "const TEX_ROW_SHIFT: u32 = 11u;",
                &format!("const TEX_ROW_SHIFT: u32 = {}u;", self.shape.row_shift),
            )
            .replace(
                "const TEX_LAYER_SHIFT: u32 = 19u;",
                &format!("const TEX_LAYER_SHIFT: u32 = {}u;", self.shape.layer_shift),
            );
        if self.storage == Storage::Texture {
            for (_, name, element) in ARRAYS {
                source = as_texture(&source, name, element);
            }
        }
        source
    }
}

/// `source` with the storage buffer `name` of `element`s declared as a linear texture of
/// them, and every `return name[i];` read through the shader's texture read.
fn as_texture(source: &str, name: &str, element: Element) -> String {
    let [wgsl, texture, read] = element.wgsl();
    source
        .replace(
            &format!("var<storage, read> {name}: array<{wgsl}>;"),
            &format!("var {name}: {texture};"),
        )
        .replace(
            &format!("return {name}[i];"),
            &format!("return {read}({name}, i);"),
        )
}

/// The shader's pipeline constants: what a frame's sample loop does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Variant {
    /// 0 projection, 1 colormap table, 2 the physical model.
    pub optics: u32,
    pub nearest: bool,
    pub skip: bool,
}

fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A linear texture (`storage.rs`), read with `textureLoad`.
fn texture_entry(binding: u32, sample_type: wgpu::TextureSampleType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2Array,
            multisampled: false,
        },
        count: None,
    }
}

fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// The compiled shader module, its binding layout, and its pipelines so far.
pub(crate) struct Pipelines {
    module: wgpu::ShaderModule,
    pub bind_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    compiled: Vec<(Variant, wgpu::ComputePipeline)>,
}

impl Pipelines {
    /// Compile `spec`'s source and lay out its bindings: two uniforms (frame reals,
    /// `Params`), planes (read), pixels and stats (written), and the read-only arrays
    /// ([`ARRAYS`]: words, tf, the brick bindings of both fields, the optics table).
    pub fn new(device: &wgpu::Device, spec: &Specialisation) -> Result<Pipelines> {
        let module = checked(device, "shader compilation", || {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("amray raycast"),
                source: wgpu::ShaderSource::Wgsl(spec.source().into()),
            })
        })?;
        let mut entries = vec![
            uniform_entry(0),
            uniform_entry(1),
            storage_entry(2, true),
            storage_entry(5, false),
            storage_entry(6, false),
        ];
        entries.extend(ARRAYS.map(|(binding, _, element)| match spec.storage {
            Storage::Buffer => storage_entry(binding, true),
            Storage::Texture => texture_entry(binding, element.sample_type()),
        }));
        let bind_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("amray raycast"),
            entries: &entries,
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("amray raycast"),
            bind_group_layouts: &[Some(&bind_layout)],
            immediate_size: 0,
        });
        Ok(Pipelines {
            module,
            bind_layout,
            layout,
            compiled: Vec::new(),
        })
    }

    /// Where the pipeline of `variant` is (for [`at`](Self::at)), compiled the first
    /// time it is asked for.
    pub fn compile(&mut self, device: &wgpu::Device, variant: Variant) -> Result<usize> {
        let i = match self.compiled.iter().position(|(v, _)| *v == variant) {
            Some(i) => i,
            None => {
                let constants = [
                    ("OPTICS", variant.optics as f64),
                    ("NEAREST", variant.nearest as u32 as f64),
                    ("SKIP", variant.skip as u32 as f64),
                ];
                let p = checked(device, "pipeline compilation", || {
                    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some("amray raycast"),
                        layout: Some(&self.layout),
                        module: &self.module,
                        entry_point: Some("main"),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &constants,
                            ..Default::default()
                        },
                        cache: None,
                    })
                })?;
                self.compiled.push((variant, p));
                self.compiled.len() - 1
            }
        };
        Ok(i)
    }

    /// The pipeline [`compile`](Self::compile) placed at `i`.
    pub fn at(&self, i: usize) -> &wgpu::ComputePipeline {
        &self.compiled[i].1
    }
}

#[cfg(test)]
mod tests {
    use super::{ARRAYS, Params, Specialisation};
    use crate::BrickFormat;
    use crate::storage::{Storage, TextureShape};

    /// Every text constant the host writes is found in the source (a renamed or
    /// reformatted line would silently keep its default), every buffer read of a binding
    /// that is a texture is rewritten, and the result is valid WGSL.
    #[test]
    fn specialisation_replaces_every_constant() {
        // Layers of 128 rows, not the default 256: the shift must be written.
        let shape = TextureShape::new(&wgpu::Limits::default(), Some(128));
        for storage in [Storage::Texture, Storage::Buffer] {
            let source = Specialisation {
                f64: false,
                stack: 7,
                workgroup: [16, 4],
                chunks: 2,
                format: BrickFormat::F16,
                storage,
                shape,
            }
            .source();
            let mut lines = vec![
                "alias real = f32;".to_string(),
                "const STACK: u32 = 7u;".into(),
                "const WG_X: u32 = 16u;".into(),
                "const WG_Y: u32 = 4u;".into(),
                "const CHUNKS: u32 = 2u;".into(),
                "const F16: bool = true;".into(),
                "const TEX_ROW_SHIFT: u32 = 11u;".into(),
                "const TEX_LAYER_SHIFT: u32 = 18u;".into(),
            ];
            let textures = storage == Storage::Texture;
            for (binding, name, element) in ARRAYS {
                let [wgsl, texture, read] = element.wgsl();
                // Declared once, at the binding the host binds it to, as the storage says.
                let ty = if textures {
                    format!("var {name}: {texture};")
                } else {
                    format!("var<storage, read> {name}: array<{wgsl}>;")
                };
                lines.push(format!("@group(0) @binding({binding}) {ty}"));
                let read = if textures {
                    format!("return {read}({name}, i);")
                } else {
                    format!("return {name}[i];")
                };
                assert!(source.contains(&read), "{read}");
                let old_read = format!("return {name}[i];");
                assert_eq!(source.contains(&old_read), !textures, "{old_read}");
            }
            for line in &lines {
                assert_eq!(source.matches(line.as_str()).count(), 1, "{line}");
            }
            let module = naga::front::wgsl::parse_str(&source).expect("the shader parses");
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .expect("the specialised shader is valid");
        }
    }
    /// With its arrays in textures, the shader binds no more than wgpu's downlevel limits
    /// guarantee on every adapter (storage buffers are the scarce binding: 4 there, 8 in
    /// WebGPU's defaults), and a texture row fits their smallest 2D texture.
    #[test]
    fn texture_storage_fits_every_adapter() {
        let low = wgpu::Limits::downlevel_defaults();
        let (buffers, textures) = super::binding_counts(Storage::Texture);
        assert!(
            buffers <= low.max_storage_buffers_per_shader_stage,
            "{buffers}"
        );
        assert!(
            textures <= low.max_sampled_textures_per_shader_stage,
            "{textures}"
        );
        assert!(crate::storage::ROW <= low.max_texture_dimension_2d);
    }

    use std::mem::{offset_of, size_of};

    /// The shader's `Params` has our fields, in our order, at our offsets (the WGSL
    /// spells the extinction array as three scalars).
    #[test]
    fn shader_params_match_the_host_struct() {
        let source = include_str!("../shaders/raycast.wgsl");
        let module = naga::front::wgsl::parse_str(source).expect("the shader parses");
        let (members, span) = module
            .types
            .iter()
            .find_map(|(_, t)| match (&t.name, &t.inner) {
                (Some(n), naga::TypeInner::Struct { members, span }) if n == "Params" => {
                    Some((members.clone(), *span))
                }
                _ => None,
            })
            .expect("the shader declares Params");
        let shader: Vec<(String, usize)> = members
            .iter()
            .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
            .collect();
        let ext = offset_of!(Params, extinction);
        let host = [
            ("width", offset_of!(Params, width)),
            ("height", offset_of!(Params, height)),
            ("perspective", offset_of!(Params, perspective)),
            ("root", offset_of!(Params, root)),
            ("block_base", offset_of!(Params, block_base)),
            ("table_lo", offset_of!(Params, table_lo)),
            ("table_inv_span", offset_of!(Params, table_inv_span)),
            ("stop_below", offset_of!(Params, stop_below)),
            ("shift", offset_of!(Params, shift)),
            ("macro_base", offset_of!(Params, macro_base)),
            ("table_len", offset_of!(Params, table_len)),
            (
                "emission_per_density",
                offset_of!(Params, emission_per_density),
            ),
            ("extinction_r", ext),
            ("extinction_g", ext + 4),
            ("extinction_b", ext + 8),
            ("density_limit", offset_of!(Params, density_limit)),
            ("colour_lo", offset_of!(Params, colour_lo)),
            ("colour_inv_step", offset_of!(Params, colour_inv_step)),
            ("colour_last", offset_of!(Params, colour_last)),
        ];
        let host: Vec<(String, usize)> = host.iter().map(|&(n, o)| (n.to_string(), o)).collect();
        assert_eq!(shader, host);
        assert_eq!(span as usize, size_of::<Params>());
    }
}
