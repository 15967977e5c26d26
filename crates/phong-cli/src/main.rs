//! `phong`: the command-line front end. Argument parsing and I/O only; the work is done
//! by the phong libraries.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use import_args::{ImportArgs, Loaded, load_scene};

mod batch;
mod bench;
mod import_args;
mod light_edits;
mod png_writer;
mod snapshot;
mod thumbnail;

/// phong: glTF scenes lit by the OpenGL fixed-function lighting model.
#[derive(Parser)]
#[command(version, about, args_override_self = true)]
struct Cli {
    /// Without a command, `phong` opens the viewer on the bundled default scene.
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate the lighting equation at eye-space vertices (JSON in, JSON out).
    ///
    /// Reads the document from FILE, or from standard input when FILE is absent or `-`.
    /// Invalid input prints one message naming the field and exits with status 2.
    Eval {
        /// Input document (default: standard input).
        file: Option<PathBuf>,
        /// Report colours before clamping to [0, 1].
        #[arg(long)]
        unclamped: bool,
    },
    /// Summarise a glTF file: counts, every material and light with its source values,
    /// GL parameters and approximation error, and every import warning.
    ///
    /// Exits 0 when the file loads, 1 with one error naming the problem when it does not.
    Inspect {
        /// The .gltf or .glb file.
        file: PathBuf,
        /// Print the report as JSON (a stable interface) instead of text.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        import: ImportArgs,
    },
    /// Convert a scene: IN is .gltf, .glb or a phong scene .json; OUT's extension picks
    /// the format: .obj (with .mtl and textures beside), .json, .gltf or .glb.
    ///
    /// Never overwrites IN; refuses an existing OUT unless --force; writes atomically.
    Convert {
        /// Input scene.
        input: PathBuf,
        /// Output file.
        output: PathBuf,
        /// Replace existing output files.
        #[arg(long)]
        force: bool,
        /// Light edits (JSON, `phong eval` field names) applied before writing.
        #[arg(long, value_name = "EDITS.json")]
        lights: Option<PathBuf>,
        /// For OBJ and glTF: write the pose of this animation (index or name; default
        /// the first) at --time.
        #[arg(long, value_name = "N|NAME")]
        animation: Option<String>,
        /// For OBJ and glTF: write the pose at this time, in seconds (default: the rest
        /// pose, skins and morph targets baked in).
        #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
        time: Option<f32>,
        #[command(flatten)]
        import: ImportArgs,
    },
    /// Render scenes to PNG with no display, lit by the OpenGL model, with planar
    /// projected shadows, on whatever GPU adapter wgpu finds (lavapipe on the CPU): one
    /// file with -o, or many files and folders with --out-dir.
    ///
    /// Never overwrites a scene; refuses existing outputs unless --force.
    Snapshot {
        #[command(flatten)]
        args: snapshot::SnapshotArgs,
        #[command(flatten)]
        import: ImportArgs,
    },
    /// Write a square thumbnail PNG of a scene, the model framed, as the freedesktop
    /// thumbnailer contract asks (assets/thumbnailer/phong.thumbnailer installs it for
    /// file managers).
    ///
    /// Prints nothing on success; exits 0 when OUT was written, 1 with one error when not.
    Thumbnail {
        #[command(flatten)]
        args: thumbnail::ThumbnailArgs,
        #[command(flatten)]
        import: ImportArgs,
    },
    /// Measure time against error for the choices phong makes or offers (CPU and GPU
    /// lighting, shading modes, pipelines, culling, anti-aliasing, falloff, material
    /// mappings) and the numerical stability studies; write ACCURACY.md, a CSV and SVG
    /// plots.
    ///
    /// Refuses an existing report unless --force; writes atomically.
    Bench {
        #[command(flatten)]
        args: bench::BenchArgs,
    },
    /// Open the viewer: the scene lit by the OpenGL model, its lights, light model,
    /// shadow plane and materials edited live (default: the bundled scene).
    View {
        /// A .gltf, .glb or phong scene .json file.
        file: Option<PathBuf>,
        /// Render this many frames after the scene has loaded, then exit (for scripts
        /// and tests).
        #[arg(long, value_name = "N")]
        frames: Option<u32>,
        /// With --frames: save the window's content (scene and panels) to this PNG.
        #[arg(long, value_name = "OUT.png", requires = "frames")]
        screenshot: Option<PathBuf>,
        /// Window width in logical pixels.
        #[arg(long, default_value_t = 1280)]
        width: u32,
        /// Window height in logical pixels.
        #[arg(long, default_value_t = 720)]
        height: u32,
        /// Testing: destroy the GPU device at frame N after the load (as a driver reset
        /// would) to exercise the viewer's recovery.
        #[arg(long, value_name = "N", hide = true)]
        lose_device_at_frame: Option<u32>,
        /// Testing: at frame N after the load, deliver a resize to 0x0 (a minimised
        /// window on some systems), then the real size again.
        #[arg(long, value_name = "N", hide = true)]
        zero_size_at_frame: Option<u32>,
        /// Start playing the file's animations once it is loaded (Space pauses).
        #[arg(long)]
        play: bool,
        /// Measuring: turn the orbit camera by DEG degrees every frame after the load (as
        /// a mouse drag would), so that every frame redraws the view.
        #[arg(long, value_name = "DEG", hide = true, allow_hyphen_values = true)]
        orbit_each_frame: Option<f32>,
        /// Measuring: turn the first light by DEG degrees about the vertical axis through
        /// the scene's centre every frame after the load (as dragging it would).
        #[arg(long, value_name = "DEG", hide = true, allow_hyphen_values = true)]
        move_light_each_frame: Option<f32>,
        /// Draw the view at full quality also while it changes (by default a view that
        /// keeps changing is drawn as a preview until it rests for 0.3 s: without
        /// anti-aliasing, with simplified geometry, at a half to a quarter of the
        /// resolution).
        #[arg(long)]
        no_previews: bool,
        /// Anti-aliasing of the view at rest and of its snapshots: `auto` is FXAA on a
        /// CPU adapter (lavapipe) and 4x MSAA on a GPU.
        #[arg(long, visible_alias = "aa", value_enum, default_value_t = snapshot::AntiAliasingArg::Auto)]
        antialiasing: snapshot::AntiAliasingArg,
        #[command(flatten)]
        import: ImportArgs,
    },
}

