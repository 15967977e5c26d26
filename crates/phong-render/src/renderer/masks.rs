//! Shadow masks kept between frames: which layers and channels a frame must redraw,
//! and the passes that redraw them.

use phong_scene::Scene;

use super::targets::MaskSet;
use super::{Drawing, Renderer, primitive_of};
use crate::gpu_types::{DRAW_STRIDE, SHADOW_PASS_STRIDE};
use crate::plan::FramePlan;
use crate::upload::{Detail, GpuScene};

impl Renderer {
    /// Forgets the shadow masks kept from earlier frames: the next frame draws every
    /// shadow (benchmarks call this to time whole frames of an unchanged scene).
    pub fn forget_shadow_masks(&mut self) {
        let screen = self.targets.as_mut().map(|t| &mut t.masks);
        for masks in screen.into_iter().chain(&mut self.plane_masks) {
            masks.contents.fill([None; 4]);
        }
    }
}

/// How much of a frame's shadows some masks hold already.
#[derive(Clone, Copy, Debug)]
pub(super) struct Held {
    /// Every shadow (a frame would draw none).
    pub(super) all: bool,
    /// At least one (keeping the masks saves drawing it).
    pub(super) any: bool,
}

/// How much of the shadows of `plan` `masks` hold already.
pub(super) fn held_shadows(
    masks: &MaskSet,
    scene: &Scene,
    gpu: &GpuScene,
    plan: &FramePlan,
    preview: bool,
) -> Held {
    let wanted = wanted_contents(masks.contents.len(), scene, gpu, plan, preview);
    let channels = || {
        wanted
            .iter()
            .zip(&masks.contents)
            .flat_map(|(want, held)| want.iter().zip(held))
    };
    Held {
        all: plan.shadows.len() <= 4 * masks.contents.len()
            && channels().all(|(w, h)| w.is_none() || w == h),
        any: channels().any(|(w, h)| w.is_some() && w == h),
    }
}

/// What each channel of `layers` mask layers must hold for `plan`: the [`mask_key`] of
/// the shadow drawn into it, `None` where no shadow uses it (it is never read).
fn wanted_contents(
    layers: usize,
    scene: &Scene,
    gpu: &GpuScene,
    plan: &FramePlan,
    preview: bool,
) -> Vec<[Option<u64>; 4]> {
    let casters = caster_hash(scene, gpu, plan, preview);
    let mut wanted = vec![[None; 4]; layers];
    for shadow in &plan.shadows {
        if let Some(layer) = wanted.get_mut((shadow.slot / 4) as usize) {
            layer[(shadow.slot % 4) as usize] = Some(mask_key(casters, shadow));
        }
    }
    wanted
}

/// Decides, per layer of `masks`, what this frame must draw into it, and records the
/// channels' new contents (the frame draws what this returns).
pub(super) fn plan_mask_layers(
    masks: &mut MaskSet,
    scene: &Scene,
    gpu: &GpuScene,
    plan: &FramePlan,
    preview: bool,
) -> Vec<LayerWork> {
    let wanted = wanted_contents(masks.contents.len(), scene, gpu, plan, preview);
    wanted
        .into_iter()
        .zip(&mut masks.contents)
        .map(|(want, held)| {
            // Channels no shadow uses this frame are never read: they may keep
            // anything.
            let stale: Vec<u32> = (0..4u32)
                .filter(|&c| want[c as usize].is_some() && want[c as usize] != held[c as usize])
                .collect();
            let used = want.iter().filter(|w| w.is_some()).count();
            if stale.is_empty() {
                LayerWork::Keep
            } else if stale.len() == used {
                *held = want;
                LayerWork::Redraw
            } else {
                for &c in &stale {
                    held[c as usize] = want[c as usize];
                }
                LayerWork::Channels(stale)
            }
        })
        .collect()
}

