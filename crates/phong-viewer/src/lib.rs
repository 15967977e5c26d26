//! # phong-viewer
//!
//! The egui viewer of `phong view`: a scene drawn by phong-render (the same path as
//! `phong snapshot`), with panels that edit its lights, light model, shadow plane and
//! materials live.
//!
//! - [`state`]: plain state (scene, edits, undo/redo, camera), no GPU.
//! - [`panels`]: the panels as functions of a `Ui` and the state; tested with
//!   egui_kittest without a GPU.
//! - [`layout`]: the whole window's UI around the 3D view: menus, status bar,
//!   shortcuts; [`dialogs`] (Open, Save as, Export image, unsaved edits),
//!   [`notices`] (errors until dismissed), [`help`] (F1).
//! - [`overlay`]: the lights drawn over the 3D view, and their drag handles.
//! - [`app`]: the winit + wgpu application; [`view_blit`]: how it shows the 3D view
//!   inside egui's pass.
//! - [`frame_stats`]: frame times by kind (the status bar's rate, `--frames`' summary).
//! - [`autosave`], [`settings`], [`store`]: the viewer's own files (unsaved edits, recent
//!   files and layout).

pub mod app;
pub mod autosave;
pub mod dialogs;
pub mod frame_stats;
pub mod help;
pub mod layout;
pub mod notices;
pub mod overlay;
pub mod overrides;
pub mod panels;
pub mod playback;
pub mod settings;
pub mod state;
pub mod store;
pub mod view_blit;

pub use state::ViewerState;
