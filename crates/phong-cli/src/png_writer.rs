//! PNG encoding and atomic writing on a thread of its own, so that a turntable's or a
//! batch's next frame renders while the last one is encoded.

use std::path::PathBuf;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use anyhow::Context;

/// A rendered frame on its way to its file.
struct Frame {
    /// Which input it belongs to (the index of a batch's file; 0 for one file).
    input: usize,
    path: PathBuf,
    image: image::RgbaImage,
    /// The files its scene was read from, which it may not write over.
    reads: Arc<[PathBuf]>,
}

/// What failed to be written: the input's index and the error.
pub type WriteFailure = (usize, anyhow::Error);

/// Called on the writer's thread when an input's frame fails to be written.
pub type OnFailure = Box<dyn Fn(usize, &anyhow::Error) + Send>;

/// The writer thread. At most one frame waits for it while it encodes another, so that
/// the memory it holds is two frames whatever the number of frames.
pub struct PngWriter {
    sender: Option<SyncSender<Frame>>,
    thread: Option<JoinHandle<()>>,
    failures: Arc<Mutex<Vec<WriteFailure>>>,
}

impl PngWriter {
    /// Starts the thread. `force` replaces existing files; `on_failure` hears of each
    /// failure as it happens (a batch reports it at once and goes on).
    pub fn start(force: bool, on_failure: OnFailure) -> Self {
        let (sender, receiver) = sync_channel::<Frame>(1);
        let failures = Arc::new(Mutex::new(Vec::new()));
        let kept = Arc::clone(&failures);
        let thread = std::thread::spawn(move || {
            for frame in receiver {
                if has_failed(&kept, frame.input) {
                    continue;
                }
                if let Err(error) = write_png(&frame, force) {
                    on_failure(frame.input, &error);
                    lock(&kept).push((frame.input, error));
                }
            }
        });
        Self {
            sender: Some(sender),
            thread: Some(thread),
            failures,
        }
    }

    /// Hands a frame of input `input` to the thread (waits while another one waits).
    pub fn write(
        &self,
        input: usize,
        path: PathBuf,
        image: image::RgbaImage,
        reads: &Arc<[PathBuf]>,
    ) {
        if let Some(sender) = &self.sender {
            // A send fails only when the thread has ended, which `finish` reports.
            drop(sender.send(Frame {
                input,
                path,
                image,
                reads: Arc::clone(reads),
            }));
        }
    }

    /// Whether a frame of input `input` has failed to be written (its next frames are not
    /// worth rendering).
    pub fn failed(&self, input: usize) -> bool {
        has_failed(&self.failures, input)
    }

    /// Waits for the frames handed over and returns the failures.
    pub fn finish(mut self) -> Vec<WriteFailure> {
        self.sender = None;
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            lock(&self.failures).push((usize::MAX, anyhow::anyhow!("the PNG writer panicked")));
        }
        std::mem::take(&mut *lock(&self.failures))
    }
}

impl Drop for PngWriter {
    fn drop(&mut self) {
        self.sender = None;
        if let Some(thread) = self.thread.take() {
            drop(thread.join());
        }
    }
}

fn lock(failures: &Mutex<Vec<WriteFailure>>) -> std::sync::MutexGuard<'_, Vec<WriteFailure>> {
    failures
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

fn has_failed(failures: &Mutex<Vec<WriteFailure>>, input: usize) -> bool {
    lock(failures).iter().any(|(i, _)| *i == input)
}

/// Encodes the frame and writes it atomically.
fn write_png(frame: &Frame, force: bool) -> anyhow::Result<()> {
    let mut bytes = Vec::new();
    frame
        .image
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .context("cannot encode the PNG")?;
    let file = phong_convert::OutputFile::bytes(frame.path.clone(), bytes);
    phong_convert::write_all(&[file], &frame.reads, force)?;
    Ok(())
}
