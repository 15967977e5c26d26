//! The winit application: a window, egui through egui-winit and egui-wgpu, and the 3D
//! view drawn by phong-render into a texture shown inside the layout (the same
//! `Renderer::render` as `phong snapshot`). Files load off the UI thread.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;

use phong_render::lod::{PreviewLod, preview_lod};
use phong_render::upload::GpuScene;
use phong_render::{GpuContext, Renderer};
use phong_scene::Scene;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::layout::{Action, FrameInfo, UiState};
use crate::state::{Edits, ViewCamera, ViewerState};
use crate::view_blit::ViewBlitPipeline;

/// What can stop the viewer.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    /// No window system (no display, no X server).
    #[error("cannot open a window: {0}")]
    EventLoop(#[from] winit::error::EventLoopError),
    /// The window or its GPU surface could not be created.
    #[error("cannot create the window: {0}")]
    Window(String),
    /// A rendering error outside the user's control.
    #[error(transparent)]
    Render(#[from] phong_render::RenderError),
    /// The screenshot could not be written.
    #[error("cannot write the screenshot {path}: {reason}")]
    Screenshot {
        /// Where.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// How `phong view` was started.
#[derive(Clone, Debug, Default)]
pub struct ViewerOptions {
    /// The scene to open (`None`: the bundled default scene).
    pub file: Option<PathBuf>,
    /// Render this many frames (after the scene has loaded), then exit.
    pub frames: Option<u32>,
    /// With `frames`: save the window's content here before exiting.
    pub screenshot: Option<PathBuf>,
    /// Initial window size in logical pixels.
    pub size: (u32, u32),
    /// For tests of the recovery: destroy the GPU device at this frame after the load,
    /// as a driver reset would.
    pub lose_device_at_frame: Option<u32>,
    /// For tests of zero-size windows: at this frame after the load, deliver a resize to
    /// 0x0 (as a minimised window gets on some systems), then after some skipped redraws
    /// the window's real size again.
    pub zero_size_at_frame: Option<u32>,
    /// For measurements of interactive frame rates: turn the orbit camera by this many
    /// degrees every frame after the load (as a mouse drag would), so that every frame
    /// redraws the view.
    pub orbit_each_frame: Option<f32>,
    /// For measurements of interactive frame rates while a light is dragged: turn the
    /// first light by this many degrees about the vertical axis through the scene's
    /// centre every frame after the load (its shadow moves; the others stay).
    pub move_light_each_frame: Option<f32>,
    /// Draw the view at full quality also while it changes (no previews).
    pub no_previews: bool,
}

/// Redraw requests a simulated zero-size window skips before its size comes back.
const ZERO_SIZE_REDRAWS: u32 = 5;

/// Opens the viewer and runs until the window closes.
pub fn run(options: ViewerOptions) -> Result<(), ViewerError> {
    let event_loop = EventLoop::new()?;
    event_loop.set_control_flow(ControlFlow::Wait);
    let mut app = App::new(options);
    event_loop.run_app(&mut app)?;
    app.save_layout_if_changed(true);
    if app.options.frames.is_some() && !app.frame_times.is_empty() {
        let mut times = app.frame_times.clone();
        times.sort_by(f32::total_cmp);
        eprintln!(
            "rendered {} frames: median {:.1} ms, fastest {:.1} ms, slowest {:.1} ms \
             (previews now at {:.0} % of the view's width and height; \
             3D view redrawn {} times as a preview, {} at full quality)",
            times.len(),
            times[times.len() / 2],
            times[0],
            times[times.len() - 1],
            app.preview_scale * 100.0,
            app.view_draws[0],
            app.view_draws[1]
        );
    }
    app.result
}

/// A loaded scene, the simplified geometry of its previews and the import's warnings.
type LoadResult = Result<(Scene, PreviewLod, Vec<String>), String>;

struct ViewTarget {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    /// What the UI adds to its painter to show the texture.
    paint: egui::PaintCallback,
    size: (u32, u32),
}

struct Gpu {
    ctx: GpuContext,
    renderer: Renderer,
    gpu_scene: Option<GpuScene>,
    target: Option<ViewTarget>,
    /// The scene as last rendered and the edits it reflects (rebuilt when they change).
    render_scene: Option<(Scene, Edits)>,
    /// What the view texture shows, and how well: it is redrawn only when this changes
    /// or a preview is due for its full-quality redraw.
    drawn: Option<(ViewKey, Quality)>,
}

struct App {
    options: ViewerOptions,
    egui_ctx: egui::Context,
    window: Option<Arc<Window>>,
    painter: Option<egui_wgpu::winit::Painter>,
    egui_state: Option<egui_winit::State>,
    gpu: Option<Gpu>,
    state: ViewerState,
    ui_state: UiState,
    loader: Option<(String, Receiver<LoadResult>)>,
    /// The simplified geometry previews of the current scene draw.
    preview_lod: PreviewLod,
    /// Previews' resolution as a fraction of the view's in each direction, adapted to
    /// the frame time (see [`next_preview_scale`]).
    preview_scale: f32,
    loaded_once: bool,
    view_rect: egui::Rect,
    frames_after_load: u32,
    screenshot: Option<Receiver<Arc<egui::ColorImage>>>,
    frame_ms: f32,
    /// Frame times since the scene loaded (reported on exit with --frames).
    frame_times: Vec<f32>,
    /// Where this scene's unsaved edits are autosaved (`None`: no state folder).
    autosave_file: Option<PathBuf>,
    /// The edits last autosaved, and when.
    autosaved: Option<(Edits, Instant)>,
    /// Set by wgpu's device-lost callback: why the device was lost.
    device_lost: Arc<std::sync::Mutex<Option<String>>>,
    /// The window's size as last reported by winit (zero: nothing is drawn).
    window_size: winit::dpi::PhysicalSize<u32>,
    /// When what the view shows last changed (previews are drawn while it keeps changing).
    last_view_change: Option<Instant>,
    /// When the preview on screen is due for its full-quality redraw.
    refine_at: Option<Instant>,
    /// How often the 3D view was drawn as a preview and at full quality (reported on exit
    /// with --frames).
    view_draws: [u32; 2],
    /// While a simulated zero-size window lasts: redraws left to skip.
    zero_size_redraws_left: Option<u32>,
    /// Messages already echoed to standard error (with --frames).
    messages_echoed: usize,
    /// The settings file written to (`None`: no config folder, or a script run with
    /// --frames, which reads the user's settings but never changes them).
    settings_file: Option<PathBuf>,
    /// egui's memory as last saved to the settings (saved again when it changes).
    saved_layout: Option<String>,
    /// When the layout was last compared with the saved one.
    layout_checked: Instant,
    /// The native file dialog's answer, while it shows.
    file_dialog: Option<Receiver<Option<PathBuf>>>,
    result: Result<(), ViewerError>,
}

/// What the view texture shows: the edits, the camera and the view's size in pixels.
type ViewKey = (Edits, ViewCamera, (u32, u32));

/// How the 3D view is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Quality {
    /// While the view keeps changing (a drag, a zoom, a slider): half the resolution in
    /// each direction and no multisampling, so that interaction stays responsive.
    Preview,
    /// Full resolution with multisampling: the view at rest, and every snapshot.
    Full,
}

/// How long the view must stay unchanged before a preview is redrawn at full quality;
/// also how close two changes must follow each other for the second to be a preview.
const PREVIEW_HOLD: std::time::Duration = std::time::Duration::from_millis(300);

/// Whether and how to redraw the view showing `key`, given what is drawn, when the view
/// last changed and whether the user is interacting (a button held down): `None` keeps
/// the texture. A change right after another, or during an interaction, is drawn as a
/// preview; a lone change (a click, a typed value) at full quality at once; a preview is
/// redrawn at full quality once the view has rested for [`PREVIEW_HOLD`].
fn choose_quality(
    drawn: Option<&(ViewKey, Quality)>,
    key: &ViewKey,
    last_change: Option<Instant>,
    now: Instant,
    interacting: bool,
    previews: bool,
) -> Option<Quality> {
    if !previews {
        return match drawn {
            Some((k, Quality::Full)) if k == key => None,
            _ => Some(Quality::Full),
        };
    }
    let recent = last_change.is_some_and(|t| now.saturating_duration_since(t) < PREVIEW_HOLD);
    match drawn {
        Some((k, quality)) if k == key => {
            (*quality == Quality::Preview && !interacting && !recent).then_some(Quality::Full)
        }
        Some(_) if interacting || recent => Some(Quality::Preview),
        _ => Some(Quality::Full),
    }
}

/// The frame time previews aim for: 20 frames per second with some margin.
const PREVIEW_TARGET_MS: f32 = 45.0;

/// The largest and smallest preview resolutions, as a fraction of the view's in each
/// direction.
const PREVIEW_SCALES: std::ops::RangeInclusive<f32> = 0.25..=0.5;

/// The preview resolution for the next preview after one at `scale` took a frame of
/// `frame_ms`: smaller after a frame slower than [`PREVIEW_TARGET_MS`], larger after
/// one well under it (the gap between the two keeps it from see-sawing), within
/// [`PREVIEW_SCALES`].
fn next_preview_scale(scale: f32, frame_ms: f32) -> f32 {
    const STEP: f32 = 0.85;
    let next = if frame_ms > PREVIEW_TARGET_MS {
        scale * STEP
    } else if frame_ms < 0.6 * PREVIEW_TARGET_MS {
        scale / STEP
    } else {
        scale
    };
    next.clamp(*PREVIEW_SCALES.start(), *PREVIEW_SCALES.end())
}

/// Least time between two autosaves.
const AUTOSAVE_INTERVAL: std::time::Duration = std::time::Duration::from_secs(1);

/// The bundled default scene (`assets/scenes/default.gltf`), built in so that plain
/// `phong` opens it from any folder.
pub const DEFAULT_SCENE: &[u8] = include_bytes!("../../../assets/scenes/default.gltf");

/// The name the default scene is shown under.
pub const DEFAULT_SCENE_NAME: &str = "(bundled default scene)";

/// Loads a glTF or phong scene JSON file and simplifies its geometry for previews (on
/// the loader thread).
fn load(path: &Path) -> LoadResult {
    if path == Path::new(DEFAULT_SCENE_NAME) {
        let import =
            phong_gltf::import_slice(DEFAULT_SCENE, None, &phong_gltf::ImportOptions::default())
                .map_err(|e| format!("the bundled scene does not load: {e}"))?;
        let lod = preview_lod(&import.scene);
        return Ok((import.scene, lod, import.report.warnings));
    }
    let import = phong_gltf::open_scene(path, &phong_gltf::ImportOptions::default())
        .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
    let lod = preview_lod(&import.scene);
    Ok((import.scene, lod, import.report.warnings))
}

impl App {
    fn new(options: ViewerOptions) -> Self {
        let mut app = Self {
            egui_ctx: egui::Context::default(),
            window: None,
            painter: None,
            egui_state: None,
            gpu: None,
            state: ViewerState::new(Scene::empty(), None),
            ui_state: UiState::default(),
            loader: None,
            preview_lod: PreviewLod::default(),
            preview_scale: *PREVIEW_SCALES.end(),
            loaded_once: false,
            view_rect: egui::Rect::NOTHING,
            frames_after_load: 0,
            screenshot: None,
            frame_ms: 0.0,
            frame_times: Vec::new(),
            autosave_file: None,
            autosaved: None,
            device_lost: Arc::default(),
            window_size: winit::dpi::PhysicalSize::new(0, 0),
            zero_size_redraws_left: None,
            last_view_change: None,
            refine_at: None,
            view_draws: [0; 2],
            messages_echoed: 0,
            settings_file: None,
            saved_layout: None,
            layout_checked: Instant::now(),
            file_dialog: None,
            result: Ok(()),
            options,
        };
        app.state.messages.clear();
        app.load_settings();
        let file = app
            .options
            .file
            .clone()
            .unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE_NAME));
        app.open(file);
        app
    }

    fn open(&mut self, path: PathBuf) {
        let (sender, receiver) = channel();
        let name = path.display().to_string();
        let thread_path = path.clone();
        std::thread::spawn(move || {
            let result = std::panic::catch_unwind(|| load(&thread_path)).unwrap_or_else(|_| {
                Err(format!(
                    "loading {} failed unexpectedly",
                    thread_path.display()
                ))
            });
            let _ = sender.send(result);
        });
        self.ui_state.open_path = name.clone();
        self.loader = Some((name, receiver));
    }

    /// Takes a finished load: a new scene replaces the current one; a failure keeps it
    /// and says why.
    fn poll_loader(&mut self) {
        let Some((name, receiver)) = &self.loader else {
            return;
        };
        let Ok(result) = receiver.try_recv() else {
            return;
        };
        let path = PathBuf::from(name);
        self.loader = None;
        self.loaded_once = true;
        match result {
            Ok((scene, lod, warnings)) => {
                self.preview_lod = lod;
                let mut state = ViewerState::new(scene, Some(path.clone()));
                state
                    .messages
                    .extend(warnings.into_iter().map(|w| format!("warning: {w}")));
                state.messages.push(format!("opened {}", path.display()));
                self.state = state;
                self.messages_echoed = 0;
                let scene_path = (path != Path::new(DEFAULT_SCENE_NAME)).then_some(path.as_path());
                self.autosave_file =
                    crate::autosave::folder().map(|f| crate::autosave::file_in(&f, scene_path));
                self.autosaved = None;
                self.ui_state.restore_offer = self
                    .autosave_file
                    .clone()
                    .filter(|f| f.exists() && self.options.frames.is_none());
                if path != Path::new(DEFAULT_SCENE_NAME) {
                    let absolute = std::path::absolute(&path).unwrap_or_else(|_| path.clone());
                    let mut settings = self.settings();
                    settings.remember(&absolute);
                    self.ui_state.recent = settings.recent;
                    self.save_settings();
                }
                self.ui_state.save_path = path.with_extension("phong.json").display().to_string();
                if let Some(gpu) = &mut self.gpu {
                    gpu.gpu_scene = None;
                    gpu.render_scene = None;
                    gpu.drawn = None;
                }
            }
            Err(e) => self.state.messages.push(e),
        }
    }

    fn init_window(&mut self, event_loop: &ActiveEventLoop) -> Result<(), ViewerError> {
        let (w, h) = self.options.size;
        let attributes = Window::default_attributes()
            .with_title("phong")
            .with_inner_size(winit::dpi::LogicalSize::new(w.max(320), h.max(240)));
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| ViewerError::Window(e.to_string()))?,
        );
        let painter = self.create_gpu(&window)?;
        self.window_size = window.inner_size();
        self.egui_state = Some(self.egui_input(&window, &painter));
        self.painter = Some(painter);
        self.window = Some(window);
        Ok(())
    }

    /// egui's winit input state for `window`, on the current egui context.
    fn egui_input(
        &self,
        window: &Window,
        painter: &egui_wgpu::winit::Painter,
    ) -> egui_winit::State {
        egui_winit::State::new(
            self.egui_ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            painter.max_texture_side(),
        )
    }

    /// Creates egui's painter for `window` and phong's renderer on its device (the scene
    /// is uploaded on the next frame), with a callback that flags the device's loss.
    fn create_gpu(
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
    fn recover_lost_device(&mut self) -> bool {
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
                self.state.messages.push(format!(
                    "the GPU device was lost ({reason}) and cannot be recreated: {e}"
                ));
                false
            }
        }
    }

    /// Draws the 3D view into its texture at `size` pixels.
    fn render_view(&mut self, size: (u32, u32)) {
        let Some(gpu) = &mut self.gpu else { return };
        let Some(painter) = &self.painter else { return };
        let Some(render_state) = painter.render_state() else {
            return;
        };
        let full_size = (
            size.0.clamp(1, gpu.ctx.max_texture_side),
            size.1.clamp(1, gpu.ctx.max_texture_side),
        );
        let key: ViewKey = (self.state.edits.clone(), self.state.camera, full_size);
        let now = Instant::now();
        let pointer_down = self.egui_ctx.input(|i| i.pointer.any_down());
        let Some(quality) = choose_quality(
            gpu.drawn.as_ref(),
            &key,
            self.last_view_change,
            now,
            pointer_down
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
            let texture = gpu.ctx.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("phong view"),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: phong_render::COLOR_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: extra_format.as_slice(),
            });
            let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
            let paint = blit.callback(&gpu.ctx.device, &texture);
            gpu.target = Some(ViewTarget {
                texture,
                view,
                paint,
                size,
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
        match &mut gpu.render_scene {
            None => gpu.render_scene = Some((self.state.edited_scene(), self.state.edits.clone())),
            Some((scene, edits)) if *edits != self.state.edits => {
                self.state.apply_edits(scene);
                edits.clone_from(&self.state.edits);
            }
            Some(_) => {}
        }
        let (Some(target), Some(gpu_scene), Some((scene, _))) =
            (&gpu.target, &gpu.gpu_scene, &gpu.render_scene)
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
        let mut settings = self.state.render_settings();
        if quality == Quality::Preview {
            settings.msaa = false;
            settings.preview_geometry = true;
        }
        match gpu.renderer.render(
            &gpu.ctx,
            scene,
            gpu_scene,
            &view,
            &settings,
            &target.view,
            size.0,
            size.1,
        ) {
            Ok(report) => self.state.frame_warnings = report.warnings,
            Err(e) => self.state.messages.push(format!("cannot render: {e}")),
        }
        if let Err(e) = gpu.ctx.take_errors() {
            self.state.messages.push(e.to_string());
        }
    }

    /// Saves a PNG of the view: at the view's size from its texture, or at `size` through
    /// the same offscreen path as `phong snapshot`.
    fn snapshot(&mut self, size: Option<(u32, u32)>) {
        let Some(gpu) = &mut self.gpu else { return };
        // A preview on screen is not what a snapshot shows: render it at full quality.
        let size = match (size, &gpu.drawn) {
            (None, Some(((_, _, full), Quality::Preview))) => Some(*full),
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
                                &self.state.render_settings(),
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
                let message = match write_png(&image, &path, self.state.path.as_deref(), false) {
                    Ok(()) => format!("saved {}", path.display()),
                    Err(e) => e,
                };
                self.state.messages.push(message);
            }
            Err(e) => self.state.messages.push(format!("snapshot failed: {e}")),
        }
    }

    fn save(&mut self, path: &Path, gltf: bool) {
        let output = if gltf {
            path.with_extension("gltf")
        } else {
            path.to_path_buf()
        };
        let scene = self.state.edited_scene();
        let input = self.state.path.clone().unwrap_or_default();
        match phong_convert::convert(&scene, &input, &output, self.ui_state.overwrite) {
            Ok(files) => {
                self.state.dirty = false;
                self.forget_autosave();
                self.state.messages.push(format!(
                    "saved {}",
                    files
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
            }
            Err(e) => self.state.messages.push(format!("not saved: {e}")),
        }
    }

    /// Removes this scene's autosave (its edits were saved or knowingly dropped).
    fn forget_autosave(&mut self) {
        if let Some(file) = &self.autosave_file {
            crate::autosave::remove(file);
        }
        self.autosaved = None;
    }

    /// Writes the unsaved edits to the autosave file when they changed since the last
    /// autosave, at most once per [`AUTOSAVE_INTERVAL`]; otherwise wakes the event loop
    /// when the next one is due.
    fn autosave_tick(&mut self, event_loop: &ActiveEventLoop) {
        let Some(file) = self.autosave_file.clone() else {
            return;
        };
        let pending = self.state.dirty
            && self
                .autosaved
                .as_ref()
                .is_none_or(|(edits, _)| edits != &self.state.edits);
        if !pending {
            return;
        }
        let due = self
            .autosaved
            .as_ref()
            .map_or(Instant::now(), |(_, at)| *at + AUTOSAVE_INTERVAL);
        if Instant::now() < due {
            event_loop.set_control_flow(ControlFlow::WaitUntil(due));
            return;
        }
        event_loop.set_control_flow(ControlFlow::Wait);
        if let Err(e) = crate::autosave::write(&file, &self.state.edits) {
            self.state.messages.push(format!("autosave failed: {e}"));
            // Do not retry every frame: the next change tries again.
        }
        self.autosaved = Some((self.state.edits.clone(), Instant::now()));
    }

    fn restore_autosave(&mut self) {
        let Some(file) = self.autosave_file.clone() else {
            return;
        };
        match crate::autosave::read(&file, &self.state.scene) {
            Ok(edits) => {
                self.state.edit(|e| *e = edits);
                self.state.messages.push(format!(
                    "restored the edits autosaved in {}",
                    file.display()
                ));
            }
            Err(e) => self
                .state
                .messages
                .push(format!("the autosaved edits cannot be restored: {e}")),
        }
    }

    /// Reads the recent files and the layout. A script run (--frames) reads them, so that
    /// its screenshot shows the user's layout, but never changes them.
    fn load_settings(&mut self) {
        let Some(file) = crate::settings::file() else {
            return;
        };
        let (settings, warning) = crate::settings::load(&file);
        if let Some(w) = warning {
            self.state.messages.push(format!("warning: {w}"));
        }
        match settings.memory() {
            Some(Ok(memory)) => {
                self.saved_layout.clone_from(&settings.layout);
                self.egui_ctx.memory_mut(|m| *m = memory);
            }
            Some(Err(e)) => self
                .state
                .messages
                .push(format!("warning: {e}; the default layout is used")),
            None => {}
        }
        self.ui_state.recent = settings.recent;
        if self.options.frames.is_none() {
            self.settings_file = Some(file);
        }
    }

    /// The settings as they are now: the recent files and egui's memory.
    fn settings(&self) -> crate::settings::Settings {
        crate::settings::Settings {
            recent: self.ui_state.recent.clone(),
            ..crate::settings::Settings::default()
        }
        .with_layout(&self.egui_ctx.memory(Clone::clone))
    }

    /// Writes the settings (atomically); a failure is said once in the status bar.
    fn save_settings(&mut self) {
        let Some(file) = self.settings_file.clone() else {
            return;
        };
        let settings = self.settings();
        self.saved_layout.clone_from(&settings.layout);
        if let Err(e) = crate::settings::save(&file, &settings) {
            self.state
                .messages
                .push(format!("the settings cannot be saved: {e}"));
            self.settings_file = None;
        }
    }

    /// Saves the settings when the layout changed: checked at most once per
    /// [`AUTOSAVE_INTERVAL`] and when no button is down (a panel being resized is saved
    /// once, at the end), and on exit.
    fn save_layout_if_changed(&mut self, exiting: bool) {
        if self.settings_file.is_none() {
            return;
        }
        if !exiting
            && (self.layout_checked.elapsed() < AUTOSAVE_INTERVAL
                || self.egui_ctx.input(|i| i.pointer.any_down()))
        {
            return;
        }
        self.layout_checked = Instant::now();
        let now = self.egui_ctx.memory(|m| ron::to_string(m).ok());
        if now != self.saved_layout {
            self.save_settings();
        }
    }

    /// Shows the native file dialog (the desktop's, through the XDG portal on Linux) on
    /// its own thread; its answer is taken by [`Self::poll_file_dialog`].
    fn pick_file(&mut self) {
        if self.file_dialog.is_some() {
            return;
        }
        #[cfg(all(unix, not(target_os = "macos")))]
        if std::env::var_os("DBUS_SESSION_BUS_ADDRESS").is_none() {
            self.state.messages.push(
                "no file dialog: there is no desktop session (D-Bus); type the path in File > open"
                    .to_owned(),
            );
            return;
        }
        let folder = self
            .state
            .path
            .as_deref()
            .and_then(Path::parent)
            .map(Path::to_path_buf);
        let (sender, receiver) = channel();
        std::thread::spawn(move || {
            let mut dialog = rfd::FileDialog::new()
                .set_title("Open a scene")
                .add_filter("glTF and phong scenes", &["gltf", "glb", "json"])
                .add_filter("all files", &["*"]);
            if let Some(folder) = folder {
                dialog = dialog.set_directory(folder);
            }
            let _ = sender.send(dialog.pick_file());
        });
        self.file_dialog = Some(receiver);
    }

    /// Takes the file dialog's answer: a picked file opens (asking first if that drops
    /// unsaved edits); a cancelled dialog changes nothing.
    fn poll_file_dialog(&mut self) {
        let Some(receiver) = &self.file_dialog else {
            return;
        };
        let answer = match receiver.try_recv() {
            Ok(answer) => answer,
            Err(std::sync::mpsc::TryRecvError::Empty) => return,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                self.state
                    .messages
                    .push("the file dialog failed; type the path in File > open".to_owned());
                None
            }
        };
        self.file_dialog = None;
        if let Some(path) = answer {
            self.open_asking(path);
        }
    }

    /// In script mode (--frames), copies the UI's new messages to standard error, so
    /// that scripts and tests see what the user would read in the status bar.
    fn echo_messages(&mut self) {
        if self.options.frames.is_none() {
            return;
        }
        for message in self.state.messages.iter().skip(self.messages_echoed) {
            eprintln!("phong view: {message}");
        }
        self.messages_echoed = self.state.messages.len();
    }

    /// Opens `path`, first asking when that would drop unsaved edits.
    fn open_asking(&mut self, path: PathBuf) {
        if self.state.dirty && self.options.frames.is_none() {
            self.ui_state.confirm_open = Some(path);
        } else {
            self.open(path);
        }
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        self.poll_loader();
        self.poll_file_dialog();
        if let Some(degrees) = self.options.orbit_each_frame
            && self.loaded_once
            && self.loader.is_none()
            && let ViewCamera::Orbit { orbit, .. } = &mut self.state.camera
        {
            orbit.yaw_deg += degrees;
        }
        if let Some(degrees) = self.options.move_light_each_frame
            && self.loaded_once
            && self.loader.is_none()
        {
            let centre = self.state.scene.bounds.center();
            if let Some(light) = self.state.edits.lights.first_mut() {
                let turn = glam::Quat::from_rotation_y(degrees.to_radians());
                let p = light.gl.position;
                let moved = if p.w == 0.0 {
                    turn * p.truncate()
                } else {
                    centre + turn * (p.truncate() / p.w - centre)
                };
                light.gl.position = moved.extend(if p.w == 0.0 { 0.0 } else { 1.0 });
            }
        }
        if let (Some(n), Some(gpu)) = (self.options.lose_device_at_frame, &self.gpu)
            && self.frames_after_load == n
        {
            // Once: the counter moves on before the next frame.
            gpu.ctx.device.destroy();
            let _ = gpu.ctx.device.poll(wgpu::PollType::Poll);
        }
        if self.options.zero_size_at_frame == Some(self.frames_after_load)
            && self.zero_size_redraws_left.is_none()
            && let Some(window) = self.window.clone()
        {
            self.options.zero_size_at_frame = None;
            self.zero_size_redraws_left = Some(ZERO_SIZE_REDRAWS);
            self.window_event(
                event_loop,
                window.id(),
                WindowEvent::Resized(winit::dpi::PhysicalSize::new(0, 0)),
            );
            window.request_redraw();
            return;
        }
        if !self.recover_lost_device() {
            self.result = Err(ViewerError::Window(
                "the GPU device was lost and cannot be recreated".to_owned(),
            ));
            event_loop.exit();
            return;
        }
        let started = Instant::now();
        let (Some(window), Some(egui_state)) = (self.window.clone(), self.egui_state.as_mut())
        else {
            return;
        };
        let raw_input = egui_state.take_egui_input(&window);
        self.ui_state.picking_file = self.file_dialog.is_some();
        let ppp = self.egui_ctx.pixels_per_point();
        let size = (
            (self.view_rect.width() * ppp).round().max(1.0) as u32,
            (self.view_rect.height() * ppp).round().max(1.0) as u32,
        );
        let previews_before = self.view_draws[0];
        if self.view_rect.is_positive() {
            self.render_view(size);
        }
        let info = FrameInfo {
            view: self
                .gpu
                .as_ref()
                .and_then(|g| g.target.as_ref())
                .map(|t| t.paint.clone()),
            frame_ms: self.frame_ms,
            adapter: self
                .gpu
                .as_ref()
                .map(|g| g.ctx.adapter_description())
                .unwrap_or_default(),
            loading: self.loader.as_ref().map(|(name, _)| name.clone()),
        };
        let mut actions = Vec::new();
        let mut rect = self.view_rect;
        let state = &mut self.state;
        let ui_state = &mut self.ui_state;
        let mut full_output = self.egui_ctx.run_ui(raw_input, |ui| {
            let (a, r) = crate::layout::ui(ui, state, ui_state, &info);
            actions = a;
            rect = r;
        });
        self.view_rect = rect;
        if let Some(egui_state) = self.egui_state.as_mut() {
            egui_state
                .handle_platform_output(&window, std::mem::take(&mut full_output.platform_output));
        }
        for action in actions {
            match action {
                Action::Open(path) => self.open_asking(path),
                Action::OpenDiscarding(path) => {
                    self.forget_autosave();
                    self.open(path);
                }
                Action::RestoreAutosave => self.restore_autosave(),
                Action::DiscardAutosave => self.forget_autosave(),
                Action::PickFile => self.pick_file(),
                Action::SaveJson(path) => self.save(&path, false),
                Action::ExportGltf(path) => self.save(&path, true),
                Action::Snapshot => self.snapshot(None),
                Action::SnapshotAt(w, h) => self.snapshot(Some((w, h))),
                Action::QuitDiscarding => {
                    self.forget_autosave();
                    event_loop.exit();
                }
            }
        }
        // --frames N --screenshot: count frames once the scene is there.
        let mut capture = Vec::new();
        if self.loaded_once && self.loader.is_none() {
            self.frames_after_load += 1;
            if let Some(n) = self.options.frames
                && self.frames_after_load == n.max(2)
            {
                if self.options.screenshot.is_some() {
                    let (sender, receiver) = channel();
                    capture.push(egui::ScreenshotCallback::new(move |image| {
                        let _ = sender.send(image);
                    }));
                    self.screenshot = Some(receiver);
                } else {
                    event_loop.exit();
                }
            }
        }
        let clipped = self
            .egui_ctx
            .tessellate(full_output.shapes, full_output.pixels_per_point);
        // A device lost during this frame cannot be painted on (egui-wgpu would panic):
        // skip the paint, recover at the start of the next frame.
        let lost = self
            .device_lost
            .lock()
            .map(|l| l.is_some())
            .unwrap_or(false);
        if lost {
            // The textures go with the device; the new context uploads its own.
            full_output.textures_delta.clear();
            window.request_redraw();
        } else if let Some(painter) = self.painter.as_mut() {
            let background = crate::layout::background_colour(&self.egui_ctx);
            // The clear colour is written as it is: encoded for a linear target, linear
            // for an sRGB one (which encodes).
            let srgb_target = painter
                .render_state()
                .is_some_and(|r| r.target_format.is_srgb());
            let clear = if srgb_target {
                egui::Rgba::from(background).to_array()
            } else {
                background.to_normalized_gamma_f32()
            };
            painter.paint_and_update_textures(
                egui::ViewportId::ROOT,
                full_output.pixels_per_point,
                clear,
                &clipped,
                &mut full_output.textures_delta,
                capture,
                &window,
            );
        }
        // Frame time: from the start of the frame to its presentation (lavapipe finishes
        // the GPU work before presenting).
        self.frame_ms = started.elapsed().as_secs_f32() * 1000.0;
        if self.view_draws[0] > previews_before {
            self.preview_scale = next_preview_scale(self.preview_scale, self.frame_ms);
        }
        if self.loaded_once && self.loader.is_none() {
            self.frame_times.push(self.frame_ms);
        }
        if let Some(receiver) = &self.screenshot
            && let Ok(image) = receiver.recv_timeout(std::time::Duration::from_secs(10))
        {
            self.screenshot = None;
            if let Some(path) = self.options.screenshot.clone() {
                let [w, h] = image.size;
                let pixels: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
                match image::RgbaImage::from_raw(w as u32, h as u32, pixels) {
                    Some(rgba) => {
                        if let Err(reason) =
                            write_png(&rgba, &path, self.options.file.as_deref(), true)
                        {
                            self.result = Err(ViewerError::Screenshot { path, reason });
                        }
                    }
                    None => {
                        self.result = Err(ViewerError::Screenshot {
                            path,
                            reason: "the captured image does not match its size".to_owned(),
                        });
                    }
                }
            }
            event_loop.exit();
        }
        self.echo_messages();
        self.save_layout_if_changed(false);
        let repaint = self.loader.is_some()
            || self.options.frames.is_some()
            || full_output
                .viewport_output
                .get(&egui::ViewportId::ROOT)
                .is_some_and(|v| v.repaint_delay.is_zero());
        if repaint {
            window.request_redraw();
        }
    }
}

