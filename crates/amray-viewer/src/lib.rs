//! amray-viewer: the interactive window behind `amray view` (issue 16; docs/design.md
//! §10, front ends over one library). It parses its arguments, opens one dataset or a
//! time series ([`open`], over `amray::Series`), starts from
//! [`amray::Scene::for_dataset`], and shows the GPU renderer's frames drawn into a
//! texture on the window's own wgpu device (`amray_gpu::GpuContext::from_device`), or
//! the CPU renderer's where no adapter works, rendered on a thread of their own
//! ([`worker`]) so that the window never waits; every rule and default is the
//! library's, and every failure a message in the window.
//!
//! - [`camera_control`]: orbit, pan, zoom, axis views and lens switches, in plain Rust.
//! - [`state`]: [`ViewerState`], the scene rendered (always one [`amray::Scene::check`]
//!   accepts) and the draft the panels edit.
//! - [`progressive`]: reduced frames while moving, the full frame once still;
//!   [`coarse`]: the level-capped hierarchy reduced frames draw.
//! - [`series`]: the output shown and playing through a series.
//! - [`worker`]: the job thread; `requests`: which frame to ask it for and whether
//!   one that arrives is current; `jobs`: what it does (data, frames, screenshots);
//!   `frames`: the renderer and the textures it draws; `display`: the texture on
//!   screen.
//! - `app`, `panels` and `open_panel`: the window; `shortcuts`, `saves` (screenshots
//!   and scene files), `clock` (the fps readout); [`texture`]: the texture frames are
//!   drawn into.

#![deny(missing_docs)]

mod app;
mod args;
pub mod camera_control;
mod clock;
pub mod coarse;
mod display;
mod frames;
mod jobs;
pub mod open;
mod open_panel;
pub mod outlines;
mod panels;
mod picture;
pub mod progressive;
mod requests;
mod saves;
pub mod series;
pub mod shortcuts;
pub mod state;
pub mod texture;
pub mod worker;

use std::sync::Arc;

use amray_gpu::GpuContext;
use anyhow::Context as _;
use eframe::egui_wgpu::{WgpuConfiguration, WgpuSetup, WgpuSetupCreateNew};
use eframe::wgpu;

pub use args::ViewArgs;
pub use state::ViewerState;

/// The device the window opens: on Vulkan, Metal or DX12 every limit the adapter has
/// and the optional features the volume renderer uses (it sizes its bindings from the
/// device's limits); on GL, egui's own request (WebGL2 limits, no compute), where the
/// GPU renderer refuses the device and the CPU draws.
fn device_descriptor(adapter: &wgpu::Adapter) -> wgpu::DeviceDescriptor<'static> {
    let (required_features, required_limits) = if adapter.get_info().backend == wgpu::Backend::Gl {
        (
            wgpu::Features::empty(),
            wgpu::Limits {
                max_texture_dimension_2d: 8192,
                ..wgpu::Limits::downlevel_webgl2_defaults()
            },
        )
    } else {
        (
            adapter.features() & GpuContext::OPTIONAL_FEATURES,
            adapter.limits(),
        )
    };
    wgpu::DeviceDescriptor {
        label: Some("amray view"),
        required_features,
        required_limits,
        ..Default::default()
    }
}

/// Whether a display server is named: without one, eframe cannot open a window.
fn has_display() -> bool {
    ["DISPLAY", "WAYLAND_DISPLAY"]
        .iter()
        .any(|v| std::env::var_os(v).is_some_and(|d| !d.is_empty()))
}

/// Open the data `args` name and show them in a window until it is closed. Data that
/// cannot be opened are a message in the window, which can open others; no display is
/// an error here.
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        has_display(),
        "amray view needs a display: neither DISPLAY nor WAYLAND_DISPLAY is set"
    );
    std::fs::create_dir_all(&args.out_dir)
        .with_context(|| format!("creating {}", args.out_dir.display()))?;
    let request = args.request();
    let opened = open::open(&request);
    let title = app::title(opened.as_ref().ok());
    let [w, height] = args.window;
    let options = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title(title.clone())
            .with_inner_size([w as f32, height as f32]),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: WgpuConfiguration {
            wgpu_setup: WgpuSetup::CreateNew(WgpuSetupCreateNew {
                device_descriptor: Arc::new(device_descriptor),
                ..WgpuSetupCreateNew::without_display_handle()
            }),
            ..Default::default()
        },
        ..Default::default()
    };
    let (backend, out_dir) = (args.backend, args.out_dir.clone());
    eframe::run_native(
        &title,
        options,
        Box::new(move |cc| {
            let app = app::ViewerApp::new(cc, request, opened, backend, out_dir)?;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the window failed: {e}"))
}
