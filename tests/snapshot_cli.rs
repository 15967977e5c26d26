//! End-to-end tests of `phong snapshot` on the bundled default scene: a PNG of the asked
//! size that shows the lit scene (not a blank frame), shadows that change the picture,
//! turntables, light edits, and refusals (existing outputs, bad arguments) that name the
//! problem. They need a GPU adapter; in CI that is Mesa's lavapipe, and its absence fails
//! them.

use std::path::Path;

use phong_bench::gpu::antialiasing::{Reference, aa_error};
use phong_render::snapshot::differing_pixels;
use phong_test_support::assert_success;
use phong_test_support::{repo_root, temp_dir};

/// Runs this crate's `phong` binary with `args`.
fn run_phong(args: &[&str]) -> std::process::Output {
    phong_test_support::run(env!("CARGO_BIN_EXE_phong"), args)
}

fn default_scene() -> String {
    repo_root()
        .join("assets/scenes/default.gltf")
        .to_str()
        .expect("utf-8 path")
        .to_owned()
}

/// Whether a GPU adapter exists; without one the test skips with a message, except
/// under CI (where lavapipe is installed and its absence is a failure).
fn gpu() -> bool {
    match phong_render::GpuContext::headless() {
        Ok(_) => true,
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI needs a GPU adapter: {e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            false
        }
    }
}

fn snapshot(out: &Path, extra: &[&str]) -> std::process::Output {
    snapshot_of(&default_scene(), out, extra)
}

/// A 160 x 96 snapshot of `scene` to `out`, with `extra` arguments.
fn snapshot_of(scene: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "snapshot",
        scene,
        "-o",
        out.to_str().expect("utf-8 path"),
        "--width",
        "160",
        "--height",
        "96",
    ];
    args.extend_from_slice(extra);
    run_phong(&args)
}

/// The image at `path`, its format read from its content (a thumbnail's path may have
/// no extension).
fn load(path: &Path) -> image::RgbaImage {
    image::ImageReader::open(path)
        .and_then(image::ImageReader::with_guessed_format)
        .map_err(image::ImageError::from)
        .and_then(image::ImageReader::decode)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8()
}

#[test]
fn renders_the_default_scene_with_its_shadows() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-default");
    let lit = dir.join("lit.png");
    assert_success(&snapshot(&lit, &[]));
    let image = load(&lit);
    assert_eq!(image.dimensions(), (160, 96));
    let mut colours: Vec<[u8; 4]> = image.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 500,
        "only {} distinct colours: a blank frame?",
        colours.len()
    );

    let unshadowed = dir.join("unshadowed.png");
    assert_success(&snapshot(&unshadowed, &["--no-shadows"]));
    let changed = differing_pixels(&image, &load(&unshadowed), 8);
    // Shadows of four objects under three lights cover a visible part of the ground.
    assert!(changed > 300, "shadows changed only {changed} pixels");

    let vertex = dir.join("vertex.png");
    assert_success(&snapshot(&vertex, &["--shading", "vertex"]));
    assert_eq!(load(&vertex).dimensions(), (160, 96));
}

#[test]
fn turntable_writes_numbered_frames_that_differ() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-turntable");
    let out = dir.join("spin.png");
    assert_success(&snapshot(&out, &["--turntable", "3"]));
    let frames: Vec<_> = (0..3)
        .map(|k| load(&dir.join(format!("spin-{k:03}.png"))))
        .collect();
    assert!(differing_pixels(&frames[0], &frames[1], 8) > 500);
    assert!(!out.exists(), "the turntable writes numbered frames only");

    // Plane-space masks, kept across the turntable's frames (as fine as the view needs:
    // at 160x96 the fewest texels): each frame differs from the exact one along shadow
    // edges, and lies as close as it to a 4x supersampled reference of the same frame.
    let plane = dir.join("plane.png");
    assert_success(&snapshot(
        &plane,
        &["--turntable", "3", "--shadow-masks", "plane"],
    ));
    let big = dir.join("big.png");
    assert_success(&snapshot(
        &big,
        &[
            "--turntable",
            "3",
            "--width",
            "640",
            "--height",
            "384",
            "--aa",
            "none",
        ],
    ));
    for (k, exact) in frames.iter().enumerate() {
        let kept = load(&dir.join(format!("plane-{k:03}.png")));
        assert!(
            differing_pixels(exact, &kept, 1) > 0,
            "frame {k}: --shadow-masks plane drew the exact shadows"
        );
        let reference =
            Reference::from_supersampled(&load(&dir.join(format!("big-{k:03}.png"))), 4);
        let (exact_error, kept_error) = (aa_error(exact, &reference), aa_error(&kept, &reference));
        let (exact_rms, kept_rms) = (exact_error.all.summary().rms, kept_error.all.summary().rms);
        assert!(
            kept_rms <= 1.05 * exact_rms && kept_error.mean <= 1.05 * exact_error.mean,
            "frame {k}: plane masks RMS {kept_rms}, mean {} against the exact masks' {exact_rms}, {}",
            kept_error.mean,
            exact_error.mean
        );
    }
}

