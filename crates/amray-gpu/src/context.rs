//! The adapter and device: chosen once, with every limit the adapter offers, and
//! described for `amray info --gpu`.

use crate::{Error, Result};

/// What the renderer knows about the adapter it runs on.
#[derive(Clone, Debug)]
pub struct AdapterReport {
    /// Adapter name, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    pub name: String,
    /// Backend, e.g. "Vulkan".
    pub backend: String,
    /// Device type: discrete, integrated, virtual, CPU or other.
    pub device_type: String,
    /// Driver name.
    pub driver: String,
    /// Driver version and details.
    pub driver_info: String,
    /// True when the adapter has 64-bit floats in shaders (ray setup and traversal then
    /// run in f64, exactly as on the CPU).
    pub shader_f64: bool,
    /// True when the adapter can write GPU timestamps in compute passes (the renderer
    /// then reports each frame's kernel time).
    pub timestamp_query: bool,
    /// Largest storage buffer binding, bytes.
    pub max_storage_buffer_binding_size: u64,
    /// Largest buffer, bytes.
    pub max_buffer_size: u64,
    /// Storage buffers per shader stage.
    pub max_storage_buffers_per_shader_stage: u32,
    /// Workgroups per dispatch dimension.
    pub max_compute_workgroups_per_dimension: u32,
    /// Invocations per workgroup.
    pub max_compute_invocations_per_workgroup: u32,
    /// Largest 2D texture edge, and layers in an array texture (the linear textures
    /// that hold bricks and tables, `Storage::Texture`).
    pub max_texture_dimension_2d: u32,
    pub max_texture_array_layers: u32,
    /// Sampled textures per shader stage.
    pub max_sampled_textures_per_shader_stage: u32,
}

impl AdapterReport {
    fn new(adapter: &wgpu::Adapter) -> AdapterReport {
        AdapterReport::of(adapter.get_info(), adapter.features(), &adapter.limits())
    }

    /// The report of a device with `features` and `limits` on the adapter `info`.
    fn of(info: wgpu::AdapterInfo, features: wgpu::Features, limits: &wgpu::Limits) -> Self {
        AdapterReport {
            name: info.name,
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: info.driver,
            driver_info: info.driver_info,
            shader_f64: features.contains(wgpu::Features::SHADER_F64),
            timestamp_query: features.contains(wgpu::Features::TIMESTAMP_QUERY),
            max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
            max_buffer_size: limits.max_buffer_size,
            max_storage_buffers_per_shader_stage: limits.max_storage_buffers_per_shader_stage,
            max_compute_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
            max_compute_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
            max_texture_dimension_2d: limits.max_texture_dimension_2d,
            max_texture_array_layers: limits.max_texture_array_layers,
            max_sampled_textures_per_shader_stage: limits.max_sampled_textures_per_shader_stage,
        }
    }
}

impl std::fmt::Display for AdapterReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "adapter:      {}", self.name)?;
        writeln!(f, "backend:      {}", self.backend)?;
        writeln!(f, "device type:  {}", self.device_type)?;
        writeln!(f, "driver:       {} ({})", self.driver, self.driver_info)?;
        writeln!(f, "shader f64:   {}", self.shader_f64)?;
        writeln!(f, "timestamps:   {}", self.timestamp_query)?;
        writeln!(
            f,
            "limits:       storage binding {} B, buffer {} B, {} storage buffers/stage, \
             {} workgroups/dim, {} invocations/workgroup, 2D texture {} x {} layers, \
             {} sampled textures/stage",
            self.max_storage_buffer_binding_size,
            self.max_buffer_size,
            self.max_storage_buffers_per_shader_stage,
            self.max_compute_workgroups_per_dimension,
            self.max_compute_invocations_per_workgroup,
            self.max_texture_dimension_2d,
            self.max_texture_array_layers,
            self.max_sampled_textures_per_shader_stage
        )
    }
}

