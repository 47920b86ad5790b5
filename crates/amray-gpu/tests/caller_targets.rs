//! The renderer driven as a window drives it: on the caller's own device
//! (`GpuContext::from_device`), each frame prepared and encoded into the caller's
//! encoder, writing the caller's texture (tone-mapped) or storage buffer, which the
//! test reads back with its own code. The texture holds `amray::image::to_rgb8` of the
//! CPU image within [`RGB8_BOUND`]; the buffer holds the read-back path's image bit for
//! bit. Targets that do not fit, frames out of order and devices below the renderer's
//! limits are typed errors.
//!
//! Runs on whatever adapter exists (Mesa lavapipe in CI); without one the tests print a
//! note and pass, unless `AMRAY_REQUIRE_GPU=1`.

use amray::camera::{Camera, Lens};
use amray::image::{ToneMap, to_rgb8};
use amray::optics::{Optics, TransferFunction};
use amray::render::{CpuRenderer, RenderOptions, bench_view, block_costs};
use amray::synth::{Preset, SynthOptions};
use amray::{Hierarchy, Image};
use amray_gpu::{Error, GpuContext, GpuOptions, GpuRenderer, Target};

/// Largest difference, in units of the 8-bit encoding, between a channel of the
/// caller's texture and `to_rgb8` of the CPU image. Why 1: the GPU's radiance differs
/// from the CPU's by at most 1e-5 of the image maximum here (`gpu_matches_cpu.rs`), a
/// few hundredths of a unit even through the sRGB curve's steepest part (12.92 × 255 ×
/// 1e-5 = 0.03 at exposure 1/max); the shader's `pow` is not the CPU's `powf`, it may
/// fuse the exposure's multiply-add, and the texture's store rounds where the CPU calls
/// `round`, so a value within that of a rounding boundary goes to either side. Two
/// units would mean an arithmetic difference, not rounding.
const RGB8_BOUND: f32 = 1.0;

/// An odd size, so that workgroups overhang both edges.
const SIZE: [u32; 2] = [61, 45];

/// The caller's adapter, device and queue, opened as a window would: wgpu's default
/// limits and the renderer's optional features where the adapter has them. `None` (with
/// a note) when there is no adapter and none is required.
fn caller_device(limits: wgpu::Limits) -> Option<(wgpu::Adapter, wgpu::Device, wgpu::Queue)> {
    let instance =
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = match pollster::block_on(instance.request_adapter(&Default::default())) {
        Ok(a) => a,
        Err(e) => {
            if std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("AMRAY_REQUIRE_GPU=1 but no GPU is usable: {e}");
            }
            eprintln!("note: skipping GPU test, no adapter: {e}");
            return None;
        }
    };
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("caller"),
        required_features: adapter.features() & GpuContext::OPTIONAL_FEATURES,
        required_limits: limits,
        ..Default::default()
    }))
    .expect("a device with wgpu's default limits");
    Some((adapter, device, queue))
}

/// The overview, narrowed so that the domain's corners leave the frame (some pixels
/// see the volume, some only the background).
fn camera(h: &Hierarchy) -> Camera {
    let mut camera = Camera::overview(h.geometry(), 40.0);
    camera.lens = Lens::Perspective { fov_y: 30.0 };
    camera
}

/// What every test here starts from: the caller's device and queue, data1, a renderer
/// of its density on that device, a transfer function compiled, and the camera.
type Setup = (
    wgpu::Device,
    wgpu::Queue,
    Hierarchy,
    GpuRenderer,
    Optics,
    Camera,
);

/// The [`Setup`] of `tf` (with a device budget of a quarter of the bricks when
/// `budgeted`: frames drawn region by region), or `None` without an adapter (see
/// [`caller_device`]).
fn setup(tf: &TransferFunction, budgeted: bool) -> Option<Setup> {
    let (adapter, device, queue) = caller_device(wgpu::Limits::default())?;
    let ctx = GpuContext::from_device(device.clone(), queue.clone(), adapter.get_info()).unwrap();
    let h = Preset::Data1.generate(&SynthOptions::default()).unwrap();
    let cpu = CpuRenderer::new(&h, "density").unwrap();
    let bricks: u64 = block_costs(&h, cpu.partition()).iter().sum::<u64>() * 4;
    let options = GpuOptions {
        device_budget: budgeted.then_some(bricks / 4),
        ..GpuOptions::default()
    };
    let gpu = GpuRenderer::with_options(ctx, cpu, options).unwrap();
    let optics = gpu.optics(tf).unwrap();
    let camera = camera(&h);
    Some((device, queue, h, gpu, optics, camera))
}

