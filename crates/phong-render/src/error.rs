//! What can go wrong while rendering.

/// A rendering error.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (not even a software one) is available.
    #[error(
        "no GPU adapter found: install a Vulkan driver (on Debian, the package mesa-vulkan-drivers provides the CPU driver lavapipe): {0}"
    )]
    NoAdapter(#[source] wgpu::RequestAdapterError),
    /// The adapter refused to create a device.
    #[error("the GPU adapter {adapter} cannot create a device: {source}")]
    NoDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// An output size that is zero or beyond the adapter's limit.
    #[error("output size {width}x{height} is not within 1..={max} in each dimension")]
    Size {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// The adapter's largest 2D texture.
        max: u32,
    },
    /// A frame whose render targets would take more memory than phong allows (the
    /// adapter's own limit would fail later with an opaque validation error).
    #[error(
        "a {width}x{height} frame with {samples} sample(s) per pixel and {mask_layers} shadow mask layer(s) needs {mib} MiB of render targets, over phong's limit of {limit_mib} MiB: choose a smaller size{msaa_hint}"
    )]
    TargetsTooLarge {
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Samples per pixel.
        samples: u32,
        /// Shadow mask layers.
        mask_layers: u32,
        /// What the targets need, MiB.
        mib: u64,
        /// [`crate::renderer::MAX_TARGET_BYTES`] in MiB.
        limit_mib: u64,
        /// `", or --aa fxaa"` where multisampling is on.
        msaa_hint: &'static str,
    },
    /// A camera that cannot be used.
    #[error("camera: {reason}")]
    Camera {
        /// What is wrong.
        reason: String,
    },
    /// A light, material or setting outside the lighting model's legal ranges.
    #[error("{what}: {source}")]
    Invalid {
        /// Which object (`light 2`, `light model`, `material 0`).
        what: String,
        /// The validation error.
        #[source]
        source: phong_core::ValidationError,
    },
    /// A shadow plane that is not a plane.
    #[error("shadow plane {plane:?}: {reason}")]
    ShadowPlane {
        /// The plane as given.
        plane: [f64; 4],
        /// What is wrong.
        reason: String,
    },
    /// The scene refers to something it does not have.
    #[error("scene: {0}")]
    Scene(String),
    /// The GPU reported an error (validation, out of memory, lost device).
    #[error("GPU error: {0}")]
    Gpu(String),
    /// Reading back the rendered image failed.
    #[error("reading back the image failed: {0}")]
    Readback(String),
}