/// An adapter with its device and queue: opened by the renderer ([`GpuContext::new`]) or
/// a caller's, such as a window's ([`GpuContext::from_device`]).
///
/// Features the renderer uses where the device has them, and what it does without each
/// ([`GpuContext::OPTIONAL_FEATURES`]; it requires none):
/// - `SHADER_F64`: rays are set up and the kD-tree traversed in f64, as on the CPU.
///   Without it, in f32: images still agree with the CPU's to the stated tolerance,
///   except that rays lying exactly in a split plane or cell face may take the other
///   side (`tests/gpu_matches_cpu.rs`, `f32_ray_setup_stays_close`).
/// - `TIMESTAMP_QUERY`: each frame's compute pass is timed on the GPU
///   ([`GpuRenderer::kernel_seconds`](crate::GpuRenderer::kernel_seconds)). Without it
///   there is no kernel timing (`None`); frames are otherwise the same.
/// - `FLOAT32_BLENDABLE`: the slice renderer's f32 frame buffers
///   ([`SliceRenderer`](crate::SliceRenderer)); without it f32 slices are an
///   [`Error::MissingFeature`], f16 and u8 ones render.
///
/// Limits it checks (a typed [`Error::Limit`] otherwise): in
/// [`from_device`](Self::from_device), two bind groups, uniform bindings of the frame's
/// reals (1216 bytes), one storage texture per stage (the display pass) and 8 x 8
/// workgroups, all within wgpu's downlevel defaults; when a renderer is made, the storage buffers
/// and sampled textures per stage its storage needs, the workgroup shape, and bricks
/// that fit its bindings ([`Error::TooLarge`]). Buffer and texture sizes follow the
/// device's limits, so a device opened with wgpu's defaults works, with smaller
/// brick bindings than one opened with the adapter's limits.
#[derive(Debug)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter, described.
    pub report: AdapterReport,
}

/// One limit's value on a device.
type LimitOf = fn(&wgpu::Limits) -> u64;

/// The limits every renderer needs, whatever its options: what wgpu's downlevel
/// defaults guarantee, or more where noted. Name, the limit's value on a device, and
/// the value needed.
const REQUIRED_LIMITS: [(&str, LimitOf, u64); 5] = [
    // The scene and the output are two bind groups.
    ("max_bind_groups", |l| l.max_bind_groups as u64, 2),
    // The per-frame reals (f64) and `Params`.
    (
        "max_uniform_buffer_binding_size",
        |l| l.max_uniform_buffer_binding_size,
        crate::uniform::UNIFORM_BYTES,
    ),
    // The display pass writes one storage texture.
    (
        "max_storage_textures_per_shader_stage",
        |l| l.max_storage_textures_per_shader_stage as u64,
        1,
    ),
    // 8 x 8 workgroups (the default shape, and the display pass's).
    (
        "max_compute_invocations_per_workgroup",
        |l| l.max_compute_invocations_per_workgroup as u64,
        64,
    ),
    (
        "max_compute_workgroup_size_x",
        |l| l.max_compute_workgroup_size_x as u64,
        8,
    ),
];

fn request_adapter() -> Result<wgpu::Adapter> {
    // WGPU_BACKEND and friends still choose, as in every wgpu program.
    let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    let backends = desc.backends;
    let instance = wgpu::Instance::new(desc);
    pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        ..Default::default()
    }))
    .map_err(|_| Error::NoAdapter {
        backends: format!("{backends:?}"),
    })
}

/// Describe the adapter the renderer would use, without creating a device.
pub fn adapter_info() -> Result<AdapterReport> {
    Ok(AdapterReport::new(&request_adapter()?))
}

impl GpuContext {
    /// The features the renderer uses where a device has them (see [`GpuContext`] for
    /// what it does without each). A caller opening its own device asks for
    /// `adapter.features() & GpuContext::OPTIONAL_FEATURES`.
    pub const OPTIONAL_FEATURES: wgpu::Features = wgpu::Features::SHADER_F64
        .union(wgpu::Features::TIMESTAMP_QUERY)
        .union(wgpu::Features::FLOAT32_BLENDABLE);