fn convert(
    input: &Path,
    output: &Path,
    force: bool,
    lights: Option<&Path>,
    (animation, time_s): (Option<&str>, Option<f32>),
    import: &ImportArgs,
) -> anyhow::Result<String> {
    // Checked before loading, so a bad or existing output costs nothing (the files
    // written beside an OBJ are checked again when it is written).
    let format = phong_convert::Format::of(output)?;
    let posed = animation.is_some() || time_s.is_some();
    anyhow::ensure!(
        !posed || format != phong_convert::Format::Json,
        "--animation and --time pose OBJ and glTF outputs; a .json scene keeps the animations themselves"
    );
    anyhow::ensure!(
        force || !output.exists(),
        "{} exists: pass --force to replace it",
        output.display()
    );
    let Loaded {
        mut scene,
        exposure,
        files_read,
    } = load_scene(input, import)?;
    if let Some(edits) = lights {
        // The edits start from the light model the scene is rendered with, and the
        // scene keeps what they make of it.
        let mut model = phong_render::RenderSettings::for_scene(&scene).light_model;
        light_edits::apply(edits, &mut scene, &mut model)?;
        scene.light_model = Some(model);
    }
    if posed {
        let (index, time_s) = snapshot::chosen_pose(
            &scene,
            input,
            animation,
            time_s,
            "--animation and --time pose one",
        )?;
        if let Some(pose) = scene.pose_at(index, time_s) {
            scene = scene.with_deformation_baked(&pose);
        }
        let name = scene.animations[index]
            .name
            .clone()
            .unwrap_or_else(|| format!("animation {index}"));
        // The output holds this pose, not the animations.
        scene.not_imported.push(format!(
            "{} animation(s): the pose of {name} at {time_s} s is written",
            scene.animations.len()
        ));
        scene.animations.clear();
    }
    let written = phong_convert::convert(&scene, &files_read, output, force)?;
    for line in phong_convert::not_carried(&scene, phong_convert::Format::of(output)?) {
        eprintln!("note: not carried into {}: {line}", output.display());
    }
    Ok(exposure
        + &written
            .iter()
            .map(|p| format!("wrote {}\n", p.display()))
            .collect::<String>())
}

