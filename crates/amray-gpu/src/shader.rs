//! The ray-casting shader's interface (`shaders/raycast.wgsl`): its source specialised
//! by text constants, its bind groups and bindings, and its pipelines, one per
//! combination of pipeline constants, compiled the first time a frame needs it. The
//! tests check the WGSL's bindings and shared constants against the host's (its
//! uniforms are checked in `uniform.rs`).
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

/// The scene's bind group: uniforms and read-only arrays, kept between frames.
pub(crate) const SCENE_GROUP: u32 = 0;
/// The output's bind group: pixels and workgroup statistics, one per target.
pub(crate) const OUTPUT_GROUP: u32 = 1;

/// Scene bindings that are always buffers.
pub(crate) const FRAME_BINDING: u32 = 0;
pub(crate) const PARAMS_BINDING: u32 = 1;
pub(crate) const PLANES_BINDING: u32 = 2;
/// Output bindings.
pub(crate) const PIXELS_BINDING: u32 = 0;
pub(crate) const STATS_BINDING: u32 = 1;

/// The read-only arrays' bindings: the kD-tree's words, the transfer function's flags,
/// the first brick binding (`data0`; the second field's follow the primary's) and the
/// optics table.
pub(crate) const WORDS_BINDING: u32 = 3;
pub(crate) const TF_BINDING: u32 = 4;
pub(crate) const FIRST_BRICK_BINDING: u32 = 5;
pub(crate) const TABLE_BINDING: u32 = FIRST_BRICK_BINDING + 2 * BRICK_BINDINGS;

/// What a buffer binding is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum BufferKind {
    Uniform,
    Read,
    Write,
}

/// The bindings that are buffers whatever the storage: group, binding, name, kind.
const BUFFERS: [(u32, u32, &str, BufferKind); 5] = [
    (SCENE_GROUP, FRAME_BINDING, "fr", BufferKind::Uniform),
    (SCENE_GROUP, PARAMS_BINDING, "params", BufferKind::Uniform),
    (SCENE_GROUP, PLANES_BINDING, "planes", BufferKind::Read),
    (OUTPUT_GROUP, PIXELS_BINDING, "out_px", BufferKind::Write),
    (OUTPUT_GROUP, STATS_BINDING, "wg_stats", BufferKind::Write),
];

/// The read-only arrays in the shader ([`crate::array::GpuArray`]s, all in the scene's
/// group): binding, name, element.
const ARRAYS: [(u32, &str, Element); 11] = [
    (WORDS_BINDING, "words", Element::U32x4),
    (TF_BINDING, "tf", Element::U32),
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
    let buffers = BUFFERS
        .iter()
        .filter(|b| b.3 != BufferKind::Uniform)
        .count() as u32;
    let arrays = ARRAYS.len() as u32;
    match storage {
        Storage::Buffer => (buffers + arrays, 0),
        Storage::Texture => (buffers, arrays),
    }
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
    /// The ray caster's WGSL source with these constants.
    pub fn source(&self) -> String {
        self.assemble(include_str!("../shaders/raycast.wgsl"))
    }

    /// The slice renderer's WGSL source (`crate::slices`) with these constants.
    pub fn slices_source(&self) -> String {
        self.assemble(include_str!("../shaders/slices.wgsl"))
    }

    /// `common.wgsl` followed by `body`, with these constants written in.
    fn assemble(&self, body: &str) -> String {
        let [wx, wy] = self.workgroup;
        let mut source = [include_str!("../shaders/common.wgsl"), body]
            .concat()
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
    /// A pass of a frame drawn region by region (under a device budget).
    pub region: bool,
}

/// The stages that read the scene's group: the ray caster's compute pass and the slice
/// renderer's fragments (`crate::slices`), which bind the same group.
pub(crate) const SCENE_STAGES: wgpu::ShaderStages =
    wgpu::ShaderStages::COMPUTE.union(wgpu::ShaderStages::FRAGMENT);

fn buffer_entry(
    binding: u32,
    kind: BufferKind,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    let ty = match kind {
        BufferKind::Uniform => wgpu::BufferBindingType::Uniform,
        BufferKind::Read => wgpu::BufferBindingType::Storage { read_only: true },
        BufferKind::Write => wgpu::BufferBindingType::Storage { read_only: false },
    };
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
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
        visibility: SCENE_STAGES,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2Array,
            multisampled: false,
        },
        count: None,
    }
}

/// The compiled shader module, its two bind group layouts, and its pipelines so far.
pub(crate) struct Pipelines {
    module: wgpu::ShaderModule,
    /// [`SCENE_GROUP`]'s layout.
    pub scene_layout: wgpu::BindGroupLayout,
    /// [`OUTPUT_GROUP`]'s layout.
    pub output_layout: wgpu::BindGroupLayout,
    layout: wgpu::PipelineLayout,
    compiled: Vec<(Variant, wgpu::ComputePipeline)>,
}