    /// Pick the best adapter and open a device with all of its limits (the renderer
    /// sizes its bindings from them), and 64-bit shader floats and timestamp queries
    /// where available.
    pub fn new() -> Result<GpuContext> {
        let adapter = request_adapter()?;
        let name = adapter.get_info().name;
        let required_features = adapter.features() & GpuContext::OPTIONAL_FEATURES;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("amray"),
            required_features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Device {
            adapter: name,
            reason: e.to_string(),
        })?;
        GpuContext::from_device(device, queue, adapter.get_info())
    }

    /// A caller's device and queue (e.g. a window's: wgpu's handles are shared, so the
    /// caller keeps using its clones), on the adapter `adapter_info` describes. The
    /// renderer uses the features and limits the device was opened with, not the
    /// adapter's; an [`Error::Limit`] names the first limit (see [`GpuContext`]) it
    /// lacks.
    pub fn from_device(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter_info: wgpu::AdapterInfo,
    ) -> Result<GpuContext> {
        let limits = device.limits();
        let report = AdapterReport::of(adapter_info, device.features(), &limits);
        for (what, have, need) in REQUIRED_LIMITS {
            let have = have(&limits);
            if have < need {
                return Err(Error::Limit {
                    adapter: report.name,
                    what,
                    have,
                    need,
                });
            }
        }
        Ok(GpuContext {
            device,
            queue,
            report,
        })
    }
}

/// The device's validation, out-of-memory and internal errors captured over a stretch of
/// work: wgpu reports those to an error handler that panics by default, and a renderer
/// returns them instead, as [`Error::Gpu`] naming what it was doing.
pub(crate) struct ErrorScopes {
    during: &'static str,
    /// Outermost first.
    scopes: Vec<wgpu::ErrorScopeGuard>,
}

impl ErrorScopes {
    /// Start capturing errors of work described as `during`.
    pub fn push(device: &wgpu::Device, during: &'static str) -> ErrorScopes {
        let scopes = [
            wgpu::ErrorFilter::Validation,
            wgpu::ErrorFilter::OutOfMemory,
            wgpu::ErrorFilter::Internal,
        ]
        .into_iter()
        .map(|filter| device.push_error_scope(filter))
        .collect();
        ErrorScopes { during, scopes }
    }

    /// Stop capturing; the first error captured, if any.
    pub fn pop(mut self) -> Result<()> {
        // Innermost first, and every scope before any error is returned.
        let mut first = None;
        while let Some(scope) = self.scopes.pop() {
            let error = pollster::block_on(scope.pop());
            first = first.or(error);
        }
        match first {
            Some(e) => Err(Error::Gpu {
                during: self.during,
                reason: e.to_string(),
            }),
            None => Ok(()),
        }
    }
}

impl Drop for ErrorScopes {
    /// Left early (an error returned in between): pop innermost first, as wgpu requires,
    /// dropping what was captured.
    fn drop(&mut self) {
        while let Some(scope) = self.scopes.pop() {
            drop(scope);
        }
    }
}

/// Run `f` inside [`ErrorScopes`].
pub(crate) fn checked<T>(
    device: &wgpu::Device,
    during: &'static str,
    f: impl FnOnce() -> T,
) -> Result<T> {
    let scopes = ErrorScopes::push(device, during);
    let out = f();
    scopes.pop()?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::{GpuContext, checked};
    use crate::Error;

    /// A buffer beyond the device's limit comes back as a typed error, not a panic; a
    /// valid one passes.
    #[test]
    fn device_errors_come_back_typed() {
        let ctx = match GpuContext::new() {
            Ok(ctx) => ctx,
            Err(e) if std::env::var("AMRAY_REQUIRE_GPU").as_deref() == Ok("1") => {
                panic!("AMRAY_REQUIRE_GPU=1 but no GPU is usable: {e}")
            }
            Err(e) => {
                eprintln!("note: skipping GPU test, no adapter: {e}");
                return;
            }
        };
        let device = &ctx.device;
        let buffer = |size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("test"),
                size,
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        assert!(checked(device, "a test", || buffer(16)).is_ok());
        let too_big = device.limits().max_buffer_size.saturating_add(4);
        match checked(device, "a test", || buffer(too_big)) {
            Err(Error::Gpu { during, reason }) => {
                assert_eq!(during, "a test");
                assert!(!reason.is_empty());
            }
            other => panic!("{other:?}"),
        }
    }
}
