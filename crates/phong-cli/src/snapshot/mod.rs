//! `phong snapshot`: arguments to render settings, frames to PNG files written atomically.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use phong_render::{CameraChoice, ColorOutput, Offscreen, Orbit, RenderSettings, Shading};
use phong_scene::Scene;

use crate::png_writer::PngWriter;

mod args;
mod startup;

pub use args::{AntiAliasingArg, ShadingArg, ShadowMasksArg, SnapshotArgs};
pub use startup::{PendingDevice, Timings};

/// The output names: OUT itself, or OUT-000.png ... for a turntable or sequence of
/// `frames`.
fn output_paths(output: &Path, frames: Option<u32>) -> Vec<PathBuf> {
    match frames {
        None => vec![output.to_path_buf()],
        Some(n) => {
            let stem = output.with_extension("");
            let digits = n.saturating_sub(1).max(1).to_string().len().max(3);
            (0..n)
                .map(|k| PathBuf::from(format!("{}-{k:0digits$}.png", stem.display())))
                .collect()
        }
    }
}

/// The most frames a turntable or sequence writes.
const MAX_FRAMES: u32 = 10_000;

/// The animation (an index) and time that `--animation NAME` and `--time SECONDS` pick
/// in `scene` (read from `file`): the first animation and 0 s by default. Refuses a
/// scene without animations (`flags` says what would pose it), a name or index the
/// scene does not have (listing those it has), and a time that is not 0 or more.
pub fn chosen_pose(
    scene: &Scene,
    file: &Path,
    name: Option<&str>,
    time_s: Option<f32>,
    flags: &str,
) -> anyhow::Result<(usize, f32)> {
    anyhow::ensure!(
        !scene.animations.is_empty(),
        "{} has no animations ({flags})",
        file.display()
    );
    let index = match name {
        None => 0,
        Some(name) => scene.find_animation(name).with_context(|| {
            let names: Vec<String> = scene
                .animations
                .iter()
                .enumerate()
                .map(|(i, a)| format!("{i}: {}", a.name.as_deref().unwrap_or("(unnamed)")))
                .collect();
            format!(
                "--animation {name}: the scene has no such animation (it has {})",
                names.join(", ")
            )
        })?,
    };
    let time_s = time_s.unwrap_or(0.0);
    anyhow::ensure!(
        time_s.is_finite() && time_s >= 0.0,
        "--time {time_s}: a time in seconds, 0 or more"
    );
    Ok((index, time_s))
}

/// What `--animation`, `--time` and `--sequence` ask for.
struct AnimationChoice {
    /// The animation to pose by (`None`: the scene as it is).
    index: Option<usize>,
    /// The time of a single frame.
    time_s: f32,
    /// A sequence's frame rate and frame count.
    fps: f32,
    frames: Option<u32>,
}

impl AnimationChoice {
    /// Checks the flags against the scene's animations.
    fn new(args: &SnapshotArgs, input: &Path, scene: &Scene) -> anyhow::Result<Self> {
        let asked = args.animation.is_some() || args.time.is_some() || args.sequence.is_some();
        let mut choice = Self {
            index: None,
            time_s: 0.0,
            fps: 0.0,
            frames: None,
        };
        if !asked {
            return Ok(choice);
        }
        let (index, time_s) = chosen_pose(
            scene,
            input,
            args.animation.as_deref(),
            args.time,
            "--animation, --time and --sequence pose one",
        )?;
        choice.index = Some(index);
        choice.time_s = time_s;
        if let Some(fps) = args.sequence {
            anyhow::ensure!(
                fps.is_finite() && fps > 0.0,
                "--sequence {fps}: frames a second, more than 0"
            );
            let duration_s = scene.animations[index].duration_s();
            let frames = (f64::from(duration_s) * f64::from(fps)).floor() + 1.0;
            // Past a billion, in exponent form (a hostile file's duration has 39 digits).
            let short = |x: f64| {
                if x < 1e9 {
                    format!("{x}")
                } else {
                    format!("{x:.3e}")
                }
            };
            anyhow::ensure!(
                frames <= f64::from(MAX_FRAMES),
                "--sequence {fps}: {} frames over the animation's {} s, past the limit of \
                 {MAX_FRAMES}",
                short(frames),
                short(f64::from(duration_s))
            );
            choice.fps = fps;
            choice.frames = Some(frames as u32);
        }
        Ok(choice)
    }

    /// The time of frame `k`.
    fn time_s(&self, k: usize) -> f32 {
        if self.frames.is_some() {
            k as f32 / self.fps
        } else {
            self.time_s
        }
    }
}