/// What decides the content of a shadow's mask channel, hashed: the geometry drawn into
/// it (the uploaded scene, which primitives cast, their transforms, full or preview
/// geometry) and the shadow pass itself (the light's shadow matrix seen through the
/// camera or the plane's mask square, the plane). The masks' size is not in it: new
/// masks start unknown.
pub(super) fn mask_key(caster_hash: u64, shadow: &crate::plan::ShadowPlan) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    caster_hash.hash(&mut hasher);
    bytemuck::bytes_of(&shadow.uniform).hash(&mut hasher);
    hasher.finish()
}

/// The casting geometry of a frame, hashed (see [`mask_key`]): the opaque draws in
/// instance order, since the order they are drawn in (front to back from the camera)
/// does not change a mask.
pub(super) fn caster_hash(scene: &Scene, gpu: &GpuScene, plan: &FramePlan, preview: bool) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut casters: Vec<_> = plan.draws.iter().filter(|d| !d.blended).collect();
    casters.sort_by_key(|d| (d.instance, d.primitive));
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    (gpu.geometry_id, preview).hash(&mut hasher);
    for d in casters {
        let mesh = scene.instances.get(d.instance).map(|i| i.mesh);
        (d.instance, mesh, d.primitive).hash(&mut hasher);
        bytemuck::bytes_of(&d.uniform.world_from_local).hash(&mut hasher);
    }
    hasher.finish()
}

/// How one mask layer is brought up to date this frame.
pub(super) enum LayerWork {
    /// Every channel it needs is already there.
    Keep,
    /// Cleared, then every shadow in it drawn.
    Redraw,
    /// Loaded; these channels cleared and their shadows drawn again.
    Channels(Vec<u32>),
}

/// The shadow mask passes' pipelines (per channel) and their uniforms.
pub(super) struct MaskPipelines<'a> {
    pub(super) shadow: &'a [wgpu::RenderPipeline],
    pub(super) clear: &'a [wgpu::RenderPipeline],
    pub(super) group: &'a wgpu::BindGroup,
}

/// Shadow masks: one pass per layer of four lights, for the layers (and channels) whose
/// shadows are not already there from an earlier frame (`layer_work`).
pub(super) fn encode_shadow_masks(
    encoder: &mut wgpu::CommandEncoder,
    d: &Drawing<'_>,
    masks: &MaskSet,
    layer_work: &[LayerWork],
    pipelines: &MaskPipelines<'_>,
    detail: Detail,
) {
    for (layer, layer_view) in masks.layer_views.iter().enumerate() {
        let work = &layer_work[layer];
        if matches!(work, LayerWork::Keep) {
            continue;
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("phong shadow masks"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: layer_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: match work {
                        LayerWork::Channels(_) => wgpu::LoadOp::Load,
                        _ => wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    },
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let LayerWork::Channels(channels) = work {
            for &channel in channels {
                pass.set_pipeline(&pipelines.clear[channel as usize]);
                pass.draw(0..3, 0..1);
            }
        }
        for shadow in d.plan.shadows.iter().filter(|s| {
            s.slot / 4 == layer as u32
                && match work {
                    LayerWork::Channels(channels) => channels.contains(&(s.slot % 4)),
                    _ => true,
                }
        }) {
            pass.set_pipeline(&pipelines.shadow[(shadow.slot % 4) as usize]);
            pass.set_bind_group(
                0,
                pipelines.group,
                &[(shadow.slot as u64 * SHADOW_PASS_STRIDE) as u32],
            );
            for (k, draw) in d.plan.draws.iter().enumerate() {
                if draw.blended {
                    continue;
                }
                let Some((primitive, vertices)) = primitive_of(d.scene, d.gpu, draw) else {
                    continue;
                };
                pass.set_bind_group(1, d.draw_group, &[(k as u64 * DRAW_STRIDE) as u32]);
                let (indices, index_count) = primitive.indices_for(detail);
                pass.set_vertex_buffer(0, vertices.slice(..));
                pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..index_count, 0, 0..1);
            }
        }
    }
}
