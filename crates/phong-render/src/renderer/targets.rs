//! The frame's render targets (multisampled colour, depth, shadow mask layers), made
//! again only when the size, samples or mask layers change.

use crate::context::GpuContext;

use super::{COLOR_FORMAT, DEPTH_FORMAT, MASK_FORMAT, Renderer};

/// The most bytes one frame's render targets may take: the output, its read-back copy,
/// the multisampled colour and depth, and the shadow masks. A 16384 x 16384 snapshot
/// with 4x MSAA would need 9 GiB; lavapipe then fails with an opaque validation error.
pub const MAX_TARGET_BYTES: u64 = 1 << 30;

/// The bytes of a frame's render targets: per pixel 4 of output and 4 of read-back, 4
/// of colour and 4 of depth per sample (no separate colour without multisampling), and
/// 4 per shadow mask layer.
#[must_use]
pub fn target_bytes(width: u32, height: u32, samples: u32, mask_layers: u32) -> u64 {
    let colour = if samples > 1 { 4 * samples } else { 0 };
    let per_pixel = 8 + colour + 4 * samples + 4 * mask_layers;
    u64::from(width) * u64::from(height) * u64::from(per_pixel)
}

/// Refuses a frame whose targets pass [`MAX_TARGET_BYTES`], before any is made.
pub(crate) fn check_target_bytes(
    width: u32,
    height: u32,
    samples: u32,
    mask_layers: u32,
) -> Result<(), crate::RenderError> {
    let bytes = target_bytes(width, height, samples, mask_layers);
    if bytes > MAX_TARGET_BYTES {
        return Err(crate::RenderError::TargetsTooLarge {
            width,
            height,
            samples,
            mask_layers,
            mib: bytes.div_ceil(1 << 20),
            limit_mib: MAX_TARGET_BYTES >> 20,
            msaa_hint: if samples > 1 { ", or --aa fxaa" } else { "" },
        });
    }
    Ok(())
}

/// The targets of the current size.
pub(super) struct Targets {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) samples: u32,
    pub(super) mask_layers: u32,
    pub(super) color_msaa: Option<wgpu::TextureView>,
    pub(super) depth: wgpu::TextureView,
    pub(super) mask_layer_views: Vec<wgpu::TextureView>,
    pub(super) mask_array: wgpu::TextureView,
    /// What each mask channel holds: the [`mask_key`] of the shadow drawn into it
    /// (`None`: nothing known). A channel whose key matches this frame's is kept.
    pub(super) mask_contents: Vec<[Option<u64>; 4]>,
}

impl Renderer {
    pub(super) fn ensure_targets(
        &mut self,
        ctx: &GpuContext,
        width: u32,
        height: u32,
        samples: u32,
        mask_layers: u32,
    ) {
        if let Some(t) = &self.targets
            && t.width == width
            && t.height == height
            && t.samples == samples
            && t.mask_layers == mask_layers
        {
            return;
        }
        let device = &ctx.device;
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, samples, layers, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    depth_or_array_layers: layers,
                    ..size
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attachment = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let color_msaa = (samples > 1).then(|| {
            texture("phong colour (MSAA)", COLOR_FORMAT, samples, 1, attachment)
                .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth = texture("phong depth", DEPTH_FORMAT, samples, 1, attachment)
            .create_view(&wgpu::TextureViewDescriptor::default());
        // Without shadows a 1x1 texture stands in: bound, never read.
        let masks = if mask_layers == 0 {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some("phong shadow masks (none)"),
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: MASK_FORMAT,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            })
        } else {
            texture(
                "phong shadow masks",
                MASK_FORMAT,
                1,
                mask_layers,
                attachment | wgpu::TextureUsages::TEXTURE_BINDING,
            )
        };
        let mask_layer_views = (0..mask_layers)
            .map(|layer| {
                masks.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..wgpu::TextureViewDescriptor::default()
                })
            })
            .collect();
        let mask_array = masks.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..wgpu::TextureViewDescriptor::default()
        });
        self.targets = Some(Targets {
            width,
            height,
            samples,
            mask_layers,
            color_msaa,
            depth,
            mask_layer_views,
            mask_array,
            mask_contents: vec![[None; 4]; mask_layers as usize],
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 16384 x 16384 frame with 4x MSAA needs 9 GiB and is refused naming the limit and
    /// the way out; 1920 x 1080 with 4x MSAA and two mask layers is far within it.
    #[test]
    fn frames_past_the_target_memory_are_refused() {
        assert_eq!(target_bytes(16384, 16384, 4, 0), 16384 * 16384 * 40);
        let error = check_target_bytes(16384, 16384, 4, 0)
            .expect_err("9 GiB")
            .to_string();
        assert!(
            error.contains("needs 10240 MiB of render targets, over phong's limit of 1024 MiB")
                && error.ends_with("or --aa fxaa"),
            "{error}"
        );
        check_target_bytes(1920, 1080, 4, 2).expect("within the limit");
        check_target_bytes(8192, 8192, 1, 0).expect("16 bytes a pixel: 1 GiB exactly");
    }
}
