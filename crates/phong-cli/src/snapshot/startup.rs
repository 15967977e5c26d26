//! What a snapshot's process starts with: the device set up beside the scene's import,
//! and the record of where the time went (`--timings`).

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::Context;
use phong_render::{GpuContext, RenderError};

/// Where a snapshot's time went (`--timings`): phases in the order they ended.
#[derive(Default)]
pub struct Timings {
    /// `None` when not asked for.
    phases: Option<Vec<(String, Duration)>>,
    /// When the command started.
    started: Option<Instant>,
}

impl Timings {
    /// Records phases when `asked`, of a command that started at `started`.
    pub fn new(asked: bool, started: Instant) -> Self {
        Self {
            phases: asked.then(Vec::new),
            started: Some(started),
        }
    }

    /// Records that `what` took `took`.
    pub fn record(&mut self, what: impl Into<String>, took: Duration) {
        if let Some(phases) = &mut self.phases {
            phases.push((what.into(), took));
        }
    }

    /// Prints the phases to stderr, one a line, in milliseconds.
    pub fn print(&self) {
        let Some(phases) = &self.phases else { return };
        for (what, took) in phases {
            eprintln!("timing: {:>8.1} ms  {what}", took.as_secs_f64() * 1e3);
        }
        if let Some(started) = self.started {
            eprintln!(
                "timing: {:>8.1} ms  in all, from the command's start",
                started.elapsed().as_secs_f64() * 1e3
            );
        }
    }
}

/// A device being set up on its own thread (on lavapipe some 40 ms of CPU work: the
/// Vulkan loader, the driver and LLVM), so that it overlaps reading the scene. Dropped
/// unused (the scene failed to load), it waits for the thread, so that the process never
/// exits while the driver is still starting.
pub struct PendingDevice(Option<JoinHandle<(Result<GpuContext, RenderError>, Duration)>>);

impl PendingDevice {
    /// Starts setting up the headless device.
    pub fn start() -> Self {
        Self(Some(std::thread::spawn(|| {
            let started = Instant::now();
            (GpuContext::headless(), started.elapsed())
        })))
    }

    /// Waits for the device; also returns how long its setup took on its thread.
    pub fn wait(mut self) -> anyhow::Result<(GpuContext, Duration)> {
        let thread = self.0.take().context("the device was already taken")?;
        let (ctx, took) = thread
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        Ok((ctx?, took))
    }
}

impl Drop for PendingDevice {
    fn drop(&mut self) {
        if let Some(thread) = self.0.take() {
            // Unused: only the wait matters, the device (or its error) is dropped.
            drop(thread.join());
        }
    }
}