/// Encodes `image` as PNG and writes it atomically; never over `input`.
fn write_png(
    image: &image::RgbaImage,
    path: &Path,
    input: Option<&Path>,
    force: bool,
) -> Result<(), String> {
    let mut bytes = Vec::new();
    image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| e.to_string())?;
    let file = phong_convert::OutputFile {
        path: path.to_path_buf(),
        bytes,
    };
    phong_convert::write_all(&[file], input.unwrap_or(Path::new("")), force)
        .map_err(|e| e.to_string())
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_none()
            && let Err(e) = self.init_window(event_loop)
        {
            self.result = Err(e);
            event_loop.exit();
            return;
        }
        if let Some(w) = &self.window {
            w.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let (Some(window), Some(egui_state)) = (self.window.clone(), self.egui_state.as_mut())
        else {
            return;
        };
        let response = egui_state.on_window_event(&window, &event);
        match event {
            WindowEvent::CloseRequested => {
                if self.state.dirty && self.options.frames.is_none() {
                    self.ui_state.confirm_quit = true;
                } else {
                    event_loop.exit();
                }
            }
            WindowEvent::Resized(size) => {
                // A window resized to zero draws nothing until it has a size again.
                if size.width == 0 || size.height == 0 {
                    if self.window_size.width > 0 && self.window_size.height > 0 {
                        self.state
                            .messages
                            .push("the window has no area: drawing paused".to_owned());
                    }
                } else if self.window_size.width == 0 || self.window_size.height == 0 {
                    self.state.messages.push(format!(
                        "the window is {}x{} again: drawing resumed",
                        size.width, size.height
                    ));
                }
                self.window_size = size;
                if let (Some(painter), Some(w), Some(h)) = (
                    self.painter.as_mut(),
                    std::num::NonZeroU32::new(size.width),
                    std::num::NonZeroU32::new(size.height),
                ) {
                    painter.on_window_resized(egui::ViewportId::ROOT, w, h);
                }
            }
            WindowEvent::DroppedFile(path) => self.open_asking(path),
            // The window was destroyed under us (not closed through the window manager):
            // nothing more can be drawn or asked; the autosave keeps any unsaved edits.
            WindowEvent::Destroyed => {
                self.window = None;
                event_loop.exit();
                return;
            }
            WindowEvent::RedrawRequested => {
                let size = self.window_size;
                if size.width > 0 && size.height > 0 {
                    self.frame(event_loop);
                } else if let Some(left) = self.zero_size_redraws_left {
                    // The simulated zero-size window: skip some redraws, then give the
                    // window its real size back through the same event.
                    if left == 0 {
                        self.zero_size_redraws_left = None;
                        let real = window.inner_size();
                        self.window_event(event_loop, window.id(), WindowEvent::Resized(real));
                    } else {
                        self.zero_size_redraws_left = Some(left - 1);
                    }
                    window.request_redraw();
                }
                return;
            }
            _ => {}
        }
        if response.repaint {
            window.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        self.autosave_tick(event_loop);
        if let Some(due) = self.refine_at {
            // A preview is on screen: redraw it at full quality once the view rests.
            if Instant::now() >= due {
                self.refine_at = None;
                if let Some(w) = &self.window {
                    w.request_redraw();
                }
            } else {
                event_loop.set_control_flow(ControlFlow::WaitUntil(due));
            }
        }
        if self.file_dialog.is_some() {
            self.poll_file_dialog();
            if self.file_dialog.is_some() {
                // Look for the dialog's answer ten times a second, without spinning.
                event_loop.set_control_flow(ControlFlow::WaitUntil(
                    Instant::now() + std::time::Duration::from_millis(100),
                ));
            } else if let Some(w) = &self.window {
                w.request_redraw();
            }
        }
        if self.loader.is_some()
            && let Some(w) = &self.window
        {
            w.request_redraw();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(yaw: f32) -> ViewKey {
        let mut camera = ViewCamera::Orbit {
            orbit: phong_render::Orbit::default(),
            pan: glam::Vec3::ZERO,
        };
        if let ViewCamera::Orbit { orbit, .. } = &mut camera {
            orbit.yaw_deg = yaw;
        }
        let state = ViewerState::new(Scene::empty(), None);
        (state.edits, camera, (640, 360))
    }

    #[test]
    fn previews_shrink_when_slow_and_grow_back_when_fast_within_their_range() {
        let (smallest, largest) = (*PREVIEW_SCALES.start(), *PREVIEW_SCALES.end());
        let mut scale = largest;
        // Slow frames: down step by step to the smallest preview, and no further.
        let mut steps = 0;
        while scale > smallest {
            let next = next_preview_scale(scale, 2.0 * PREVIEW_TARGET_MS);
            assert!(next < scale);
            scale = next;
            steps += 1;
        }
        assert!(steps > 1, "more than one step from half to a quarter");
        assert_eq!(next_preview_scale(scale, 1000.0), smallest);
        // Frames near the target keep the scale.
        assert_eq!(next_preview_scale(0.4, PREVIEW_TARGET_MS), 0.4);
        assert_eq!(next_preview_scale(0.4, 0.7 * PREVIEW_TARGET_MS), 0.4);
        // Fast frames: back up to the largest, and no further.
        while scale < largest {
            let next = next_preview_scale(scale, 0.3 * PREVIEW_TARGET_MS);
            assert!(next > scale);
            scale = next;
        }
        assert_eq!(scale, largest);
        assert_eq!(next_preview_scale(scale, 1.0), largest);
    }

    #[test]
    fn lone_changes_are_full_quality_and_runs_of_changes_previews_until_the_view_rests() {
        let t0 = Instant::now();
        let ms = |n| t0 + std::time::Duration::from_millis(n);
        // The first frame, and a lone change after a rest: full quality at once.
        assert_eq!(
            choose_quality(None, &key(0.0), None, t0, false, true),
            Some(Quality::Full)
        );
        let drawn = (key(0.0), Quality::Full);
        assert_eq!(
            choose_quality(Some(&drawn), &key(0.0), Some(t0), ms(5), false, true),
            None
        );
        assert_eq!(
            choose_quality(Some(&drawn), &key(1.0), Some(t0), ms(1000), false, true),
            Some(Quality::Full)
        );
        // A change soon after another, or while a button is held: a preview.
        assert_eq!(
            choose_quality(Some(&drawn), &key(1.0), Some(t0), ms(50), false, true),
            Some(Quality::Preview)
        );
        assert_eq!(
            choose_quality(Some(&drawn), &key(1.0), Some(t0), ms(1000), true, true),
            Some(Quality::Preview)
        );
        // A preview is redrawn at full quality only once the view rested, button up.
        let preview = (key(1.0), Quality::Preview);
        assert_eq!(
            choose_quality(
                Some(&preview),
                &key(1.0),
                Some(ms(50)),
                ms(100),
                false,
                true
            ),
            None
        );
        assert_eq!(
            choose_quality(Some(&preview), &key(1.0), Some(ms(50)), ms(900), true, true),
            None
        );
        assert_eq!(
            choose_quality(
                Some(&preview),
                &key(1.0),
                Some(ms(50)),
                ms(400),
                false,
                true
            ),
            Some(Quality::Full)
        );
        // Without previews every change is full quality.
        assert_eq!(
            choose_quality(Some(&drawn), &key(2.0), Some(t0), ms(10), true, false),
            Some(Quality::Full)
        );
        assert_eq!(
            choose_quality(Some(&drawn), &key(0.0), Some(t0), ms(10), true, false),
            None
        );
    }
}