/// A 2D texture of `format` the size of the frame (`wider` pixels wider), as a window
/// would make it.
fn texture(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
    wider: u32,
) -> wgpu::Texture {
    amray_gpu::frame_texture(
        device,
        "caller's texture",
        (SIZE[0] + wider, SIZE[1]),
        format,
        usage,
    )
}

/// Wait for `buffer` mapped for reading and return its bytes.
fn map(device: &wgpu::Device, buffer: &wgpu::Buffer) -> Vec<u8> {
    buffer.map_async(wgpu::MapMode::Read, .., |r| r.unwrap());
    device.poll(wgpu::PollType::wait_indefinitely()).unwrap();
    let bytes = buffer.get_mapped_range(..).unwrap().to_vec();
    buffer.unmap();
    bytes
}

/// The texture's texels as RGBA f32, each channel in units of the 8-bit encoding
/// (unorm bytes as they are, floats times 255), row-major from the top.
fn read_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    texture: &wgpu::Texture,
) -> Vec<[f32; 4]> {
    let texel = texture.format().block_copy_size(None).unwrap();
    let row = (SIZE[0] * texel).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test read-back"),
        size: (row * SIZE[1]) as u64,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = device.create_command_encoder(&Default::default());
    enc.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: None,
            },
        },
        texture.size(),
    );
    queue.submit([enc.finish()]);
    let bytes = map(device, &buffer);
    let mut texels = Vec::new();
    for y in 0..SIZE[1] {
        let line = &bytes[(y * row) as usize..][..(SIZE[0] * texel) as usize];
        for t in line.chunks_exact(texel as usize) {
            texels.push(match texture.format() {
                wgpu::TextureFormat::Rgba8Unorm => std::array::from_fn(|c| t[c] as f32),
                wgpu::TextureFormat::Rgba16Float => std::array::from_fn(|c| {
                    255.0 * half::f16::from_le_bytes([t[2 * c], t[2 * c + 1]]).to_f32()
                }),
                wgpu::TextureFormat::Rgba32Float => std::array::from_fn(|c| {
                    255.0 * f32::from_le_bytes(t[4 * c..4 * c + 4].try_into().unwrap())
                }),
                f => panic!("{f:?}"),
            });
        }
    }
    texels
}

/// Render one frame into the caller's `target` with the caller's encoder.
fn encode_frame(
    gpu: &mut GpuRenderer,
    camera: &Camera,
    optics: &amray::optics::Optics,
    target: Target<'_>,
) {
    let device = gpu.context().device.clone();
    let frame = gpu
        .prepare(camera, SIZE[0], SIZE[1], optics, &RenderOptions::default())
        .unwrap();
    let mut enc = device.create_command_encoder(&Default::default());
    gpu.encode(&frame, &mut enc, target).unwrap();
    gpu.context().queue.submit([enc.finish()]);
}