impl Pipelines {
    /// Compile `spec`'s source and lay out its bindings: [`BUFFERS`] (the frame's
    /// reals and `Params`, planes; pixels and stats in the output's group) and the
    /// read-only arrays ([`ARRAYS`]: words, tf, the brick bindings of both fields, the
    /// optics table).
    pub fn new(device: &wgpu::Device, spec: &Specialisation) -> Result<Pipelines> {
        let module = checked(device, "shader compilation", || {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("amray raycast"),
                source: wgpu::ShaderSource::Wgsl(spec.source().into()),
            })
        })?;
        let buffers = |group, stages| {
            BUFFERS
                .iter()
                .filter(move |b| b.0 == group)
                .map(move |&(_, binding, _, kind)| buffer_entry(binding, kind, stages))
        };
        let mut scene: Vec<_> = buffers(SCENE_GROUP, SCENE_STAGES).collect();
        scene.extend(ARRAYS.map(|(binding, _, element)| match spec.storage {
            Storage::Buffer => buffer_entry(binding, BufferKind::Read, SCENE_STAGES),
            Storage::Texture => texture_entry(binding, element.sample_type()),
        }));
        let output: Vec<_> = buffers(OUTPUT_GROUP, wgpu::ShaderStages::COMPUTE).collect();
        let layout = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let scene_layout = layout("amray scene", &scene);
        let output_layout = layout("amray output", &output);
        let mut groups = [None, None];
        groups[SCENE_GROUP as usize] = Some(&scene_layout);
        groups[OUTPUT_GROUP as usize] = Some(&output_layout);
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("amray raycast"),
            bind_group_layouts: &groups,
            immediate_size: 0,
        });
        Ok(Pipelines {
            module,
            scene_layout,
            output_layout,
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
                    ("REGION", variant.region as u32 as f64),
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
pub(crate) mod tests {
    use super::{ARRAYS, BUFFERS, BufferKind, SCENE_GROUP, Specialisation};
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

    /// The shader as a renderer with f64 (or f32) ray set-up, four brick bindings and
    /// its arrays in `storage` would compile it.
    pub(crate) fn specialised(f64: bool, storage: Storage) -> String {
        Specialisation {
            f64,
            stack: 8,
            workgroup: [8, 8],
            chunks: 4,
            format: BrickFormat::F32,
            storage,
            shape: TextureShape::new(&wgpu::Limits::default(), None),
        }
        .source()
    }

    /// The value of the shader's `u32` constant `name`.
    fn constant(module: &naga::Module, name: &str) -> u32 {
        let (_, c) = module
            .constants
            .iter()
            .find(|(_, c)| c.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("the shader declares {name}"));
        match module.global_expressions[c.init] {
            naga::Expression::Literal(naga::Literal::U32(v)) => v,
            ref e => panic!("{name} is {e:?}, not a u32 literal"),
        }
    }

    /// The constants the shader shares with the host are the host's.
    #[test]
    fn shader_constants_are_the_hosts() {
        let module = naga::front::wgsl::parse_str(&specialised(true, Storage::Buffer))
            .expect("the shader parses");
        assert_eq!(constant(&module, "MACRO_SHIFT"), amray::brick::MACRO_SHIFT);
        assert_eq!(constant(&module, "LEAF"), crate::layout::LEAF);
        assert_eq!(
            constant(&module, "BLOCK_WORDS") as usize,
            crate::layout::BLOCK_WORDS
        );
    }

    /// Every resource the shader declares is bound by the host at its group and binding,
    /// as the kind of resource the host binds there, and the host binds nothing else.
    #[test]
    fn shader_bindings_are_the_hosts() {
        for storage in [Storage::Buffer, Storage::Texture] {
            let module = naga::front::wgsl::parse_str(&specialised(true, storage))
                .expect("the shader parses");
            let mut shader: Vec<(u32, u32, String, String)> = module
                .global_variables
                .iter()
                .filter_map(|(_, g)| {
                    let b = g.binding.as_ref()?;
                    let space = match g.space {
                        naga::AddressSpace::Uniform => "uniform",
                        naga::AddressSpace::Storage { access } => {
                            if access.contains(naga::StorageAccess::STORE) {
                                "write"
                            } else {
                                "read"
                            }
                        }
                        naga::AddressSpace::Handle => "texture",
                        _ => "other",
                    };
                    Some((b.group, b.binding, g.name.clone()?, space.to_string()))
                })
                .collect();
            let mut host: Vec<(u32, u32, String, String)> = BUFFERS
                .iter()
                .map(|&(group, binding, name, kind)| {
                    let kind = match kind {
                        BufferKind::Uniform => "uniform",
                        BufferKind::Read => "read",
                        BufferKind::Write => "write",
                    };
                    (group, binding, name.to_string(), kind.to_string())
                })
                .collect();
            host.extend(ARRAYS.iter().map(|&(binding, name, _)| {
                let kind = match storage {
                    Storage::Buffer => "read",
                    Storage::Texture => "texture",
                };
                (SCENE_GROUP, binding, name.to_string(), kind.to_string())
            }));
            shader.sort();
            host.sort();
            assert_eq!(shader, host, "{storage:?}");
        }
    }
}
