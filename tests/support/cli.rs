//! Helpers for tests that run the `phong` binary (only crates that build it).

/// Runs the `phong` binary of the test's crate with `args`.
#[allow(dead_code)]
pub fn run_phong(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_phong"))
        .args(args)
        .output()
        .expect("run phong")
}

/// Fails with the command's standard error unless it succeeded.
#[allow(dead_code)]
pub fn assert_success(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
