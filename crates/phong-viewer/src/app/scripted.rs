//! Scripted runs (`--frames N --screenshot OUT`, and the hidden measuring and testing
//! options): the changes they make each frame, the frame count, the screenshot.

use super::*;

impl App {
    /// Applies this frame's scripted changes (`--play` at the load, `--orbit-each-frame`,
    /// `--move-light-each-frame`, and the simulated device loss and zero-size window of
    /// the tests); `false` when the frame is to be skipped.
    pub(super) fn scripted_changes(&mut self, event_loop: &ActiveEventLoop) -> bool {
        if self.options.play
            && self.loaded_once
            && self.loader.is_none()
            && self.frames_after_load == 0
        {
            self.state.playback.playing = !self.state.scene.animations.is_empty();
        }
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
            return false;
        }
        true
    }

    /// Counts a frame once the scene is there; at the `--frames` count, asks egui for a
    /// screenshot of this frame (or, without `--screenshot`, ends the run).
    pub(super) fn count_scripted_frame(
        &mut self,
        event_loop: &ActiveEventLoop,
    ) -> Vec<egui::ScreenshotCallback> {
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
        capture
    }

    /// Writes the screenshot asked for, once egui has taken it, and ends the run. egui
    /// reads the frame back through a buffer mapping, which completes when the device is
    /// polled: the poll waits for this frame's work, so the image is there at once (a
    /// surface that could not be captured gives up after [`SCREENSHOT_FRAMES`] frames).
    pub(super) fn save_screenshot(&mut self, event_loop: &ActiveEventLoop) {
        let Some(receiver) = &self.screenshot else {
            return;
        };
        if let Some(gpu) = &self.gpu {
            let _ = gpu.ctx.device.poll(wgpu::PollType::wait_indefinitely());
        }
        let image = match receiver.try_recv() {
            Ok(image) => image,
            Err(_) if self.screenshot_waits < SCREENSHOT_FRAMES => {
                self.screenshot_waits += 1;
                return;
            }
            Err(_) => {
                self.screenshot = None;
                self.result = Err(ViewerError::Screenshot {
                    path: self.options.screenshot.clone().unwrap_or_default(),
                    reason: format!("egui gave no image within {SCREENSHOT_FRAMES} frames"),
                });
                event_loop.exit();
                return;
            }
        };
        self.screenshot = None;
        if let Some(path) = self.options.screenshot.clone() {
            let [w, h] = image.size;
            let pixels: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
            match image::RgbaImage::from_raw(w as u32, h as u32, pixels) {
                Some(rgba) => {
                    if let Err(reason) = write_png(&rgba, &path, &self.state.files_read, true) {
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
}

/// Frames a scripted screenshot may wait for egui's image.
const SCREENSHOT_FRAMES: u32 = 10;
