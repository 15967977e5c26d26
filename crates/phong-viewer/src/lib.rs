//! # phong-viewer
//!
//! The egui viewer of `phong view`: a scene drawn by phong-render (the same path as
//! `phong snapshot`), with panels that edit its lights, light model, shadow plane and
//! materials live.
//!
//! - [`state`]: plain state (scene, edits, undo/redo, camera), no GPU.
//! - [`panels`]: the panels as functions of a `Ui` and the state; tested with
//!   egui_kittest without a GPU.
//! - [`layout`]: the whole window's UI around the 3D view.
//! - [`app`]: the winit + wgpu application.

pub mod app;
pub mod autosave;
pub mod layout;
pub mod panels;
pub mod state;

pub use state::ViewerState;
