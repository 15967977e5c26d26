//! The GPU side of the viewer: the device egui's painter owns, the renderer, the view's
//! texture, recovery from a lost device, drawing the view and saving it as a PNG.

use super::*;

pub(super) struct ViewTarget {
    pub(super) texture: wgpu::Texture,
    /// What the UI adds to its painter to show the texture.
    pub(super) paint: egui::PaintCallback,
    pub(super) size: (u32, u32),
    /// Where a frame that FXAA smooths into `texture` is drawn first (made when first
    /// needed: FXAA is the CPU adapters' anti-aliasing).
    pub(super) unsmoothed: Option<wgpu::Texture>,
}

/// What the render scene reflects: the edits, the soloed light and the pose.
pub(super) type Shown = (Edits, Option<usize>, PlaybackKey);

pub(super) struct Gpu {
    pub(super) ctx: GpuContext,
    pub(super) renderer: Renderer,
    pub(super) gpu_scene: Option<GpuScene>,
    pub(super) target: Option<ViewTarget>,
    /// The scene as last rendered and the edits, solo and pose it reflects (updated when
    /// they change).
    pub(super) render_scene: Option<(Scene, Shown)>,
    /// What the view texture shows, and how well: it is redrawn only when this changes
    /// or a preview is due for its full-quality redraw.
    pub(super) drawn: Option<(ViewKey, Quality)>,
}

/// The view's settings at full quality: the edits' and the anti-aliasing chosen (`--aa`,
/// then the View menu), with shadow masks on the plane, which an orbit keeps (screen-space
/// ones are drawn again at every camera move; docs/ACCURACY.md, "Shadow masks", times
/// both).
fn full_quality(state: &ViewerState, ui_state: &UiState) -> RenderSettings {
    RenderSettings {
        antialiasing: ui_state.antialiasing,
        shadow_masks: ShadowMasks::Plane,
        ..state.render_settings()
    }
}

impl App {
    /// Creates egui's painter for `window` and phong's renderer on its device (the scene
    /// is uploaded on the next frame), with a callback that flags the device's loss.
    pub(super) fn create_gpu(
        &mut self,
        window: &Arc<Window>,
    ) -> Result<egui_wgpu::winit::Painter, ViewerError> {
        let options = egui_wgpu::RendererOptions::default();
        let mut painter = pollster::block_on(egui_wgpu::winit::Painter::new(
            self.egui_ctx.clone(),
            egui_wgpu::WgpuConfiguration::default(),
            false,
            options,
        ));
        pollster::block_on(painter.set_window(egui::ViewportId::ROOT, Some(window.clone())))
            .map_err(|e| ViewerError::Window(e.to_string()))?;
        let render_state = painter
            .render_state()
            .ok_or_else(|| ViewerError::Window("the GPU surface has no device".to_owned()))?;
        let lost = self.device_lost.clone();
        render_state
            .device
            .set_device_lost_callback(move |reason, message| {
                if let Ok(mut slot) = lost.lock() {
                    *slot = Some(format!("{reason:?}: {message}"));
                }
            });
        let ctx = GpuContext::new(
            render_state.device.clone(),
            render_state.queue.clone(),
            &render_state.adapter,
            render_state.device.limits().max_texture_dimension_2d,
        );
        let renderer = Renderer::new(&ctx);
        let blit = ViewBlitPipeline::new(
            &render_state.device,
            render_state.target_format,
            options.msaa_samples.max(1),
        );
        render_state
            .renderer
            .write()
            .callback_resources
            .insert(blit);
        self.gpu = Some(Gpu {
            ctx,
            renderer,
            gpu_scene: None,
            target: None,
            render_scene: None,
            drawn: None,
        });
        Ok(painter)
    }