/// Into the caller's texture, in every format the renderer writes and through tone
/// maps with and without sRGB, exposure and background: `to_rgb8` of the CPU image
/// within [`RGB8_BOUND`], alpha opaque; and the comparison can tell tone maps apart.
#[test]
fn a_callers_texture_holds_the_cpu_image_tone_mapped() {
    let Some((device, queue, _, mut gpu, optics, camera)) =
        setup(&bench_view::colormap_tf(), false)
    else {
        return;
    };
    let (cpu, _) = gpu
        .cpu()
        .render(&camera, SIZE[0], SIZE[1], &optics, &Default::default())
        .unwrap();
    let exposure = ToneMap::auto_exposure(&cpu, 99.0);
    let tones = [
        ToneMap {
            exposure,
            background: [0.1, 0.3, 0.6],
            srgb: true,
        },
        ToneMap {
            exposure: 0.5 * exposure,
            background: [0.8, 0.2, 0.0],
            srgb: false,
        },
    ];
    let usage = wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_SRC;
    for format in [
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Rgba16Float,
        wgpu::TextureFormat::Rgba32Float,
    ] {
        let target = texture(&device, format, usage, 0);
        let mut got = Vec::new();
        for tone in tones {
            encode_frame(
                &mut gpu,
                &camera,
                &optics,
                Target::Texture {
                    texture: &target,
                    tone,
                },
            );
            let texels = read_texture(&device, &queue, &target);
            let want = to_rgb8(&cpu, &tone);
            let mut worst = 0.0f32;
            for (t, w) in texels.iter().zip(want.chunks_exact(3)) {
                for c in 0..3 {
                    worst = worst.max((t[c] - w[c] as f32).abs());
                }
                assert_eq!(t[3], 255.0, "{format:?}: alpha");
            }
            eprintln!("{format:?} srgb {}: worst difference {worst}", tone.srgb);
            assert!(worst <= RGB8_BOUND, "{format:?} {tone:?}: {worst}");
            // Not vacuous: the image has structure, and shows the background somewhere.
            let mut reds: Vec<u8> = want.chunks_exact(3).map(|p| p[0]).collect();
            reds.sort();
            reds.dedup();
            assert!(reds.len() > 20, "{format:?}: {} red levels", reds.len());
            got.push(texels);
        }
        // The two tone maps give different textures, far beyond the bound.
        let apart = got[0]
            .iter()
            .zip(&got[1])
            .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
            .fold(0.0f32, f32::max);
        assert!(
            apart > 20.0 * RGB8_BOUND,
            "{format:?}: tone maps alike ({apart})"
        );
    }
}

/// Into the caller's storage buffer: the radiance and transmittance planes of the image
/// `render` reads back, bit for bit, after a frame from another camera (so the buffer
/// holds this frame, not a leftover); under a device budget too (the frame is then
/// copied into the buffer, which needs `COPY_DST`: without it, a typed error).
#[test]
fn a_callers_buffer_holds_the_read_back_image() {
    for budgeted in [false, true] {
        callers_buffer_holds_the_read_back_image(budgeted);
    }
}

fn callers_buffer_holds_the_read_back_image(budgeted: bool) {
    let Some((device, queue, h, mut gpu, optics, camera)) =
        setup(&bench_view::colormap_tf(), budgeted)
    else {
        return;
    };
    let (want, _) = gpu
        .render(&camera, SIZE[0], SIZE[1], &optics, &Default::default())
        .unwrap();
    let bytes = SIZE[0] as u64 * SIZE[1] as u64 * 24;
    let target = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("caller's radiance"),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | copy_dst(budgeted),
        mapped_at_creation: false,
    });
    if budgeted {
        assert!(gpu.budget_frame().is_some_and(|f| f.passes > 1));
        let no_copy = device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let frame = gpu
            .prepare(&camera, SIZE[0], SIZE[1], &optics, &Default::default())
            .unwrap();
        let mut enc = device.create_command_encoder(&Default::default());
        let refused = gpu.encode(&frame, &mut enc, Target::Buffer(&no_copy));
        assert!(matches!(refused, Err(Error::Target { .. })), "{refused:?}");
    }
    let other = Camera::overview(h.geometry(), 40.0);
    encode_frame(&mut gpu, &other, &optics, Target::Buffer(&target));
    encode_frame(&mut gpu, &camera, &optics, Target::Buffer(&target));
    let read = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("test read-back"),
        size: bytes,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut enc = device.create_command_encoder(&Default::default());
    enc.copy_buffer_to_buffer(&target, 0, &read, 0, bytes);
    queue.submit([enc.finish()]);
    let px: Vec<[f32; 3]> = bytemuck::cast_slice(&map(&device, &read)).to_vec();
    let n = want.radiance().len();
    let got = Image::from_parts(SIZE[0], SIZE[1], px[..n].to_vec(), px[n..].to_vec());
    assert!(want.radiance().iter().flatten().any(|&v| v > 0.0));
    assert_eq!(got.radiance(), want.radiance());
    assert_eq!(got.transmittance(), want.transmittance());
}

