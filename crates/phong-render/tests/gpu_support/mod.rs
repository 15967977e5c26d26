//! The GPU device for the renderer's tests.

use phong_render::GpuContext;

/// A headless device; without one the test skips with a message, except under CI,
/// where a missing adapter (lavapipe not installed) fails it.
pub fn context() -> Option<GpuContext> {
    match GpuContext::headless() {
        Ok(ctx) => Some(ctx),
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI needs a GPU adapter: {e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            None
        }
    }
}