    /// After the device was lost: drops everything made on it and makes a new device,
    /// painter and renderer for the same window; the scene and the edits are kept and
    /// uploaded again. Returns whether it recovered.
    pub(super) fn recover_lost_device(&mut self) -> bool {
        let reason = match self.device_lost.lock() {
            Ok(mut slot) => slot.take(),
            Err(_) => None,
        };
        let Some(reason) = reason else {
            return true;
        };
        let Some(window) = self.window.clone() else {
            return false;
        };
        self.gpu = None;
        if let Some(mut old) = self.painter.take() {
            old.destroy();
        }
        // egui's textures (the font atlas) lived on the old device: a new context uploads
        // them whole. The viewer's own state is outside egui and is kept.
        let memory = self.egui_ctx.memory(Clone::clone);
        self.egui_ctx = egui::Context::default();
        self.egui_ctx.memory_mut(|m| *m = memory);
        match self.create_gpu(&window) {
            Ok(painter) => {
                self.egui_state = Some(self.egui_input(&window, &painter));
                self.painter = Some(painter);
                self.state.messages.push(format!(
                    "the GPU device was lost ({reason}); a new one was made and the scene uploaded again"
                ));
                eprintln!("phong view: GPU device lost ({reason}); recreated it");
                true
            }
            Err(e) => {
                self.state.report_error(format!(
                    "the GPU device was lost ({reason}) and cannot be recreated: {e}"
                ));
                false
            }
        }
    }

    /// Draws the 3D view into its texture at `size` pixels.
    pub(super) fn render_view(&mut self, size: (u32, u32)) {
        let Some(gpu) = &mut self.gpu else { return };
        let Some(painter) = &self.painter else { return };
        let Some(render_state) = painter.render_state() else {
            return;
        };
        let full_size = (
            size.0.clamp(1, gpu.ctx.max_texture_side),
            size.1.clamp(1, gpu.ctx.max_texture_side),
        );
        let key: ViewKey = (
            self.state.edits.clone(),
            self.state.solo,
            self.state.camera,
            full_size,
            self.state.playback.key(),
            self.ui_state.antialiasing,
        );
        let now = Instant::now();
        let pointer_down = self.egui_ctx.input(|i| i.pointer.any_down());
        let Some(quality) = choose_quality(
            gpu.drawn.as_ref(),
            &key,
            self.last_view_change,
            now,
            pointer_down
                || self.state.playback.playing
                || self.options.orbit_each_frame.is_some()
                || self.options.move_light_each_frame.is_some(),
            !self.options.no_previews,
        ) else {
            // Nothing the view shows has changed: keep the texture.
            return;
        };
        if gpu.drawn.as_ref().is_none_or(|(k, _)| *k != key) {
            self.last_view_change = Some(now);
        }
        self.refine_at = (quality == Quality::Preview).then(|| now + PREVIEW_HOLD);
        let size = match quality {
            Quality::Full => full_size,
            Quality::Preview => (
                ((full_size.0 as f32 * self.preview_scale).round() as u32).max(1),
                ((full_size.1 as f32 * self.preview_scale).round() as u32).max(1),
            ),
        };
        if gpu.target.as_ref().is_none_or(|t| t.size != size) {
            let renderer = render_state.renderer.read();
            let Some(blit) = renderer.callback_resources.get::<ViewBlitPipeline>() else {
                return;
            };
            let extra_format = blit.extra_view_format();
            // Drawn into, shown by egui, copied for screenshots.
            let texture = phong_render::snapshot::color_texture(
                &gpu.ctx,
                "phong view",
                size,
                wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
                extra_format.as_slice(),
            );
            let paint = blit.callback(&gpu.ctx.device, &texture);
            gpu.target = Some(ViewTarget {
                texture,
                paint,
                size,
                unsmoothed: None,
            });
        }
        if gpu.gpu_scene.is_none() {
            match gpu.renderer.upload(&gpu.ctx, &self.state.scene) {
                Ok(mut s) => {
                    s.add_preview_lod(&gpu.ctx, &self.state.scene, &self.preview_lod);
                    gpu.gpu_scene = Some(s);
                }
                Err(e) => {
                    self.state
                        .messages
                        .push(format!("cannot show this scene: {e}"));
                    return;
                }
            }
        }
        let shown = (
            self.state.edits.clone(),
            self.state.solo,
            self.state.playback.key(),
        );
        // What changed: `Some(true)` when the pose did too (or the scene is new), so
        // that an edit alone (a light dragged) does not deform the meshes again.
        let changed = match &mut gpu.render_scene {
            None => {
                gpu.render_scene = Some((self.state.edited_scene(), shown));
                Some(true)
            }
            Some((scene, drawn)) if *drawn != shown => {
                let pose_changed = drawn.2 != shown.2;
                self.state.apply_edits(scene);
                *drawn = shown;
                Some(pose_changed)
            }
            Some(_) => None,
        };
        if let Some(pose_changed) = changed
            && let (Some((scene, _)), Some(gpu_scene)) = (&mut gpu.render_scene, &mut gpu.gpu_scene)
        {
            // Posed after the edits: what the animation moves follows it, except the
            // lights and materials an edit overrides.
            let pose = self.state.playback.pose(scene);
            self.state.apply_overrides(scene);
            self.state.apply_solo(scene);
            if let Some(pose) = pose
                && pose_changed
                && scene.deforms()
            {
                gpu_scene.set_deformed(&gpu.ctx, scene, &scene.deformed(&pose));
            }
        }
        let (Some(target), Some(gpu_scene), Some((scene, _))) =
            (&mut gpu.target, &gpu.gpu_scene, &gpu.render_scene)
        else {
            return;
        };
        let view = match self.state.view(size) {
            Ok(v) => v,
            Err(e) => {
                self.state.messages.push(e.to_string());
                crate::layout::frame_all(&mut self.state);
                return;
            }
        };
        gpu.drawn = Some((key, quality));
        self.view_draws[usize::from(quality == Quality::Full)] += 1;
        let mut settings = full_quality(&self.state, &self.ui_state);
        if quality == Quality::Preview {
            // The full-quality frame's plane-space masks while only the camera moves;
            // else screen-space masks of the simplified geometry at the preview's size,
            // cheaper to draw again while a light is dragged.
            settings.antialiasing = AntiAliasing::None;
            settings.preview_geometry = true;
            settings.shadow_masks = ShadowMasks::PlaneWhereKept;
        }
        match phong_render::snapshot::render_antialiased(
            &gpu.ctx,
            &mut gpu.renderer,
            gpu_scene,
            scene,
            &view,
            &settings,
            &target.texture,
            &mut target.unsmoothed,
        ) {
            Ok(report) => self.state.frame_warnings = report.warnings,
            Err(e) => self.state.report_error(format!("cannot render: {e}")),
        }
        if let Err(e) = gpu.ctx.take_errors() {
            self.state.report_error(e.to_string());
        }
    }

