//! The winit application: a window, egui through egui-winit and egui-wgpu, and the 3D
//! view drawn by phong-render into a texture shown inside the layout (the same
//! `Renderer::render` as `phong snapshot`). Files load off the UI thread. This file is
//! the application and its frame; `quality.rs` decides how the view is drawn (preview or
//! full), `gpu.rs` owns the device and draws the view, `files.rs` opens, loads and saves
//! scenes and images, `persistence.rs` keeps autosaves and settings, `scripted.rs` runs `--frames`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;

use phong_render::lod::{PreviewLod, preview_lod};
use phong_render::upload::GpuScene;
use phong_render::{AntiAliasing, GpuContext, RenderSettings, Renderer, ShadowMasks};
use phong_scene::Scene;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

use crate::frame_stats::{FrameKind, FrameStats};
use crate::layout::{Action, FrameInfo, UiState};
use crate::state::{Edits, ViewCamera, ViewerState};
use crate::view_blit::ViewBlitPipeline;

mod files;
mod gpu;
mod persistence;
mod quality;
mod scripted;

pub use files::{DEFAULT_SCENE, DEFAULT_SCENE_NAME, bundled_state};
use files::{LoadResult, write_png};
use gpu::Gpu;
use quality::{
    PREVIEW_HOLD, PREVIEW_SCALES, PlaybackKey, Quality, ViewKey, choose_quality, next_preview_scale,
};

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
    /// Start playing the scene's animations once it is loaded.
    pub play: bool,
    /// The anti-aliasing of full-quality frames and snapshots (previews have none).
    pub antialiasing: AntiAliasing,
    /// How files are imported (`--exposure`, `--gltf-falloff`).
    pub import: phong_gltf::ImportOptions,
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
    if app.options.frames.is_some() && !app.frame_stats.is_empty() {
        eprintln!(
            "frame times (previews at {:.0} % of the view's width and height):",
            app.preview_scale * 100.0
        );
        for summary in app.frame_stats.summaries() {
            eprintln!("  {summary}");
        }
        if !app.state.scene.animations.is_empty() {
            let playback = &app.state.playback;
            eprintln!(
                "animation: {} at {:.3} s ({})",
                playback
                    .animation
                    .map_or_else(|| "all animations".to_owned(), |i| format!("animation {i}")),
                playback.time_s,
                if playback.playing {
                    "playing"
                } else {
                    "paused"
                }
            );
        }
    }
    app.result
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
    /// the frame time (see [`next_preview_scale`]). It starts at the smallest, so that
    /// the first interaction is not slow while it adapts: growing takes as few frames
    /// as shrinking, and those frames are quick.
    preview_scale: f32,
    loaded_once: bool,
    /// No full-quality frame drawn yet of the scene last loaded ([`FrameKind::FirstAfterLoad`]).
    first_full_pending: bool,
    view_rect: egui::Rect,
    frames_after_load: u32,
    screenshot: Option<Receiver<Arc<egui::ColorImage>>>,
    /// Frames the screenshot has been waited for.
    screenshot_waits: u32,
    frame_ms: f32,
    /// Frame times since the scene loaded, by kind (the status bar's average; reported on
    /// exit with --frames).
    frame_stats: FrameStats,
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

impl App {
    fn new(options: ViewerOptions) -> Self {
        let mut app = Self {
            egui_ctx: egui::Context::default(),
            window: None,
            painter: None,
            egui_state: None,
            gpu: None,
            state: ViewerState::new(Scene::empty(), None),
            ui_state: UiState {
                antialiasing: options.antialiasing,
                ..UiState::default()
            },
            loader: None,
            preview_lod: PreviewLod::default(),
            preview_scale: *PREVIEW_SCALES.start(),
            loaded_once: false,
            first_full_pending: false,
            view_rect: egui::Rect::NOTHING,
            frames_after_load: 0,
            screenshot: None,
            screenshot_waits: 0,
            frame_ms: 0.0,
            frame_stats: FrameStats::default(),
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

    /// Quits, first asking when that would drop unsaved edits.
    fn quit_asking(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.dirty && self.options.frames.is_none() {
            self.ui_state.confirm_quit = true;
        } else {
            event_loop.exit();
        }
    }

    fn frame(&mut self, event_loop: &ActiveEventLoop) {
        self.poll_loader();
        self.poll_file_dialog();
        if !self.scripted_changes(event_loop) {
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
        let [previews_before, full_before] = self.view_draws;
        if self.view_rect.is_positive() {
            self.render_view(size);
        }
        let info = FrameInfo {
            view: self
                .gpu
                .as_ref()
                .and_then(|g| g.target.as_ref())
                .map(|t| t.paint.clone()),
            mean_frame_ms: self.frame_stats.recent_mean_ms(),
            preview_scale: self.preview_scale,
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
                Action::SaveJson(path) => self.save(&path, false, self.ui_state.overwrite),
                Action::ExportGltf(path) => self.save(&path, true, self.ui_state.overwrite),
                Action::SaveAgain { path, gltf } => self.save(&path, gltf, true),
                Action::Quit => self.quit_asking(event_loop),
                Action::Snapshot => self.snapshot(None),
                Action::SnapshotAt(w, h) => self.snapshot(Some((w, h))),
                Action::QuitDiscarding => {
                    self.forget_autosave();
                    event_loop.exit();
                }
            }
        }
        // --frames N --screenshot: count frames once the scene is there.
        let capture = self.count_scripted_frame(event_loop);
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
            let kind = if self.view_draws[1] > full_before {
                if std::mem::take(&mut self.first_full_pending) {
                    FrameKind::FirstAfterLoad
                } else {
                    FrameKind::Full
                }
            } else if self.view_draws[0] > previews_before {
                FrameKind::Preview
            } else {
                FrameKind::UiOnly
            };
            self.frame_stats.push(kind, self.frame_ms);
        }
        self.save_screenshot(event_loop);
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
            WindowEvent::CloseRequested => self.quit_asking(event_loop),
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
