//! The GPU device for the renderer's tests.

use phong_render::GpuContext;

/// A headless device; without one the test skips with a message, except under CI,
/// where a missing adapter (lavapipe not installed) fails it.
pub fn context() -> Option<GpuContext> {
    phong_test_support::skip_or_fail(GpuContext::headless(), "a GPU test")
}