/// Exit status of a file that does not load or convert.
const EXIT_LOAD_FAILED: u8 = 1;

/// `phong snapshot IN -o OUT`: one input file.
fn single_snapshot(
    args: &snapshot::SnapshotArgs,
    output: &Path,
    import: &ImportArgs,
) -> anyhow::Result<String> {
    let [input] = args.inputs.as_slice() else {
        anyhow::bail!(
            "-o/--output names the PNG of one input file: give one, or --out-dir DIR for {}",
            args.inputs.len()
        );
    };
    anyhow::ensure!(
        !input.is_dir(),
        "{} is a folder: pass --out-dir DIR to snapshot the scene files in it",
        input.display()
    );
    let started = std::time::Instant::now();
    let device = snapshot::PendingDevice::start();
    snapshot::refuse_known_outputs(args, output)?;
    let loaded = load_scene(input, import)?;
    let mut timings = snapshot::Timings::new(args.timings, started);
    timings.record("read and import the scene", started.elapsed());
    Ok(loaded.exposure
        + &snapshot::run(
            args,
            input,
            output,
            loaded.scene,
            &loaded.files_read,
            device,
            timings,
        )?)
}

/// `phong thumbnail`: a snapshot of its own settings, quiet on success.
fn write_thumbnail(args: &thumbnail::ThumbnailArgs, import: &ImportArgs) -> anyhow::Result<()> {
    let device = snapshot::PendingDevice::start();
    let loaded = load_scene(&args.input, import)?;
    snapshot::run(
        &args.snapshot(),
        &args.input,
        &args.output,
        loaded.scene,
        &loaded.files_read,
        device,
        snapshot::Timings::default(),
    )?;
    Ok(())
}

fn inspect(file: &Path, json: bool, import: &ImportArgs) -> anyhow::Result<String> {
    let import = import.import(file)?;
    let report = phong_gltf::inspect::InspectReport::new(&import);
    Ok(if json {
        let mut text =
            serde_json::to_string_pretty(&report).context("cannot write the report as JSON")?;
        text.push('\n');
        text
    } else {
        report.to_text()
    })
}

