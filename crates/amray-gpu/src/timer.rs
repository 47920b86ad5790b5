//! [`KernelTimer`]: GPU timestamps around a frame's compute pass, where the adapter has
//! `TIMESTAMP_QUERY`, resolved and read back with the image. The ray casting alone,
//! without host set-up or read-back: the frame time of a viewer that keeps the image
//! on the GPU.

/// Two timestamps and the buffers that bring them back.
pub(crate) struct KernelTimer {
    queries: wgpu::QuerySet,
    resolved: wgpu::Buffer,
    read: wgpu::Buffer,
    /// Nanoseconds per timestamp tick.
    period_ns: f64,
}

/// Bytes of the two resolved timestamps.
const BYTES: u64 = 2 * wgpu::QUERY_SIZE as u64;

impl KernelTimer {
    /// A timer, or `None` where the device has no timestamp queries.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Option<KernelTimer> {
        if !device.features().contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: BYTES,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(KernelTimer {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("kernel time"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolved: buffer(
                "kernel time",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            read: buffer(
                "read kernel time",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            period_ns: queue.get_timestamp_period() as f64,
        })
    }

    /// Bytes of GPU memory the timer holds.
    pub fn gpu_bytes(&self) -> u64 {
        2 * BYTES
    }

    /// The compute pass's timestamp writes: its beginning and its end.
    pub fn pass_writes(&self) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(0),
            end_of_pass_write_index: Some(1),
        }
    }

    /// After the pass: resolve the timestamps and copy them where the host can map them.
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder) {
        enc.resolve_query_set(&self.queries, 0..2, &self.resolved, 0);
        enc.copy_buffer_to_buffer(&self.resolved, 0, &self.read, 0, BYTES);
    }

    /// The buffer to map (with the image's) once the frame is submitted.
    pub fn read_buffer(&self) -> &wgpu::Buffer {
        &self.read
    }

    /// Seconds between the two timestamps, from the mapped buffer (which this unmaps);
    /// `None` if the end is before the beginning.
    pub fn seconds(&self) -> Result<Option<f64>, wgpu::MapRangeError> {
        let ticks = {
            let view = self.read.get_mapped_range(..)?;
            match bytemuck::try_cast_slice::<u8, u64>(&view) {
                Ok(&[begin, end, ..]) => end.checked_sub(begin),
                _ => None,
            }
        };
        self.read.unmap();
        Ok(ticks.map(|d| d as f64 * self.period_ns * 1e-9))
    }
}
