//! Headless rendering to an image: what `phong snapshot` and the tests use.

use phong_scene::Scene;

use crate::camera::{CameraChoice, View};
use crate::context::GpuContext;
use crate::error::RenderError;
use crate::renderer::{COLOR_FORMAT, FrameReport, Renderer};
use crate::settings::{AntiAliasing, RenderSettings};
use crate::upload::GpuScene;

/// A renderer with its device and one uploaded scene, drawing offscreen.
pub struct Offscreen {
    /// The device.
    pub ctx: GpuContext,
    /// The renderer.
    pub renderer: Renderer,
    /// The uploaded scene.
    pub gpu_scene: GpuScene,
}

impl Offscreen {
    /// Finds a headless adapter and uploads `scene`.
    pub fn new(scene: &Scene) -> Result<Self, RenderError> {
        let ctx = GpuContext::headless()?;
        Self::with_context(ctx, scene)
    }

    /// Uploads `scene` on an existing device.
    pub fn with_context(ctx: GpuContext, scene: &Scene) -> Result<Self, RenderError> {
        let renderer = Renderer::new(&ctx);
        let gpu_scene = renderer.upload(&ctx, scene)?;
        ctx.take_errors()?;
        Ok(Self {
            ctx,
            renderer,
            gpu_scene,
        })
    }

    /// Uploads `scene` in place of the one uploaded here (a batch of snapshots on one
    /// device: the new scene's first frame keeps the pipelines it shares with the last
    /// one and drops the others, see [`Renderer::drop_unused_pipelines_at_next_frame`]).
    /// The old scene's buffers and textures are
    /// dropped before the new ones are made, so that two scenes never take memory at once.
    pub fn set_scene(&mut self, scene: &Scene) -> Result<(), RenderError> {
        self.gpu_scene = self.renderer.upload(&self.ctx, &Scene::empty())?;
        self.renderer.forget_shadow_masks();
        self.renderer.drop_unused_pipelines_at_next_frame();
        self.gpu_scene = self.renderer.upload(&self.ctx, scene)?;
        self.ctx.take_errors()
    }

    /// Poses `scene` (the scene uploaded here) at `time_s` of animation `animation` and
    /// uploads the vertices the pose deforms (skins and morph targets; the upload
    /// deformed them at rest). Returns the pose; `None` for a scene without a hierarchy.
    pub fn pose(
        &mut self,
        scene: &mut Scene,
        animation: usize,
        time_s: f32,
    ) -> Option<phong_scene::pose::Pose> {
        let pose = scene.pose_at(animation, time_s)?;
        if scene.deforms() {
            let deformed = scene.deformed(&pose);
            self.gpu_scene.set_deformed(&self.ctx, scene, &deformed);
        }
        Some(pose)
    }

    /// Renders one `width` x `height` frame and reads it back as RGBA8.
    pub fn render(
        &mut self,
        scene: &Scene,
        camera: CameraChoice,
        settings: &RenderSettings,
        width: u32,
        height: u32,
    ) -> Result<(image::RgbaImage, FrameReport), RenderError> {
        let view = View::new(scene, camera, width, height)?;
        self.render_view(scene, &view, settings, width, height)
    }

    /// Renders one frame into an offscreen texture and waits for the GPU to finish,
    /// without reading it back: the frame time of benchmarks.
    pub fn render_and_wait(
        &mut self,
        scene: &Scene,
        view: &View,
        settings: &RenderSettings,
        width: u32,
        height: u32,
    ) -> Result<FrameReport, RenderError> {
        let (_, report) = self.render_into_texture(scene, view, settings, width, height)?;
        self.ctx
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Gpu(e.to_string()))?;
        self.ctx.take_errors()?;
        Ok(report)
    }

    /// Renders one frame from an explicit view and reads it back.
    pub fn render_view(
        &mut self,
        scene: &Scene,
        view: &View,
        settings: &RenderSettings,
        width: u32,
        height: u32,
    ) -> Result<(image::RgbaImage, FrameReport), RenderError> {
        let scope = self
            .ctx
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        let rendered = self.render_into_texture(scene, view, settings, width, height);
        let image = rendered
            .as_ref()
            .ok()
            .map(|(texture, _)| read_back(&self.ctx, texture, width, height));
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(error.to_string()));
        }
        self.ctx.take_errors()?;
        let (_, report) = rendered?;
        let image =
            image.ok_or_else(|| RenderError::Readback("nothing was rendered".to_owned()))??;
        Ok((image, report))
    }

    /// Renders into a new output texture of this size.
    fn render_into_texture(
        &mut self,
        scene: &Scene,
        view: &View,
        settings: &RenderSettings,
        width: u32,
        height: u32,
    ) -> Result<(wgpu::Texture, FrameReport), RenderError> {
        render_to_texture(
            &self.ctx,
            &mut self.renderer,
            &self.gpu_scene,
            scene,
            view,
            settings,
            (width, height),
        )
    }
}

