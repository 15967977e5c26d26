//! The wgpu device: found headless (no window), or handed in by the viewer.

use std::sync::{Arc, Mutex};

use crate::error::RenderError;

/// A wgpu device and queue with the adapter's description.
#[derive(Clone, Debug)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What the adapter is (name, backend, device type).
    pub adapter_info: wgpu::AdapterInfo,
    /// Whether 4x multisampling works for the renderer's colour formats.
    pub msaa_supported: bool,
    /// The largest 2D texture side.
    pub max_texture_side: u32,
    /// GPU errors not caught by an error scope, collected instead of wgpu's default
    /// panic; [`GpuContext::take_errors`] drains them.
    errors: Arc<Mutex<Vec<String>>>,
}

impl GpuContext {
    /// Finds an adapter without a window (any kind: a real GPU, or Mesa's lavapipe on the
    /// CPU) and creates a device on it. The primary backends (Vulkan, Metal, DX12) are
    /// tried first and OpenGL only where they find no adapter: starting OpenGL as well
    /// costs every snapshot some 17 ms (70 against 53 ms of instance, adapter and device
    /// on lavapipe, docs/PERFORMANCE.md). `WGPU_BACKEND` chooses the backends instead.
    pub fn headless() -> Result<Self, RenderError> {
        let request = |backends| {
            let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
            });
            pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                apply_limit_buckets: false,
            }))
        };
        let adapter = match wgpu::Backends::from_env() {
            Some(backends) => request(backends),
            // Every backend where the primary ones found nothing: OpenGL's adapter, or an
            // error that names them all.
            None => request(wgpu::Backends::PRIMARY).or_else(|_| request(wgpu::Backends::all())),
        }
        .map_err(RenderError::NoAdapter)?;
        Self::from_adapter(&adapter)
    }

    /// Creates a device on `adapter` with the limits the renderer needs.
    pub fn from_adapter(adapter: &wgpu::Adapter) -> Result<Self, RenderError> {
        let adapter_info = adapter.get_info();
        let limits = wgpu::Limits::default().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("phong"),
            required_features: wgpu::Features::empty(),
            required_limits: limits.clone(),
            ..wgpu::DeviceDescriptor::default()
        }))
        .map_err(|source| RenderError::NoDevice {
            adapter: adapter_info.name.clone(),
            source,
        })?;
        Ok(Self::new(
            device,
            queue,
            adapter,
            limits.max_texture_dimension_2d,
        ))
    }

    /// Wraps an existing device (the viewer's) created on `adapter`.
    #[must_use]
    pub fn new(
        device: wgpu::Device,
        queue: wgpu::Queue,
        adapter: &wgpu::Adapter,
        max_texture_side: u32,
    ) -> Self {
        let msaa_supported = [
            wgpu::TextureFormat::Rgba8Unorm,
            crate::renderer::DEPTH_FORMAT,
        ]
        .iter()
        .all(|f| {
            adapter
                .get_texture_format_features(*f)
                .flags
                .sample_count_supported(4)
        });
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = Arc::clone(&errors);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut list) = sink.lock() {
                list.push(e.to_string());
            }
        }));
        Self {
            device,
            queue,
            adapter_info: adapter.get_info(),
            msaa_supported,
            max_texture_side,
            errors,
        }
    }

    /// The GPU errors since the last call, as one error (`Ok` when there were none).
    pub fn take_errors(&self) -> Result<(), RenderError> {
        let list = match self.errors.lock() {
            Ok(mut list) => std::mem::take(&mut *list),
            Err(poisoned) => std::mem::take(&mut *poisoned.into_inner()),
        };
        if list.is_empty() {
            Ok(())
        } else {
            Err(RenderError::Gpu(list.join("; ")))
        }
    }

    /// "name (backend, device type)", for reports and status bars.
    #[must_use]
    pub fn adapter_description(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.adapter_info.name, self.adapter_info.backend, self.adapter_info.device_type
        )
    }
}
