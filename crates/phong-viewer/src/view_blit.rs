//! Shows the rendered 3D view inside egui's layout through a paint callback that copies
//! its texture with a plain shader (`shaders/view_blit.wgsl`) instead of egui's image
//! shader, which filters, tints, dithers and blends every pixel: on lavapipe that made a
//! 1280x720 frame that only repaints the panels cost about twice as much.

use egui::PaintCallbackInfo;
use egui_wgpu::{CallbackResources, CallbackTrait};

/// The WGSL source of the copy shader.
pub const VIEW_BLIT_WGSL: &str = include_str!("shaders/view_blit.wgsl");

/// The pipeline that draws the view into egui's pass, kept in egui-wgpu's callback
/// resources (one per painter).
pub(crate) struct ViewBlitPipeline {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    /// The view texture holds sRGB-encoded values in a linear format; an sRGB target
    /// encodes on write, so there the texture is read through an sRGB view (decoded).
    srgb_target: bool,
}

impl ViewBlitPipeline {
    /// Builds the pipeline for egui's target format and sample count.
    pub(crate) fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("phong view blit"),
            source: wgpu::ShaderSource::Wgsl(VIEW_BLIT_WGSL.into()),
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("phong view blit"),
            entries: &phong_render::upload::texture_and_sampler_entries(0),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("phong view blit"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("phong view blit"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState {
                count: sample_count,
                ..Default::default()
            },
            multiview_mask: None,
            cache: None,
        });
        // Linear filtering: a preview (half the view's pixels) is magnified smoothly; at
        // full quality texel and pixel centres coincide and the copy is exact.
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("phong view blit"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self {
            pipeline,
            layout,
            sampler,
            srgb_target: target_format.is_srgb(),
        }
    }

    /// The view format the texture must allow, beyond its own, for this pipeline.
    pub(crate) fn extra_view_format(&self) -> Option<wgpu::TextureFormat> {
        self.srgb_target
            .then_some(phong_render::COLOR_FORMAT.add_srgb_suffix())
    }

    /// The paint callback that draws `texture` (of `phong_render::COLOR_FORMAT`, made
    /// with [`Self::extra_view_format`] among its view formats) into the rectangle the
    /// UI gives it.
    pub(crate) fn callback(
        &self,
        device: &wgpu::Device,
        texture: &wgpu::Texture,
    ) -> egui::PaintCallback {
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            format: self.extra_view_format(),
            ..Default::default()
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("phong view blit"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
            ],
        });
        egui_wgpu::Callback::new_paint_callback(egui::Rect::NOTHING, ViewBlit { bind_group })
    }
}

/// One frame's request to draw the view texture bound in `bind_group`.
struct ViewBlit {
    bind_group: wgpu::BindGroup,
}

impl CallbackTrait for ViewBlit {
    fn paint(
        &self,
        _info: PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        callback_resources: &CallbackResources,
    ) {
        // egui-wgpu has set the viewport to the callback's rectangle and the scissor to
        // its clip rectangle; the six vertices cover the viewport.
        if let Some(blit) = callback_resources.get::<ViewBlitPipeline>() {
            render_pass.set_pipeline(&blit.pipeline);
            render_pass.set_bind_group(0, &self.bind_group, &[]);
            render_pass.draw(0..6, 0..1);
        }
    }
}
