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
    pub(super) color_msaa: Option<wgpu::TextureView>,
    pub(super) depth: wgpu::TextureView,
    /// Screen-space shadow masks, one texel a pixel.
    pub(super) masks: MaskSet,
}

/// Shadow mask layers of one size (four lights a layer, one a channel), and what each
/// channel holds.
pub(super) struct MaskSet {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) layer_views: Vec<wgpu::TextureView>,
    pub(super) array: wgpu::TextureView,
    /// What each mask channel holds: the [`mask_key`](super::masks::mask_key) of the
    /// shadow drawn into it (`None`: nothing known). A channel whose key matches this
    /// frame's is kept.
    pub(super) contents: Vec<[Option<u64>; 4]>,
}

impl MaskSet {
    /// Whether these are `layers` layers of at least `side` texels a side (plane-space
    /// masks finer than a view needs serve it too).
    pub(super) fn covers(&self, side: u32, layers: u32) -> bool {
        self.contents.len() == layers as usize && self.width >= side
    }

    /// `layers` mask layers of `width` x `height`; none makes a 1x1 texture that stands
    /// in (bound, never read).
    pub(super) fn new(device: &wgpu::Device, width: u32, height: u32, layers: u32) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some(if layers == 0 {
                "phong shadow masks (none)"
            } else {
                "phong shadow masks"
            }),
            size: wgpu::Extent3d {
                width: if layers == 0 { 1 } else { width },
                height: if layers == 0 { 1 } else { height },
                depth_or_array_layers: layers.max(1),
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: MASK_FORMAT,
            usage: if layers == 0 {
                wgpu::TextureUsages::TEXTURE_BINDING
            } else {
                wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING
            },
            view_formats: &[],
        });
        let layer_views = (0..layers)
            .map(|layer| {
                texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..wgpu::TextureViewDescriptor::default()
                })
            })
            .collect();
        let array = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..wgpu::TextureViewDescriptor::default()
        });
        Self {
            width,
            height,
            layer_views,
            array,
            contents: vec![[None; 4]; layers as usize],
        }
    }

    /// Whether it has `layers` layers of `width` x `height`.
    pub(super) fn fits(&self, width: u32, height: u32, layers: u32) -> bool {
        self.width == width && self.height == height && self.layer_views.len() == layers as usize
    }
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
            && t.masks.fits(width, height, mask_layers)
        {
            return;
        }
        let device = &ctx.device;
        let texture = |label, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
        };
        let color_msaa = (samples > 1).then(|| {
            texture("phong colour (MSAA)", COLOR_FORMAT)
                .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let depth = texture("phong depth", DEPTH_FORMAT)
            .create_view(&wgpu::TextureViewDescriptor::default());
        self.targets = Some(Targets {
            width,
            height,
            samples,
            color_msaa,
            depth,
            masks: MaskSet::new(device, width, height, mask_layers),
        });
    }

    /// The plane-space shadow masks: those there where they cover `side` and `layers`
    /// and `hold_some` of the frame's shadows, else new ones of `side` x `side`. So a
    /// camera move keeps them while they are fine enough, and they shrink only when every
    /// shadow is drawn again anyway.
    pub(super) fn ensure_plane_masks(
        &mut self,
        ctx: &GpuContext,
        side: u32,
        layers: u32,
        hold_some: bool,
    ) {
        if !(hold_some
            && self
                .plane_masks
                .as_ref()
                .is_some_and(|m| m.covers(side, layers)))
        {
            self.plane_masks = Some(MaskSet::new(&ctx.device, side, side, layers));
        }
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
