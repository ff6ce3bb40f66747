//! Output that cannot be written — a read-only folder, a disk that fills during
//! the run — ends the run with exit code 1 and one line naming the file; every
//! snapshot and checkpoint already complete stays readable, and a resume once
//! there is room again ends byte for byte as a run that never failed.
//!
//! A full disk is a size-limited tmpfs where this process may mount one (as
//! root) and otherwise a file that is a link to /dev/full, which fails every
//! write with "no space left on device".

use feather::io::output::{read_checkpoint, read_snapshot};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A point explosion with twenty snapshots of about 140 kB.
const SCENE: &str = r#"
name = "full_disk"
[domain]
min = [-0.5, -0.5]
max = [0.5, 0.5]
periodic = [true, true]
[initial_conditions]
kind = "sedov_blast"
lattice = "hexagonal"
particles_across = 40
density = 1.0
pressure = 1e-6
energy = 1.0
[eos]
kind = "ideal_gas"
gamma = 1.6666666666666667
[time]
end = 0.01
[output]
snapshot_interval = 0.0005
"#;

fn feather_run(scene: &Path, out: &Path, resume: bool) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_feather"));
    command.args(["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", "1"]);
    if resume {
        command.arg("--resume");
    }
    command.output().unwrap()
}

/// Asserts exit code 1 and one line of error that names a file in `folder`.
fn failed_naming_a_file(output: &Output, folder: &Path, why: &str) -> String {
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert_eq!(output.status.code(), Some(1), "stderr: {stderr}");
    let last = stderr.trim_end().lines().last().unwrap_or("");
    assert!(last.starts_with("error: ") && last.contains(&folder.display().to_string()), "stderr: {stderr}");
    assert!(last.to_lowercase().contains(why), "expected `{why}` in: {last}");
    assert!(!stderr.contains("panicked"), "stderr: {stderr}");
    last.to_string()
}

/// A tmpfs mounted on `at` with `options`, unmounted on drop; None where mounting is not allowed.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(at: &Path, options: &str) -> Option<Self> {
        std::fs::create_dir_all(at).unwrap();
        let status = Command::new("mount").args(["-t", "tmpfs", "-o", options, "tmpfs"]).arg(at).output();
        status.ok().filter(|o| o.status.success()).map(|_| Tmpfs(at.to_path_buf()))
    }

    fn remount(&self, options: &str) {
        let output = Command::new("mount").args(["-o", &format!("remount,{options}")]).arg(&self.0).output().unwrap();
        assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// The files of a run folder that a resume must reproduce.
fn run_files(folder: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(folder)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".npz") || n == "conserved.csv")
        .collect();
    names.sort();
    names
}

#[test]
fn a_full_disk_stops_the_run_with_code_1_and_a_resume_continues_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let reference = dir.path().join("reference");
    assert!(feather_run(&scene, &reference, false).status.success());

    let disk = dir.path().join("disk");
    let tmpfs = Tmpfs::mount(&disk, "size=1m");
    let out = disk.join("run");
    if tmpfs.is_none() {
        // No mount here: the sixth snapshot's file is a link to /dev/full.
        std::fs::create_dir_all(&out).unwrap();
        std::os::unix::fs::symlink("/dev/full", out.join("snapshot_0006.npz.tmp")).unwrap();
    }
    let failed = feather_run(&scene, &out, false);
    let message = failed_naming_a_file(&failed, &out, "no space left");
    eprintln!("{} disk: {message}", if tmpfs.is_some() { "1 MB tmpfs" } else { "/dev/full" });

    let complete = run_files(&out);
    let snapshots: Vec<&String> = complete.iter().filter(|n| n.starts_with("snapshot_")).collect();
    assert!(snapshots.len() >= 2 && complete.contains(&"checkpoint.npz".to_string()), "{complete:?}");
    assert!(snapshots.len() < 21, "the disk never filled: {complete:?}");
    for name in &snapshots {
        read_snapshot(&out.join(name)).unwrap_or_else(|e| panic!("{name} is not readable: {e}"));
    }
    let checkpoint = read_checkpoint(&out.join("checkpoint.npz")).unwrap();
    assert!(checkpoint.snapshots >= 1 && checkpoint.snapshots <= snapshots.len());

    match &tmpfs {
        Some(disk) => disk.remount("size=64m"),
        None => std::fs::remove_file(out.join("snapshot_0006.npz.tmp")).unwrap(),
    }
    let resumed = feather_run(&scene, &out, true);
    assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
    let names = run_files(&reference);
    assert_eq!(run_files(&out), names);
    for name in &names {
        let same = std::fs::read(reference.join(name)).unwrap() == std::fs::read(out.join(name)).unwrap();
        assert!(same, "{name} differs after the resume");
    }
}

#[test]
fn a_read_only_output_folder_is_exit_code_1_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, SCENE).unwrap();
    let galaxy = dir.path().join("galaxy.toml");
    std::fs::write(&galaxy, include_str!("../../scenes/default.toml")).unwrap();
    let folder = dir.path().join("read_only");
    let tmpfs = Tmpfs::mount(&folder, "ro,size=1m");
    if tmpfs.is_none() {
        std::fs::create_dir_all(&folder).unwrap();
        let mut permissions = std::fs::metadata(&folder).unwrap().permissions();
        std::os::unix::fs::PermissionsExt::set_mode(&mut permissions, 0o555);
        std::fs::set_permissions(&folder, permissions).unwrap();
    }
    let why = if tmpfs.is_some() { "read-only file system" } else { "permission denied" };
    for scene in [&scene, &galaxy] {
        let out = folder.join("run");
        let failed = feather_run(scene, &out, false);
        failed_naming_a_file(&failed, &out, why);
    }
}
