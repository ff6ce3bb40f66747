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

/// An unknown scheme configuration is refused before anything runs.
#[test]
fn an_unknown_scheme_configuration_is_code_2_and_one_line() {
    let dir = tempfile::tempdir().unwrap();
    for command in ["verify", "report"] {
        let out = Command::new(env!("CARGO_BIN_EXE_feather"))
            .args([command, "--schemes", "sph,sph+wendland_c8", "--out", dir.path().to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{command}: {stderr}");
        assert_eq!(stderr.trim_end().lines().count(), 1, "{command}: {stderr}");
        assert!(stderr.contains("unknown ingredient `wendland_c8`"), "{command}: {stderr}");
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

/// A `--resume` from a checkpoint cut short, or of a galaxy run whose earlier
/// snapshot (analysed again on a resume) has a bit flipped, exits with code 2
/// and one line naming the damaged file.
#[test]
fn resume_from_a_damaged_checkpoint_or_snapshot_is_code_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let galaxy = include_str!("../../scenes/default.toml").replace("particles = 4000", "particles = 300");
    let cases = [
        ("lattice", GOOD.replace("end = 1.0", "end = 0.02"), "checkpoint.npz"),
        ("galaxy", galaxy.replace("end = 0.1840878", "end = 0.0153"), "run/snapshot_0001.npz"),
    ];
    for (name, text, damaged) in cases {
        let out = dir.path().join(name);
        let run = |end_factor: &str| {
            let scene = dir.path().join(format!("{name}-{end_factor}.toml"));
            let end = text.lines().find(|l| l.starts_with("end = ")).unwrap().to_string();
            let value: f64 = end["end = ".len()..].parse().unwrap();
            let factor: f64 = end_factor.parse().unwrap();
            std::fs::write(&scene, text.replace(&end, &format!("end = {}", value * factor))).unwrap();
            Command::new(env!("CARGO_BIN_EXE_feather"))
                .args(["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume", "--threads", "1"])
                .output()
                .unwrap()
        };
        assert_eq!(run("1").status.code(), Some(0), "{name}");
        let path = out.join(damaged);
        let mut bytes = std::fs::read(&path).unwrap();
        if damaged == "checkpoint.npz" {
            bytes.truncate(bytes.len() / 2);
        } else {
            let k = bytes.len() / 3;
            bytes[k] ^= 0x10;
        }
        std::fs::write(&path, bytes).unwrap();
        let resumed = run("2");
        let stderr = String::from_utf8_lossy(&resumed.stderr);
        assert_eq!(resumed.status.code(), Some(2), "{name}: {stderr}");
        let last = stderr.trim_end().lines().last().unwrap_or("");
        assert!(last.starts_with("error: ") && last.contains(&path.display().to_string()), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
}

/// A scene asking for HDF5 snapshots, run by a build without the `hdf5`
/// feature, is refused before it starts with code 2 and one line naming the feature.
#[cfg(not(feature = "hdf5"))]
#[test]
fn hdf5_snapshots_without_the_feature_are_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let scene = include_str!("../../scenes/kelvin_helmholtz_hdf5.toml");
    let path = dir.path().join("hdf5.toml");
    std::fs::write(&path, scene).unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_feather"))
        .args(["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "stderr: {stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "stderr: {stderr}");
    assert!(stderr.contains("feather-verify/hdf5"), "stderr: {stderr}");
    assert!(!out.exists(), "the run started");
}