/// Refuses an output that is not a .png file, and outputs known before the scene is
/// loaded that exist, unless `--force` (a sequence's frame count needs the scene): so
/// that the scene's warnings are not printed for nothing. [`prepare`] checks them all
/// again before rendering.
pub fn refuse_known_outputs(args: &SnapshotArgs, output: &Path) -> anyhow::Result<()> {
    let is_png = output
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    anyhow::ensure!(
        is_png,
        "{}: the output must be a .png file",
        output.display()
    );
    if args.sequence.is_some() {
        return Ok(());
    }
    refuse_existing_outputs(args, output, args.turntable)
}

/// Refuses outputs (`frames` of them, see [`output_paths`]) that exist unless `--force`.
fn refuse_existing_outputs(
    args: &SnapshotArgs,
    output: &Path,
    frames: Option<u32>,
) -> anyhow::Result<()> {
    for path in output_paths(output, frames) {
        anyhow::ensure!(
            args.force || !path.exists(),
            "{} exists: pass --force to replace it",
            path.display()
        );
    }
    Ok(())
}

/// What one input renders: its settings, its pose and its output files.
pub struct Frames {
    settings: RenderSettings,
    animation: AnimationChoice,
    /// One file, or a turntable's or sequence's numbered files.
    pub outputs: Vec<PathBuf>,
    /// Whether the outputs are numbered frames.
    numbered: bool,
    /// Notes for the user (the default lights it is lit by).
    pub notes: Vec<String>,
}

/// Checks `args` against `scene` (read from `input`, made of the files `reads`) and
/// prepares it for rendering to `output`: the shadow plane, the default lights, the
/// light edits; outputs that would replace an existing file (without `--force`) or a
/// file the scene reads are refused.
pub fn prepare(
    args: &SnapshotArgs,
    input: &Path,
    output: &Path,
    scene: &mut Scene,
    reads: &[PathBuf],
) -> anyhow::Result<Frames> {
    if let Some(n) = args.turntable {
        anyhow::ensure!(
            (1..=MAX_FRAMES).contains(&n),
            "--turntable {n} must be within 1..={MAX_FRAMES}"
        );
    }
    let animation = AnimationChoice::new(args, input, scene)?;
    let frames = args.turntable.or(animation.frames);
    let outputs = output_paths(output, frames);
    for path in &outputs {
        phong_convert::refuse_read_file(path, reads)?;
    }
    if let Some(plane) = args.shadow_plane {
        scene.shadow_plane = plane;
    }
    let mut settings = RenderSettings::for_scene(scene);
    settings.shading = match args.shading {
        ShadingArg::Vertex => Shading::Vertex,
        ShadingArg::Fragment => Shading::Fragment,
    };
    settings.shadows = !args.no_shadows;
    settings.shadow_masks = args.shadow_masks.setting();
    settings.show_ground = !args.no_ground;
    settings.specialize = !args.generic;
    settings.antialiasing = args.antialiasing.setting();
    if args.legacy_gl {
        settings.color = ColorOutput::LegacyGl;
    }
    let mut notes = Vec::new();
    if !args.no_default_lights && scene.add_default_lights() {
        notes.push(
            "the scene has no lights: lit by phong's default key and fill lights \
             (--no-default-lights to switch them off)"
                .to_owned(),
        );
    }
    if let Some(path) = &args.lights {
        crate::light_edits::apply(path, scene, &mut settings.light_model)?;
    }
    if let Some(index) = args.camera {
        anyhow::ensure!(
            index < scene.cameras.len(),
            "--camera {index}: the scene has {} cameras",
            scene.cameras.len()
        );
    }
    refuse_existing_outputs(args, output, frames)?;
    Ok(Frames {
        settings,
        animation,
        outputs,
        numbered: frames.is_some(),
        notes,
    })
}

