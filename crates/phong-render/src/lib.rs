//! # phong-render
//!
//! The wgpu renderer of phong: a phong-scene [`Scene`](phong_scene::Scene) lit by
//! phong-core's OpenGL lighting model, per vertex (Gouraud) or per fragment, with planar
//! projected shadows, into any `wgpu::TextureView` of [`COLOR_FORMAT`].
//!
//! - [`plan`]: what a frame draws, decided on the CPU (light lists with culling, draw
//!   order, shadow passes, pipeline specialisation); testable without a GPU.
//! - [`renderer`]: [`Renderer::render`], the one entry point the snapshot, the viewer
//!   and the tests call. WGSL lives in `src/shaders/`.
//! - [`snapshot`]: headless rendering into an image.
//! - [`lod`]: simplified geometry for the viewer's moving previews; GPU-free.
//! - [`camera`], [`settings`], [`gpu_types`] (Rust mirrors of the WGSL structs).

pub mod camera;
pub mod context;
pub mod error;
pub mod fxaa;
pub mod gpu_types;
pub mod lod;
pub mod plan;
pub mod renderer;
pub mod settings;
pub mod snapshot;
pub mod upload;
pub mod workload;

pub use camera::{CameraChoice, Orbit, View};
pub use context::GpuContext;
pub use error::RenderError;
pub use renderer::{COLOR_FORMAT, FrameReport, Renderer};
pub use settings::{AntiAliasing, ColorOutput, LightBuffers, RenderSettings, Shading, ShadowMasks};
pub use snapshot::Offscreen;