/// `COPY_DST` when `budgeted` (the usage a budgeted frame's copy needs), else none.
fn copy_dst(budgeted: bool) -> wgpu::BufferUsages {
    if budgeted {
        wgpu::BufferUsages::COPY_DST
    } else {
        wgpu::BufferUsages::empty()
    }
}

/// What does not fit is a typed error naming the target, and nothing is encoded: a
/// texture of another size or without storage use, a buffer too small or without
/// storage use, a frame that is not the last prepared, a read-back of a frame written
/// to the caller's buffer; a device below the renderer's limits is refused.
#[test]
fn targets_that_do_not_fit_are_typed_errors() {
    let Some((device, queue, _, mut gpu, optics, camera)) =
        setup(&TransferFunction::Projection, false)
    else {
        return;
    };
    let opts = RenderOptions::default();
    let storage = wgpu::TextureUsages::STORAGE_BINDING;
    let unfit_textures = [
        texture(
            &device,
            wgpu::TextureFormat::Rgba8Unorm,
            wgpu::TextureUsages::TEXTURE_BINDING,
            0,
        ),
        texture(&device, wgpu::TextureFormat::R32Float, storage, 0),
        texture(&device, wgpu::TextureFormat::Rgba8Unorm, storage, 1),
    ];
    let buffer = |size, usage| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size,
            usage,
            mapped_at_creation: false,
        })
    };
    let bytes = SIZE[0] as u64 * SIZE[1] as u64 * 24;
    let unfit_buffers = [
        buffer(bytes - 4, wgpu::BufferUsages::STORAGE),
        buffer(bytes, wgpu::BufferUsages::COPY_DST),
    ];
    let frame = gpu
        .prepare(&camera, SIZE[0], SIZE[1], &optics, &opts)
        .unwrap();
    let mut enc = device.create_command_encoder(&Default::default());
    let tone = ToneMap::default();
    let mut targets: Vec<Target<'_>> = unfit_textures
        .iter()
        .map(|texture| Target::Texture { texture, tone })
        .collect();
    targets.extend(unfit_buffers.iter().map(Target::Buffer));
    for target in targets {
        match gpu.encode(&frame, &mut enc, target) {
            Err(Error::Target { what, rule }) => eprintln!("{what}: {rule}"),
            other => panic!("{target:?}: {other:?}"),
        }
    }
    let good = buffer(bytes, wgpu::BufferUsages::STORAGE);
    gpu.encode(&frame, &mut enc, Target::Buffer(&good)).unwrap();
    queue.submit([enc.finish()]);
    // The caller's buffer, not the renderer's, holds the frame.
    assert!(matches!(gpu.read_back(&frame), Err(Error::Target { .. })));
    // A frame prepared before the last one.
    let newer = gpu
        .prepare(&camera, SIZE[0], SIZE[1], &optics, &opts)
        .unwrap();
    let mut enc = device.create_command_encoder(&Default::default());
    let stale = gpu.encode(&frame, &mut enc, Target::ReadBack);
    assert!(matches!(stale, Err(Error::Target { .. })), "{stale:?}");
    gpu.encode(&newer, &mut enc, Target::ReadBack).unwrap();
    queue.submit([enc.finish()]);
    let (img, _) = gpu.read_back(&newer).unwrap();
    assert_eq!(img.width(), SIZE[0]);

    // A device with one bind group (the renderer needs two).
    let low = wgpu::Limits {
        max_bind_groups: 1,
        ..wgpu::Limits::downlevel_defaults()
    };
    let (adapter, device, queue) = caller_device(low).unwrap();
    match GpuContext::from_device(device, queue, adapter.get_info()) {
        Err(Error::Limit {
            what, have, need, ..
        }) => {
            assert_eq!((what, have, need), ("max_bind_groups", 1, 2));
        }
        other => panic!("{other:?}"),
    }
}
