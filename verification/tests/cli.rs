//! The `feather` command: bad input exits with code 2 and one line, no panic.

use std::process::Command;

/// A valid scene to break.
const GOOD: &str = include_str!("../../scenes/relaxing_lattice.toml");

#[test]
fn cli_exits_with_code_2_on_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    assert!(GOOD.contains("end = 1.0"));
    std::fs::write(&bad, GOOD.replace("end = 1.0", "end = -1.0")).unwrap();
    let missing = dir.path().join("missing.toml");
    for path in [&bad, &missing] {
        let out = Command::new(env!("CARGO_BIN_EXE_feather"))
            .args(["run", path.to_str().unwrap(), "--out", dir.path().join("out").to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "stderr: {stderr}");
        assert!(stderr.starts_with("error: "), "stderr: {stderr}");
        assert!(!stderr.contains("panicked"));
    }
}

/// `--resume` continues a run to a later end, and refuses an earlier one with
/// code 2 and one line.
#[test]
fn resume_extends_a_run_and_refuses_to_shorten_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = |end: &str| {
        let scene = dir.path().join(format!("scene-{end}.toml"));
        std::fs::write(&scene, GOOD.replace("end = 1.0", &format!("end = {end}"))).unwrap();
        Command::new(env!("CARGO_BIN_EXE_feather"))
            .args(["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume", "--threads", "1"])
            .output()
            .unwrap()
    };
    assert_eq!(run("0.02").status.code(), Some(0));
    assert_eq!(run("0.04").status.code(), Some(0));
    let shorter = run("0.01");
    let stderr = String::from_utf8_lossy(&shorter.stderr);
    assert_eq!(shorter.status.code(), Some(2), "stderr: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "stderr: {stderr}");
    assert!(stderr.contains("may only extend"), "stderr: {stderr}");
}