/// Renders `scene` into a new [`COLOR_FORMAT`] texture of `size` pixels (readable with
/// [`read_back`]): the offscreen path of `phong snapshot` and of the viewer's snapshots
/// at a chosen size, with FXAA after it where `settings` ask for it.
pub fn render_to_texture(
    ctx: &GpuContext,
    renderer: &mut Renderer,
    gpu_scene: &GpuScene,
    scene: &Scene,
    view: &View,
    settings: &RenderSettings,
    (width, height): (u32, u32),
) -> Result<(wgpu::Texture, FrameReport), RenderError> {
    let max = ctx.max_texture_side;
    if width == 0 || height == 0 || width > max || height > max {
        return Err(RenderError::Size { width, height, max });
    }
    // The masks are not known before the plan; the rest is checked before the output
    // texture is made, the whole again by the renderer.
    let samples = settings.antialiasing.samples(ctx);
    crate::renderer::check_target_bytes(width, height, samples, 0)?;
    let texture = color_texture(
        ctx,
        "phong snapshot",
        (width, height),
        wgpu::TextureUsages::COPY_SRC,
        &[],
    );
    let report = render_antialiased(
        ctx, renderer, gpu_scene, scene, view, settings, &texture, &mut None,
    )?;
    Ok((texture, report))
}

/// Renders `scene` into `target` (a [`COLOR_FORMAT`] texture) anti-aliased as `settings`
/// ask on this adapter: with FXAA the frame is drawn into `scratch` (made, or made again,
/// at the target's size; a caller drawing many frames keeps it) and smoothed into
/// `target`. The one path of snapshots and of the viewer's view.
#[allow(clippy::too_many_arguments)]
pub fn render_antialiased(
    ctx: &GpuContext,
    renderer: &mut Renderer,
    gpu_scene: &GpuScene,
    scene: &Scene,
    view: &View,
    settings: &RenderSettings,
    target: &wgpu::Texture,
    scratch: &mut Option<wgpu::Texture>,
) -> Result<FrameReport, RenderError> {
    let size = target.size();
    let target_view = target.create_view(&wgpu::TextureViewDescriptor::default());
    if settings.antialiasing.resolve(ctx) != AntiAliasing::Fxaa {
        return renderer.render(
            ctx,
            scene,
            gpu_scene,
            view,
            settings,
            &target_view,
            size.width,
            size.height,
        );
    }
    let frame = match scratch {
        Some(frame) if frame.size() == size => frame,
        _ => scratch.insert(color_texture(
            ctx,
            "phong frame before FXAA",
            (size.width, size.height),
            wgpu::TextureUsages::TEXTURE_BINDING,
            &[],
        )),
    };
    let report = renderer.render(
        ctx,
        scene,
        gpu_scene,
        view,
        settings,
        &frame.create_view(&wgpu::TextureViewDescriptor::default()),
        size.width,
        size.height,
    )?;
    renderer.fxaa(ctx).draw(ctx, frame, &target_view);
    Ok(report)
}

/// A new [`COLOR_FORMAT`] texture of `size` pixels that the renderer can draw into, with
/// the further `usage` and `view_formats` (other formats its views may take).
pub fn color_texture(
    ctx: &GpuContext,
    label: &str,
    (width, height): (u32, u32),
    usage: wgpu::TextureUsages,
    view_formats: &[wgpu::TextureFormat],
) -> wgpu::Texture {
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: COLOR_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | usage,
        view_formats,
    })
}

/// Copies a [`COLOR_FORMAT`] texture into an image.
pub fn read_back(
    ctx: &GpuContext,
    texture: &wgpu::Texture,
    width: u32,
    height: u32,
) -> Result<image::RgbaImage, RenderError> {
    let unpadded = width * 4;
    let padded =
        unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("phong readback"),
        size: u64::from(padded) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("phong readback"),
        });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit([encoder.finish()]);
    let slice = buffer.slice(..);
    let (sender, receiver) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |result| {
        let _ = sender.send(result);
    });
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    receiver
        .recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let data = slice
        .get_mapped_range()
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let mut pixels = Vec::with_capacity((unpadded * height) as usize);
    for row in data.chunks(padded as usize).take(height as usize) {
        pixels.extend_from_slice(&row[..unpadded as usize]);
    }
    drop(data);
    buffer.unmap();
    image::RgbaImage::from_raw(width, height, pixels)
        .ok_or_else(|| RenderError::Readback("pixel data does not match the size".to_owned()))
}

/// The pixels of `a` and `b` (images of one size) in which some channel differs by more
/// than `tolerance` (of 255): how phong's tests count what changed between two renders.
#[must_use]
pub fn differing_pixels(a: &image::RgbaImage, b: &image::RgbaImage, tolerance: u8) -> usize {
    a.pixels()
        .zip(b.pixels())
        .filter(|(p, q)| p.0.iter().zip(q.0).any(|(&x, y)| x.abs_diff(y) > tolerance))
        .count()
}