#[test]
fn light_edits_change_the_picture_and_bad_edits_name_the_field() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-edits");
    let plain = dir.join("plain.png");
    assert_success(&snapshot(&plain, &[]));
    let edits = dir.join("dark.json");
    std::fs::write(
        &edits,
        r#"{"lights": [{"index": 0, "enabled": false}, {"index": 1, "enabled": false},
                       {"index": 2, "enabled": false}],
            "light_model": {"ambient": [0, 0, 0]}}"#,
    )
    .expect("write edits");
    let dark = dir.join("dark.png");
    assert_success(&snapshot(
        &dark,
        &["--lights", edits.to_str().expect("utf-8")],
    ));
    // No light and no ambient: the scene and the ground are black before the background
    // (edges blend the two).
    let image = load(&dark);
    let background = image.get_pixel(0, 0).0;
    let brightest = background[..3].iter().max().copied().unwrap_or(0);
    assert!(
        image
            .pixels()
            .all(|p| p.0[..3].iter().all(|&c| c <= brightest)),
        "the unlit scene shows something brighter than the background"
    );
    assert!(
        image.pixels().any(|p| p.0[..3] == [0, 0, 0]),
        "no black ground"
    );

    std::fs::write(&edits, r#"{"lights": [{"index": 2, "spot_cutoff": 100}]}"#).expect("write");
    let out = snapshot(
        &dir.join("bad.png"),
        &["--lights", edits.to_str().expect("utf-8")],
    );
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("lights[0].spot_cutoff"), "{stderr}");
}

#[test]
fn refuses_existing_outputs_and_bad_arguments() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-refusals");
    let out = dir.join("keep.png");
    std::fs::write(&out, b"precious").expect("write");
    let result = snapshot(&out, &[]);
    assert_eq!(result.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&result.stderr).contains("--force"));
    assert_eq!(std::fs::read(&out).expect("read"), b"precious");
    assert_success(&snapshot(&out, &["--force"]));
    assert_eq!(load(&out).dimensions(), (160, 96));

    for (extra, needle) in [
        (&["--camera", "3"][..], "has 0 cameras"),
        (&["--orbit", "0,95,1"][..], "pitch"),
        (&["--shadow-plane", "0,0,0,1"][..], "normal"),
        (&["--width", "0"][..], "size"),
    ] {
        let result = snapshot(&dir.join("never.png"), extra);
        assert!(!result.status.success(), "{extra:?} accepted");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(!dir.join("never.png").exists());
    }
    let result = snapshot(&dir.join("out.jpg"), &[]);
    assert!(String::from_utf8_lossy(&result.stderr).contains(".png"));
}