/// Renders `frames` of `scene` (uploaded on `offscreen`) and hands each image to
/// `writer` as input number `input`. `warn` hears the first frame's warnings and the
/// pose's; `on_frame` is called after each frame. Stops at a frame the writer failed
/// to write.
#[allow(clippy::too_many_arguments)]
pub fn render_frames(
    offscreen: &mut Offscreen,
    scene: &mut Scene,
    args: &SnapshotArgs,
    frames: &Frames,
    writer: &PngWriter,
    input: usize,
    reads: &Arc<[PathBuf]>,
    warn: &mut dyn FnMut(String),
    on_frame: &mut dyn FnMut(),
    timings: &mut Timings,
) -> anyhow::Result<()> {
    let base = args.orbit.unwrap_or_default();
    let mut warned = false;
    for (k, path) in frames.outputs.iter().enumerate() {
        if writer.failed(input) {
            break;
        }
        if let Some(index) = frames.animation.index {
            let time_s = frames.animation.time_s(k);
            let pose = offscreen.pose(scene, index, time_s);
            let kept = pose.map_or(0, |p| p.kept_at_rest);
            if kept > 0 && !warned {
                warn(format!(
                    "at {time_s} s, {kept} node(s) of the animation have no finite transform and stay at rest"
                ));
            }
        }
        let camera = match (args.camera, args.turntable) {
            (Some(index), None) => CameraChoice::Scene(index),
            (_, Some(n)) => CameraChoice::Orbit(Orbit {
                yaw_deg: base.yaw_deg + 360.0 * k as f32 / n as f32,
                ..base
            }),
            (None, None) => CameraChoice::Orbit(base),
        };
        let started = Instant::now();
        let (image, report) = offscreen
            .render(scene, camera, &frames.settings, args.width, args.height)
            .with_context(|| format!("cannot render {}", path.display()))?;
        if k == 0 {
            timings.record(
                format!(
                    "first frame and its read-back (of which {:.1} ms made {} pipelines)",
                    report.pipeline_build_time.as_secs_f64() * 1e3,
                    report.pipelines_built
                ),
                started.elapsed(),
            );
        } else if k == 1 {
            timings.record("second frame and its read-back", started.elapsed());
        }
        if !warned {
            for warning in report.warnings {
                warn(warning);
            }
            warned = true;
        }
        writer.write(input, path.clone(), image, reads);
        on_frame();
    }
    Ok(())
}

/// Renders the PNG file(s) `args` asks for of `scene` (read from `input`) to `output`,
/// on the device from `device`. No output is written over a file of `reads` (those
/// the scene was read from). `timings` has the phases before it (`--timings` prints
/// them all at the end).
#[allow(clippy::too_many_arguments)]
pub fn run(
    args: &SnapshotArgs,
    input: &Path,
    output: &Path,
    mut scene: Scene,
    reads: &[PathBuf],
    device: PendingDevice,
    mut timings: Timings,
) -> anyhow::Result<String> {
    let frames = prepare(args, input, output, &mut scene, reads)?;
    for note in &frames.notes {
        eprintln!("note: {note}");
    }
    let waiting = Instant::now();
    let (ctx, setup) = device.wait().context("cannot set up rendering")?;
    timings.record(
        format!(
            "then waited for the device (instance, adapter and device: {:.1} ms on their \
             own thread, beside the load)",
            setup.as_secs_f64() * 1e3
        ),
        waiting.elapsed(),
    );
    let uploading = Instant::now();
    let mut offscreen = Offscreen::with_context(ctx, &scene).context("cannot set up rendering")?;
    timings.record("shader modules and the scene's upload", uploading.elapsed());
    let counted = frames.numbered;
    let progress = indicatif::ProgressBar::new(frames.outputs.len() as u64);
    if counted {
        progress.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {eta} left")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
    } else {
        progress.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let writer = PngWriter::start(args.force, Box::new(|_, _| {}));
    let reads: Arc<[PathBuf]> = reads.into();
    let rendered = render_frames(
        &mut offscreen,
        &mut scene,
        args,
        &frames,
        &writer,
        0,
        &reads,
        &mut |warning| progress.suspend(|| eprintln!("warning: {warning}")),
        &mut || progress.inc(1),
        &mut timings,
    );
    let finishing = Instant::now();
    let failures = writer.finish();
    timings.record(
        "then waited for the PNG writer (encoding beside the frames)",
        finishing.elapsed(),
    );
    progress.finish_and_clear();
    timings.print();
    rendered?;
    if let Some((_, error)) = failures.into_iter().next() {
        return Err(error);
    }
    let outputs = &frames.outputs;
    Ok(if counted {
        format!(
            "wrote {} frames {} ... {}\n",
            outputs.len(),
            outputs
                .first()
                .map_or_else(String::new, |p| p.display().to_string()),
            outputs
                .last()
                .map_or_else(String::new, |p| p.display().to_string())
        )
    } else {
        format!(
            "wrote {} ({}x{}, {}, {} on {})\n",
            output.display(),
            args.width,
            args.height,
            match frames.settings.shading {
                Shading::Vertex => "per-vertex",
                Shading::Fragment => "per-fragment",
            },
            frames.settings.antialiasing.resolve(&offscreen.ctx).name(),
            offscreen.ctx.adapter_description()
        )
    })
}