/// `error` and its causes on one line, each said once: phong's library errors already
/// quote their cause in their own message, which anyhow's `{:#}` would repeat.
fn report(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

fn print(text: &str) -> ExitCode {
    let mut stdout = std::io::stdout().lock();
    if stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
        .is_err()
    {
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}

/// Exit status for input that the command rejects (the `phong eval` contract).
const EXIT_BAD_INPUT: u8 = 2;

fn read_input(file: Option<&PathBuf>) -> anyhow::Result<String> {
    let limit = phong_eval::MAX_INPUT_BYTES as u64 + 1;
    let mut text = String::new();
    match file {
        Some(path) if path.as_os_str() != "-" => {
            std::fs::File::open(path)
                .with_context(|| format!("cannot open {}", path.display()))?
                .take(limit)
                .read_to_string(&mut text)
                .with_context(|| format!("cannot read {} as UTF-8 text", path.display()))?;
        }
        _ => {
            std::io::stdin()
                .take(limit)
                .read_to_string(&mut text)
                .context("cannot read standard input as UTF-8 text")?;
        }
    }
    Ok(text)
}

fn eval(file: Option<&PathBuf>, unclamped: bool) -> anyhow::Result<String> {
    let text = read_input(file)?;
    let source = file.map_or_else(|| "standard input".to_owned(), |p| p.display().to_string());
    phong_eval::run(&text, unclamped).with_context(|| format!("invalid input in {source}"))
}

/// Without `XDG_RUNTIME_DIR` (headless runs, CI), Mesa's Vulkan device-select layer
/// tries to reach a Wayland compositor and prints `error: XDG_RUNTIME_DIR is invalid or
/// not set` twice, on runs that then succeed. The layer only reorders GPUs for
/// `DRI_PRIME`, which such a run does not use, and wgpu chooses the adapter itself, so
/// it is switched off there (`NODEVICE_SELECT`, Mesa's own switch), unless the user set
/// that variable.
#[allow(unsafe_code)]
fn quiet_headless_vulkan() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_none()
        && std::env::var_os("NODEVICE_SELECT").is_none()
    {
        // SAFETY: called first in `main`, before any thread exists, so no other code
        // reads or writes the environment concurrently.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

/// The Vulkan drivers the loader is asked to load, when the user chose none: on Linux,
/// without a GPU's device node (`/dev/dri` for Mesa's hardware drivers, `/dev/nvidia0`
/// for NVIDIA's, `/dev/dxg` for WSL's), no hardware driver can open a device, yet the loader loads every
/// installed one to ask (anv, hasvk and radv beside lavapipe took a snapshot's device
/// setup from 39-46 to 56-85 ms). Then only the CPU drivers: lavapipe and SwiftShader.
/// (A loader older than 1.3.234 ignores the variable; one that matches no driver leaves
/// wgpu its OpenGL fallback.)
fn cpu_vulkan_drivers_only(has_gpu_node: bool, user_chose_drivers: bool) -> Option<&'static str> {
    (!has_gpu_node && !user_chose_drivers).then_some("*lvp_icd*,*swiftshader*")
}

/// Sets `VK_LOADER_DRIVERS_SELECT` as [`cpu_vulkan_drivers_only`] says.
#[allow(unsafe_code)]
fn skip_vulkan_drivers_without_devices() {
    if !cfg!(target_os = "linux") {
        return;
    }
    let has_gpu_node = ["/dev/dri", "/dev/nvidia0", "/dev/dxg"]
        .iter()
        .any(|node| Path::new(node).exists());
    let user_chose_drivers = [
        "VK_LOADER_DRIVERS_SELECT",
        "VK_LOADER_DRIVERS_DISABLE",
        "VK_DRIVER_FILES",
        "VK_ICD_FILENAMES",
        "VK_ADD_DRIVER_FILES",
    ]
    .iter()
    .any(|name| std::env::var_os(name).is_some());
    if let Some(select) = cpu_vulkan_drivers_only(has_gpu_node, user_chose_drivers) {
        // SAFETY: called first in `main`, before any thread exists, so no other code
        // reads or writes the environment concurrently.
        unsafe { std::env::set_var("VK_LOADER_DRIVERS_SELECT", select) };
    }
}

/// glibc's malloc, set for a process that decodes and frees large images and buffers
/// one scene after another (a batch of snapshots): two arenas instead of up to 8 per
/// core (each thread that allocates, phong's and the driver's, gets one and keeps what
/// it frees there), and blocks of 1 MiB or more always mapped, so that freeing them
/// returns them to the system (glibc otherwise raises that threshold to the largest
/// block freed, up to 32 MiB, and keeps such blocks on its heap). Each unless the user
/// set the variable that sets it (`MALLOC_ARENA_MAX`, `MALLOC_MMAP_THRESHOLD_`). On a
/// batch of `../shared/gltf/real` this took the peak from 1.33x to under 1.2x that of
/// its largest file alone (docs/PERFORMANCE.md, "Snapshots at scale").
/// Outside a batch (`batch` false), also up to 64 MiB free at the top of a heap kept
/// rather than given back (`MALLOC_TRIM_THRESHOLD_`; glibc's default is 128 KiB):
/// lavapipe allocates and frees its binning memory every frame, which the system had to
/// map and zero again each time: 7,000-9,000 of a 1080p snapshot's 41,000-44,000 page
/// faults (docs/PERFORMANCE.md, "Where a snapshot's time goes"). A batch gives it back:
/// kept, it raised the batch's peak by 5-20 MB, beyond its bound.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[allow(unsafe_code)]
fn tune_malloc(batch: bool) {
    const MMAP_THRESHOLD_BYTES: libc::c_int = 1 << 20;
    const TRIM_THRESHOLD_BYTES: libc::c_int = 64 << 20;
    // SAFETY: mallopt only sets allocator parameters; `main` calls this right after
    // parsing the arguments, before any thread of phong's exists.
    if std::env::var_os("MALLOC_ARENA_MAX").is_none() {
        unsafe { libc::mallopt(libc::M_ARENA_MAX, 2) };
    }
    if std::env::var_os("MALLOC_MMAP_THRESHOLD_").is_none() {
        unsafe { libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES) };
    }
    if !batch && std::env::var_os("MALLOC_TRIM_THRESHOLD_").is_none() {
        unsafe { libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES) };
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn tune_malloc(_batch: bool) {}

/// Exit status after SIGINT, SIGTERM or SIGHUP (128 + SIGINT, as shells report it).
const EXIT_INTERRUPTED: i32 = 130;

/// On SIGINT, SIGTERM or SIGHUP: removes the temporary files of writes in progress
/// (`phong_convert::remove_partial_outputs`), then exits, so that an interrupted
/// snapshot or conversion leaves neither a partial output nor a `.phong-*.tmp` file.
/// Called before anything else starts a thread.
fn clean_up_on_signals() {
    let installed = ctrlc::set_handler(|| {
        eprintln!("phong: interrupted; nothing partial is left");
        phong_convert::exit_removing_partial_outputs(EXIT_INTERRUPTED);
    });
    if let Err(e) = installed {
        eprintln!(
            "warning: no signal handler ({e}): an interrupted write may leave a .phong-*.tmp file"
        );
    }
}

fn main() -> ExitCode {
    quiet_headless_vulkan();
    skip_vulkan_drivers_without_devices();
    let cli = Cli::parse();
    // Before any thread exists (parsing starts none).
    tune_malloc(
        matches!(&cli.command, Some(Command::Snapshot { args, .. }) if args.output.is_none()),
    );
    let command = cli.command.unwrap_or(Command::View {
        file: None,
        frames: None,
        screenshot: None,
        width: 1280,
        height: 720,
        lose_device_at_frame: None,
        zero_size_at_frame: None,
        orbit_each_frame: None,
        move_light_each_frame: None,
        no_previews: false,
        play: false,
        antialiasing: snapshot::AntiAliasingArg::Auto,
        import: ImportArgs {
            exposure: phong_scene::exposure::Exposure::Auto,
            gltf_falloff: false,
            material_fit: phong_scene::mapping::MaterialFit::Displayed,
        },
    });
    // Only the commands that write files have partial outputs to remove (the handler
    // is a thread, and eval and inspect run under tight memory limits in the tests).
    if matches!(
        command,
        Command::View { .. }
            | Command::Snapshot { .. }
            | Command::Thumbnail { .. }
            | Command::Bench { .. }
            | Command::Convert { .. }
    ) {
        clean_up_on_signals();
    }
    match command {
        Command::View {
            file,
            frames,
            screenshot,
            width,
            height,
            lose_device_at_frame,
            zero_size_at_frame,
            orbit_each_frame,
            move_light_each_frame,
            no_previews,
            play,
            antialiasing,
            import,
        } => {
            let options = phong_viewer::app::ViewerOptions {
                file,
                frames,
                screenshot,
                size: (width, height),
                lose_device_at_frame,
                zero_size_at_frame,
                orbit_each_frame,
                move_light_each_frame,
                no_previews,
                play,
                antialiasing: antialiasing.setting(),
                import: import.options(),
            };
            match phong_viewer::app::run(options) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("phong view: {e:#}");
                    ExitCode::from(EXIT_LOAD_FAILED)
                }
            }
        }
        Command::Snapshot { args, import } => match (&args.output, &args.out_dir) {
            (Some(output), _) => match single_snapshot(&args, output, &import) {
                Ok(text) => print(&text),
                Err(e) => {
                    eprintln!("phong snapshot: {}", report(&e));
                    ExitCode::from(EXIT_LOAD_FAILED)
                }
            },
            (None, out_dir) => {
                let out_dir = out_dir.clone().unwrap_or_default();
                match batch::run(&args, import.options(), &out_dir) {
                    Ok(summary) if summary.failed == 0 => print(&summary.line()),
                    Ok(summary) => {
                        print(&summary.line());
                        ExitCode::from(EXIT_LOAD_FAILED)
                    }
                    Err(e) => {
                        eprintln!("phong snapshot: {}", report(&e));
                        ExitCode::from(EXIT_LOAD_FAILED)
                    }
                }
            }
        },
        Command::Thumbnail { args, import } => match write_thumbnail(&args, &import) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("phong thumbnail: {}", report(&e));
                ExitCode::from(EXIT_LOAD_FAILED)
            }
        },
        Command::Bench { args } => match bench::run(&args) {
            Ok(text) => print(&text),
            Err(e) => {
                eprintln!("phong bench: {}", report(&e));
                ExitCode::from(EXIT_LOAD_FAILED)
            }
        },
        Command::Eval { file, unclamped } => match eval(file.as_ref(), unclamped) {
            Ok(json) => print(&json),
            Err(e) => {
                eprintln!("phong eval: {}", report(&e));
                ExitCode::from(EXIT_BAD_INPUT)
            }
        },
        Command::Inspect { file, json, import } => match inspect(&file, json, &import) {
            Ok(text) => print(&text),
            Err(e) => {
                eprintln!("phong inspect: {}", report(&e));
                ExitCode::from(EXIT_LOAD_FAILED)
            }
        },
        Command::Convert {
            input,
            output,
            force,
            lights,
            animation,
            time,
            import,
        } => match convert(
            &input,
            &output,
            force,
            lights.as_deref(),
            (animation.as_deref(), time),
            &import,
        ) {
            Ok(text) => print(&text),
            Err(e) => {
                eprintln!("phong convert: {}", report(&e));
                ExitCode::from(EXIT_LOAD_FAILED)
            }
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only a machine without a GPU node, whose user chose no drivers, is limited to the
    /// CPU drivers.
    #[test]
    fn cpu_drivers_only_without_a_gpu_node_and_a_users_choice() {
        assert_eq!(
            cpu_vulkan_drivers_only(false, false),
            Some("*lvp_icd*,*swiftshader*")
        );
        assert_eq!(cpu_vulkan_drivers_only(true, false), None);
        assert_eq!(cpu_vulkan_drivers_only(false, true), None);
    }

    #[test]
    fn a_report_says_each_cause_once() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let import = phong_gltf::ImportError::Io {
            path: PathBuf::from("a.gltf"),
            source: io,
        };
        let error = anyhow::Error::new(import).context("cannot load a.gltf");
        assert_eq!(
            report(&error),
            "cannot load a.gltf: cannot read a.gltf: no such file"
        );
        let plain = anyhow::anyhow!("inner").context("outer");
        assert_eq!(report(&plain), "outer: inner");
    }
}
