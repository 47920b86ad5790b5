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
        let info = adapter.get_info();
        let limits = adapter.limits();
        AdapterReport {
            name: info.name,
            backend: format!("{:?}", info.backend),
            device_type: format!("{:?}", info.device_type),
            driver: info.driver,
            driver_info: info.driver_info,
            shader_f64: adapter.features().contains(wgpu::Features::SHADER_F64),
            timestamp_query: adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY),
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

/// An adapter with its device and queue.
#[derive(Debug)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter, described.
    pub report: AdapterReport,
}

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
    /// Pick the best adapter and open a device with all of its limits (the renderer
    /// sizes its bindings from them), and 64-bit shader floats and timestamp queries
    /// where available.
    pub fn new() -> Result<GpuContext> {
        let adapter = request_adapter()?;
        let report = AdapterReport::new(&adapter);
        let mut required_features = wgpu::Features::empty();
        if report.shader_f64 {
            required_features |= wgpu::Features::SHADER_F64;
        }
        if report.timestamp_query {
            required_features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("amray"),
            required_features,
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| Error::Device {
            adapter: report.name.clone(),
            reason: e.to_string(),
        })?;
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
