//! What the GPU tests share: the device (or a skip), the transfer functions the GPU
//! is compared on, and the measure of two images' difference.

use amray::Image;
use amray::optics::physical::PhysicalTf;
use amray::optics::{ColormapTf, Opacity, Scale, TransferFunction};
use amray_gpu::GpuContext;

/// A device, or `None` (with a note) when there is no adapter and none is required.
pub fn context() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(c) => {
            eprintln!(
                "adapter: {} ({}), f64 {}",
                c.report.name, c.report.backend, c.report.shader_f64
            );
            Some(c)
        }
        Err(e) => {
            if std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1") {
                panic!("AMRAY_REQUIRE_GPU=1 but no GPU is usable: {e}");
            }
            eprintln!("note: skipping GPU test, no adapter: {e}");
            None
        }
    }
}

/// The transfer functions compared: projection, a log-scaled colormap with an
/// invisible low range (skipping matters), a linear one, and the physical model
/// (density and temperature, per-channel extinction strong enough to matter).
pub fn tfs() -> Vec<(&'static str, TransferFunction)> {
    vec![
        ("projection", TransferFunction::Projection),
        (
            "colormap-log",
            TransferFunction::Colormap(ColormapTf {
                colormap: "inferno".into(),
                scale: Scale::Log,
                range: None,
                opacity: Opacity::Linear {
                    points: vec![[0.0, 0.0], [0.35, 0.0], [0.6, 0.3], [1.0, 1.0]],
                },
                opacity_scale: 4.0,
            }),
        ),
        (
            "colormap-linear",
            TransferFunction::Colormap(ColormapTf {
                opacity_scale: 20.0,
                ..ColormapTf::default()
            }),
        ),
        ("physical", physical()),
    ]
}

pub fn physical() -> TransferFunction {
    TransferFunction::Physical(PhysicalTf {
        emission_scale: 500.0,
        absorption_scale: 500.0,
        temperature_range: [1e2, 1e6],
        table_size: 256,
        ..PhysicalTf::default()
    })
}

/// `max |gpu − cpu|` over pixels and channels relative to the CPU image's maximum
/// radiance, and the largest absolute transmittance difference.
pub fn errors(gpu: &Image, cpu: &Image) -> (f32, f32) {
    let mut tr = 0.0f32;
    for (a, b) in gpu.transmittance().iter().zip(cpu.transmittance()) {
        for c in 0..3 {
            tr = tr.max((a[c] - b[c]).abs());
        }
    }
    (gpu.radiance_error(cpu), tr)
}
