//! The frame's lights and light lists in GPU buffers kept from frame to frame, and the
//! layout entries that bind them.

use crate::gpu_types::{GpuLight, UniformLightCapacity};
use crate::plan::FramePlan;
use crate::settings::LightBuffers;

use super::Renderer;

/// The lights and light lists of the frame being drawn, in buffers kept from frame to
/// frame: the uniform pair at the capacity's size (created once), the storage pair grown
/// when a frame needs more. Each frame writes only its own bytes into the pair it uses;
/// the other pair keeps what it holds, bound but never read (the pipelines'
/// `UNIFORM_LIGHTS` picks the pair), as do the entries past a frame's own in either.
pub(super) struct LightBindings {
    pub(super) capacity: UniformLightCapacity,
    pub(super) storage_lights: wgpu::Buffer,
    pub(super) storage_indices: wgpu::Buffer,
    pub(super) uniform_lights: wgpu::Buffer,
    pub(super) uniform_indices: wgpu::Buffer,
}

impl LightBindings {
    pub(super) fn new(device: &wgpu::Device, capacity: UniformLightCapacity) -> Self {
        let zeros = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: usage | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let storage = wgpu::BufferUsages::STORAGE;
        let uniform = wgpu::BufferUsages::UNIFORM;
        Self {
            capacity,
            storage_lights: zeros("phong lights", size_of::<GpuLight>() as u64, storage),
            storage_indices: zeros("phong light lists", 16, storage),
            uniform_lights: zeros("phong uniform lights", capacity.light_bytes(), uniform),
            uniform_indices: zeros("phong uniform light lists", capacity.entry_bytes(), uniform),
        }
    }

    /// Writes the plan's lights and lists into the uniform pair when `wanted` allows it
    /// and they fit, else into the storage pair; returns whether the uniform pair holds
    /// them.
    pub(super) fn write(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        plan: &FramePlan,
        wanted: LightBuffers,
    ) -> bool {
        let uniform = wanted == LightBuffers::Auto
            && plan.lights.len() <= self.capacity.lights
            && plan.light_indices.len() <= self.capacity.entries;
        let lights: &[u8] = bytemuck::cast_slice(&plan.lights);
        let indices: &[u8] = bytemuck::cast_slice(&plan.light_indices);
        let (light_buffer, index_buffer) = if uniform {
            (&mut self.uniform_lights, &mut self.uniform_indices)
        } else {
            grow_storage(
                device,
                &mut self.storage_lights,
                lights.len(),
                "phong lights",
            );
            grow_storage(
                device,
                &mut self.storage_indices,
                indices.len(),
                "phong light lists",
            );
            (&mut self.storage_lights, &mut self.storage_indices)
        };
        for (buffer, bytes) in [(light_buffer, lights), (index_buffer, indices)] {
            if !bytes.is_empty() {
                queue.write_buffer(buffer, 0, bytes);
            }
        }
        uniform
    }
}

/// Replaces a storage `buffer` smaller than `len` bytes by one of the next power of two.
fn grow_storage(device: &wgpu::Device, buffer: &mut wgpu::Buffer, len: usize, label: &str) {
    if buffer.size() < len as u64 {
        *buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (len as u64).next_power_of_two(),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
    }
}

/// A uniform buffer binding of `size` bytes, with a dynamic offset where `dynamic`.
pub(super) fn uniform_entry(binding: u32, dynamic: bool, size: u64) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: dynamic,
            min_binding_size: wgpu::BufferSize::new(size),
        },
        count: None,
    }
}

/// A read-only storage buffer binding.
pub(super) fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

impl Renderer {
    /// The frame's bind group: its uniforms in `frame_buffer`, both light buffer pairs
    /// (the pipelines read the one the frame wrote) and the shadow masks.
    pub(super) fn frame_bind_group(
        &self,
        device: &wgpu::Device,
        frame_buffer: &wgpu::Buffer,
        mask_array: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("phong frame"),
            layout: &self.frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: frame_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.light_bindings.storage_lights.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: self.light_bindings.storage_indices.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(mask_array),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: self.light_bindings.uniform_lights.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: self.light_bindings.uniform_indices.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 6,
                    resource: wgpu::BindingResource::Sampler(&self.mask_sampler),
                },
            ],
        })
    }
}