    /// Saves a PNG of the view: at the view's size from its texture, or at `size` through
    /// the same offscreen path as `phong snapshot`.
    pub(super) fn snapshot(&mut self, size: Option<(u32, u32)>) {
        let Some(gpu) = &mut self.gpu else { return };
        // A preview on screen is not what a snapshot shows: render it at full quality.
        let size = match (size, &gpu.drawn) {
            (None, Some(((_, _, _, full, _, _), Quality::Preview))) => Some(*full),
            (size, _) => size,
        };
        let rendered = match size {
            None => gpu.target.as_ref().map(|t| {
                phong_render::snapshot::read_back(&gpu.ctx, &t.texture, t.size.0, t.size.1)
            }),
            Some(size) => match (&gpu.gpu_scene, &gpu.render_scene) {
                (Some(gpu_scene), Some((scene, _))) => Some(
                    self.state
                        .view(size)
                        .and_then(|view| {
                            phong_render::snapshot::render_to_texture(
                                &gpu.ctx,
                                &mut gpu.renderer,
                                gpu_scene,
                                scene,
                                &view,
                                &full_quality(&self.state, &self.ui_state),
                                size,
                            )
                        })
                        .and_then(|(texture, _)| {
                            phong_render::snapshot::read_back(&gpu.ctx, &texture, size.0, size.1)
                        }),
                ),
                _ => None,
            },
        };
        // The renderer's targets may have been resized: redraw the view next frame.
        gpu.drawn = None;
        let Some(rendered) = rendered else { return };
        match rendered {
            Ok(image) => {
                let path = (1..)
                    .map(|k| PathBuf::from(format!("phong-snapshot-{k:03}.png")))
                    .find(|p| !p.exists())
                    .unwrap_or_else(|| PathBuf::from("phong-snapshot.png"));
                match write_png(&image, &path, &self.state.files_read, false) {
                    Ok(()) => {
                        let absolute = std::path::absolute(&path).unwrap_or(path);
                        self.state
                            .messages
                            .push(format!("saved {}", absolute.display()));
                    }
                    Err(e) => self.state.report_error(format!("snapshot not saved: {e}")),
                }
            }
            Err(e) => self.state.report_error(format!("snapshot failed: {e}")),
        }
    }
}
