//! End-to-end test of `phong bench --quick`: the report, its CSV and its plots are
//! written, every section is there with measured rows, and an existing report is kept
//! unless --force. Uses the real models of `../shared` (skipped without it, failing
//! under CI) and the GPU adapter (lavapipe in CI).

use phong_test_support::assert_success;
use phong_test_support::{repo_root, shared_dir, temp_dir};

/// Runs this crate's `phong` binary with `args`.
fn run_phong(args: &[&str]) -> std::process::Output {
    phong_test_support::run(env!("CARGO_BIN_EXE_phong"), args)
}

#[test]
fn quick_report_has_every_section_its_csv_and_plots_and_keeps_an_old_report() {
    let Some(shared) = shared_dir("the speed-against-error report") else {
        return;
    };
    let out = temp_dir("bench");
    let out_str = out.to_str().expect("utf-8 path");
    let shared_str = shared.to_str().expect("utf-8 path");
    let scene = repo_root().join("assets/scenes/default.gltf");
    let scene_str = scene.to_str().expect("utf-8 path");
    let run = run_phong(&[
        "bench", "--quick", "--out", out_str, "--shared", shared_str, "--scene", scene_str,
    ]);
    assert_success(&run);
    let md = std::fs::read_to_string(out.join("ACCURACY.md")).expect("ACCURACY.md");
    // Without an adapter the report leaves the GPU sections out and says so; CI has
    // lavapipe, so there that is a failure.
    let gpu = !md.contains("No GPU adapter");
    assert!(
        gpu || std::env::var_os("CI").is_none(),
        "CI needs a GPU adapter"
    );
    if !gpu {
        eprintln!("no GPU adapter: the GPU sections are not checked");
    }
    let gpu_headings = [
        "## GPU shading: per vertex against per fragment",
        "## GPU: specialised against generic pipelines",
        "## GPU: light culling thresholds",
        "## Anti-aliasing: 4x MSAA, FXAA and none",
    ];
    for heading in gpu_headings.iter().filter(|_| gpu).chain(&[
        "## CPU lighting",
        "## Falloff: GL fit against exact KHR_lights_punctual",
        "## Material mapping against the glTF reference BRDF",
        "## Stability: Shadow matrix: point light close to the plane",
        "## Stability: Spot cones: narrow KHR cones in f32",
    ]) {
        assert!(md.contains(heading), "missing {heading}");
    }
    assert!(md.contains("FlightHelmet"), "the real models are measured");
    assert!(
        md.contains("bundled default scene"),
        "the bundled scene is measured"
    );
    // Every plot the report links exists and is an SVG document.
    let mut plots = 0;
    for link in md.split("](accuracy/").skip(1) {
        let file = &link[..link.find(')').expect("link end")];
        let svg = std::fs::read_to_string(out.join("accuracy").join(file)).expect(file);
        assert!(svg.starts_with("<svg"), "{file}");
        plots += 1;
    }
    assert!(plots >= if gpu { 14 } else { 10 }, "{plots} plots");
    // One CSV row per measurement, with times and errors.
    let csv = std::fs::read_to_string(out.join("accuracy/results.csv")).expect("CSV");
    let rows: Vec<&str> = csv.lines().collect();
    assert!(rows[0].starts_with("section,case,variant"));
    assert!(rows.len() > 100, "{} CSV rows", rows.len());
    assert!(
        rows.iter()
            .any(|r| r.starts_with("cpu,") && r.contains("SIMD"))
    );

    // A second run without --force keeps the report and says why.
    let before = std::fs::read(out.join("ACCURACY.md")).expect("read");
    let again = run_phong(&["bench", "--quick", "--out", out_str, "--shared", shared_str]);
    assert!(!again.status.success());
    let stderr = String::from_utf8_lossy(&again.stderr);
    assert!(stderr.contains("--force"), "{stderr}");
    assert_eq!(
        std::fs::read(out.join("ACCURACY.md")).expect("read"),
        before
    );
    let _ = std::fs::remove_dir_all(&out);
}