/// A successful snapshot says the exposure it used and prints no `error:` line (Mesa's
/// device-select layer printed two without XDG_RUNTIME_DIR); an existing output is
/// refused before the scene is loaded, so none of the scene's warnings are printed.
#[test]
fn a_snapshot_prints_its_exposure_no_false_error_and_refuses_early() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-messages");
    let out = dir.join("once.png");
    let run = snapshot(&out, &[]);
    assert_success(&run);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert!(
        stdout.starts_with("exposure 1.000 GL units per cd or lux"),
        "{stdout}"
    );
    assert!(stderr.contains("warning: light 2: range 12"), "{stderr}");
    assert!(!stderr.lines().any(|l| l.starts_with("error:")), "{stderr}");
    let again = snapshot(&out, &[]);
    assert_eq!(again.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(stderr.contains("exists: pass --force"), "{stderr}");
    assert!(!stderr.contains("warning:"), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn animated_snapshot(out: &Path, extra: &[&str]) -> std::process::Output {
    let scene = repo_root().join("assets/scenes/animated.gltf");
    snapshot_of(scene.to_str().expect("utf-8 path"), out, extra)
}

/// `--time` poses the bundled animated scene (two times differ, and 0 is the default),
/// `--sequence` writes its frames over the animation's duration from one camera, and
/// the animation flags refuse what they cannot do, naming it.
#[test]
fn animation_times_and_sequences_pose_the_scene() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-animation");
    let (default, zero, later) = (dir.join("d.png"), dir.join("0.png"), dir.join("2.png"));
    assert_success(&animated_snapshot(&default, &[]));
    assert_success(&animated_snapshot(&zero, &["--time", "0"]));
    assert_success(&animated_snapshot(
        &later,
        &["--animation", "show", "--time", "2"],
    ));
    assert_eq!(differing_pixels(&load(&default), &load(&zero), 0), 0);
    let moved = differing_pixels(&load(&zero), &load(&later), 8);
    assert!(moved > 300, "the pose at 2 s changed only {moved} pixels");

    // "bounce" lasts 1 s: 4 frames a second are 0, 0.25, 0.5, 0.75 and 1 s.
    let frames = dir.join("bounce.png");
    let run = animated_snapshot(&frames, &["--animation", "bounce", "--sequence", "4"]);
    assert_success(&run);
    let images: Vec<_> = (0..5)
        .map(|k| load(&dir.join(format!("bounce-{k:03}.png"))))
        .collect();
    assert!(!dir.join("bounce-005.png").exists());
    assert!(
        differing_pixels(&images[0], &images[2], 8) > 50,
        "the sphere moves"
    );
    // At 0 s and at 1 s the sphere is on the ground: the same picture.
    assert_eq!(differing_pixels(&images[0], &images[4], 0), 0);

    for (extra, needle) in [
        (
            &["--animation", "dance"][..],
            "no such animation (it has 0: show, 1: bounce)",
        ),
        (&["--time", "-1"][..], "0 or more"),
        (&["--sequence", "0"][..], "more than 0"),
        (&["--sequence", "1e6"][..], "past the limit"),
    ] {
        let result = animated_snapshot(&dir.join("never.png"), extra);
        assert!(!result.status.success(), "{extra:?} accepted");
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
    }
    let still = snapshot(&dir.join("never.png"), &["--time", "1"]);
    assert!(!still.status.success());
    assert!(String::from_utf8_lossy(&still.stderr).contains("has no animations"));
    assert!(!dir.join("never.png").exists() && !dir.join("never-000.png").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A model library `dir/lib` of `files`: (its path in the library, the repository file
/// copied there).
fn library(dir: &Path, files: &[(&str, &str)]) -> std::path::PathBuf {
    let lib = dir.join("lib");
    for (file, from) in files {
        let path = lib.join(file);
        std::fs::create_dir_all(path.parent().expect("folder")).expect("mkdir");
        std::fs::copy(repo_root().join(from), &path).expect("copy");
    }
    lib
}

/// `phong snapshot --out-dir` over a folder: each scene file named after itself under
/// the folder's name, a broken file in the middle reported by name while the files
/// after it are still written, a non-zero exit and a summary that counts both; each
/// PNG is the one a single-file snapshot of that file writes (the renderer's kept
/// pipelines and shadow masks do not leak from one scene into the next).
#[test]
fn a_batch_names_each_input_reports_a_failure_and_goes_on() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-batch");
    let lib = library(
        &dir,
        &[
            ("a/scene.gltf", "assets/scenes/default.gltf"),
            ("c/scene.gltf", "assets/fixtures/lights.gltf"),
            ("c/scene.glb.txt", "assets/fixtures/lights.gltf"),
            ("d/deep/animated.gltf", "assets/scenes/animated.gltf"),
        ],
    );
    std::fs::create_dir_all(lib.join("b")).expect("mkdir");
    std::fs::write(lib.join("b/broken.gltf"), b"{\"asset\": 7}").expect("write");
    let out = dir.join("out");
    let size = ["--width", "96", "--height", "64"];
    let mut args = vec![
        "snapshot",
        lib.to_str().expect("utf-8"),
        "--out-dir",
        out.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(&size);
    let run = run_phong(&args);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr),
    );
    assert_eq!(run.status.code(), Some(1), "{stdout}{stderr}");
    assert!(
        stdout.contains("3 of 4 inputs written (3 PNG files), 1 failed"),
        "{stdout}"
    );
    assert!(
        stderr.contains("broken.gltf: cannot load it"),
        "the failure names its file: {stderr}"
    );
    for (png, scene) in [
        ("lib/a/scene.png", "a/scene.gltf"),
        ("lib/c/scene.png", "c/scene.gltf"),
        ("lib/d/deep/animated.png", "d/deep/animated.gltf"),
    ] {
        let batch = load(&out.join(png));
        let single_png = dir.join("single.png");
        let single = run_phong(
            &[
                "snapshot",
                lib.join(scene).to_str().expect("utf-8"),
                "-o",
                single_png.to_str().expect("utf-8"),
                "--force",
            ]
            .into_iter()
            .chain(size)
            .collect::<Vec<_>>(),
        );
        assert_success(&single);
        assert_eq!(
            differing_pixels(&batch, &load(&single_png), 0),
            0,
            "{png} differs from a single snapshot of {scene}"
        );
    }
    assert!(
        !out.join("lib/b").exists(),
        "nothing written for the broken file"
    );

    // Run again: the PNGs exist, so every input fails without --force and keeps its PNG.
    let before = std::fs::read(out.join("lib/a/scene.png")).expect("read");
    let again = run_phong(&args);
    assert_eq!(again.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&again.stdout).contains("0 of 4 inputs written"),
        "{}",
        String::from_utf8_lossy(&again.stdout)
    );
    assert_eq!(
        std::fs::read(out.join("lib/a/scene.png")).expect("read"),
        before
    );

    // A turntable per input: numbered after each input's PNG.
    let turn = dir.join("turn");
    let run = run_phong(&[
        "snapshot",
        lib.join("a/scene.gltf").to_str().expect("utf-8"),
        lib.join("c").to_str().expect("utf-8"),
        "--out-dir",
        turn.to_str().expect("utf-8"),
        "--turntable",
        "2",
        "--width",
        "32",
        "--height",
        "32",
    ]);
    assert_success(&run);
    for png in [
        "scene-000.png",
        "scene-001.png",
        "c/scene-000.png",
        "c/scene-001.png",
    ] {
        assert!(turn.join(png).exists(), "{png} missing");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `-o` names one PNG: several inputs or a folder are refused with the way out.
#[test]
fn one_output_takes_one_input_file() {
    let dir = temp_dir("snapshot-one-output");
    let out = dir.join("x.png");
    let out = out.to_str().expect("utf-8");
    let scene = default_scene();
    for (inputs, needle) in [
        (vec![scene.as_str(), scene.as_str()], "--out-dir DIR for 2"),
        (
            vec![dir.to_str().expect("utf-8")],
            "is a folder: pass --out-dir",
        ),
    ] {
        let mut args = vec!["snapshot"];
        args.extend(inputs);
        args.extend(["-o", out]);
        let run = run_phong(&args);
        assert_eq!(run.status.code(), Some(1));
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(stderr.contains(needle), "{stderr}");
    }
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).expect("mkdir");
    let run = run_phong(&[
        "snapshot",
        empty.to_str().expect("utf-8"),
        "--out-dir",
        dir.join("o").to_str().expect("utf-8"),
    ]);
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no .gltf or .glb files in"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The command line `assets/thumbnailer/phong.thumbnailer` gives file managers, with
/// `%s`, `%i` and `%o` filled in as they fill them and `phong` this build's binary.
fn thumbnailer_command(size: &str, input: &str, output: &str) -> Vec<String> {
    let entry = std::fs::read_to_string(repo_root().join("assets/thumbnailer/phong.thumbnailer"))
        .expect("the .thumbnailer file");
    assert!(entry.starts_with("[Thumbnailer Entry]\n"), "{entry}");
    let field = |key: &str| {
        entry
            .lines()
            .find_map(|line| line.strip_prefix(key))
            .unwrap_or_else(|| panic!("no {key} in {entry}"))
    };
    assert_eq!(field("TryExec="), "phong");
    let types: Vec<&str> = field("MimeType=").split(';').collect();
    assert!(types.contains(&"model/gltf+json") && types.contains(&"model/gltf-binary"));
    field("Exec=")
        .split_whitespace()
        .map(|word| match word {
            "phong" => env!("CARGO_BIN_EXE_phong").to_owned(),
            "%s" => size.to_owned(),
            "%i" => input.to_owned(),
            "%o" => output.to_owned(),
            other => other.to_owned(),
        })
        .collect()
}

fn run_command(words: &[String]) -> std::process::Output {
    let args: Vec<&str> = words[1..].iter().map(String::as_str).collect();
    phong_test_support::run(&words[0], &args)
}

/// The freedesktop thumbnailer contract as the shipped entry runs it: a square PNG of
/// the asked size (the output path need not end in .png), nothing on standard output,
/// exit 0; the model framed without the ground unless asked; an existing output
/// replaced; an unreadable or broken input exits 1 and writes nothing; a bad size is a
/// usage error (2); the scene file itself is never written over.
#[test]
fn the_thumbnailer_keeps_the_freedesktop_contract() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("thumbnail");
    let out = dir.join("thumb-output");
    let out_text = out.to_str().expect("utf-8");
    std::fs::write(&out, b"stale").expect("write");
    let run = run_command(&thumbnailer_command("96", &default_scene(), out_text));
    assert_success(&run);
    assert!(
        run.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&run.stdout)
    );
    let plain = load(&out);
    assert_eq!(plain.dimensions(), (96, 96));
    let mut colours: Vec<[u8; 4]> = plain.pixels().map(|p| p.0).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(
        colours.len() > 200,
        "{} colours: a blank thumbnail?",
        colours.len()
    );
    // Without the ground, the bottom corners show the background, as the top ones do.
    let corner = |image: &image::RgbaImage, x: u32, y: u32| image.get_pixel(x, y).0;
    assert_eq!(corner(&plain, 0, 95), corner(&plain, 0, 0));
    let grounded = dir.join("grounded.png");
    let mut words = thumbnailer_command("96", &default_scene(), grounded.to_str().expect("utf-8"));
    words.push("--ground".to_owned());
    assert_success(&run_command(&words));
    let grounded = load(&grounded);
    assert_ne!(
        corner(&grounded, 0, 95),
        corner(&grounded, 0, 0),
        "the ground is drawn"
    );

    let broken = dir.join("broken.glb");
    std::fs::write(&broken, b"glTF\x02\0\0\0junk").expect("write");
    for input in [dir.join("missing.gltf"), broken, dir.clone()] {
        let never = dir.join("never.png");
        let run = run_command(&thumbnailer_command(
            "64",
            input.to_str().expect("utf-8"),
            never.to_str().expect("utf-8"),
        ));
        assert_eq!(run.status.code(), Some(1), "{}", input.display());
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(
            stderr.starts_with("phong thumbnail: cannot load"),
            "{stderr}"
        );
        assert!(!never.exists());
    }
    let run = run_command(&thumbnailer_command("0", &default_scene(), out_text));
    assert_eq!(run.status.code(), Some(2));

    let scene = dir.join("scene.gltf");
    std::fs::copy(default_scene(), &scene).expect("copy");
    let scene_text = scene.to_str().expect("utf-8");
    let run = run_command(&thumbnailer_command("64", scene_text, scene_text));
    assert_eq!(run.status.code(), Some(1));
    assert_eq!(
        std::fs::read(&scene).expect("read"),
        std::fs::read(default_scene()).expect("read"),
        "the scene is intact"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Whether GNU parallel is installed; without it the sharding test skips with a
/// message, except under CI (which installs it).
fn gnu_parallel() -> bool {
    let found = std::process::Command::new("parallel")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI needs GNU parallel (apt-get install parallel)"
        );
        eprintln!("skipping: GNU parallel is not installed");
    }
    found
}

/// The documented way to shard a library (`assets/examples/shard-with-parallel.sh`, GNU
/// parallel over its top-level folders) writes the PNGs one run writes, by the same
/// names, so that shards run on different machines merge.
#[test]
fn shards_run_by_gnu_parallel_name_their_pngs_as_one_run() {
    if !gpu() || !gnu_parallel() {
        return;
    }
    let dir = temp_dir("snapshot-shards");
    let lib = library(
        &dir,
        &[
            ("a/scene.gltf", "assets/scenes/default.gltf"),
            ("b/deep/lights.gltf", "assets/fixtures/lights.gltf"),
            ("b/deep/lights.json", "assets/examples/defaults.json"),
            ("top.gltf", "assets/fixtures/mr_metal.gltf"),
        ],
    );
    std::fs::create_dir_all(lib.join("textures")).expect("a folder without scenes");
    let size = ["--width", "32", "--height", "32"];
    let one = dir.join("one");
    let mut args = vec![
        "snapshot",
        lib.to_str().expect("utf-8"),
        "--out-dir",
        one.to_str().expect("utf-8"),
    ];
    args.extend_from_slice(&size);
    assert_success(&run_phong(&args));
    let sharded = dir.join("sharded");
    let script = repo_root().join("assets/examples/shard-with-parallel.sh");
    let run = std::process::Command::new("sh")
        .arg(&script)
        .arg(&lib)
        .arg(&sharded)
        .args(size)
        .env("PHONG", env!("CARGO_BIN_EXE_phong"))
        .output()
        .expect("run sh");
    assert_success(&run);
    let listing = |root: &Path| {
        let mut files: Vec<String> = walk(root)
            .iter()
            .map(|p| {
                p.strip_prefix(root)
                    .expect("under root")
                    .display()
                    .to_string()
            })
            .collect();
        files.sort();
        files
    };
    let names = listing(&one);
    assert_eq!(
        names,
        [
            "lib/a/scene.png",
            "lib/b/deep/lights.gltf.png",
            "lib/top.png"
        ]
    );
    assert_eq!(listing(&sharded), names);
    for name in &names {
        assert_eq!(
            differing_pixels(&load(&one.join(name)), &load(&sharded.join(name)), 0),
            0,
            "{name}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The files under `root`, recursively.
fn walk(root: &Path) -> Vec<std::path::PathBuf> {
    let mut files = Vec::new();
    for entry in std::fs::read_dir(root).expect("read_dir").flatten() {
        let path = entry.path();
        if path.is_dir() {
            files.extend(walk(&path));
        } else {
            files.push(path);
        }
    }
    files
}

/// `--aa fxaa` changes the aliased frame only along edges: some pixels, few of them (the
/// flat interiors keep their colour); the default (`auto`) is FXAA on a CPU adapter and
/// 4x MSAA on a GPU, pixel for pixel, and the report says which it drew.
#[test]
fn fxaa_smooths_the_edges_of_an_aliased_frame() {
    if !gpu() {
        return;
    }
    let dir = temp_dir("snapshot-fxaa");
    let (aliased, smoothed) = (dir.join("aliased.png"), dir.join("fxaa.png"));
    assert_success(&snapshot(&aliased, &["--aa", "none"]));
    assert_success(&snapshot(&smoothed, &["--antialiasing", "fxaa"]));
    let (auto, msaa) = (dir.join("auto.png"), dir.join("msaa.png"));
    let said = snapshot(&auto, &[]);
    assert_success(&said);
    assert_success(&snapshot(&msaa, &["--aa", "msaa"]));
    let said = String::from_utf8_lossy(&said.stdout).into_owned();
    let on_cpu = said.contains("Cpu)");
    let (auto, expected) = (load(&auto), load(if on_cpu { &smoothed } else { &msaa }));
    assert_eq!(differing_pixels(&auto, &expected, 0), 0, "{said}");
    assert!(
        said.contains(if on_cpu { "FXAA on" } else { "4x MSAA on" }),
        "{said}"
    );
    let (aliased, smoothed) = (load(&aliased), load(&smoothed));
    let changed = differing_pixels(&aliased, &smoothed, 2);
    let pixels = (aliased.width() * aliased.height()) as usize;
    assert!(changed > 20, "FXAA changed {changed} pixels");
    assert!(
        changed < pixels / 5,
        "FXAA changed {changed} of {pixels} pixels"
    );
    let unknown = snapshot(&dir.join("never.png"), &["--aa", "ssaa"]);
    assert_eq!(unknown.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
