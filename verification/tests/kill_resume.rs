//! A run killed with SIGKILL at any moment — between steps or while it writes a
//! snapshot, the checkpoint or `conserved.csv` — and resumed with `--resume`
//! ends with every snapshot, the checkpoint and `conserved.csv` byte for byte
//! those of the run that was never stopped: with global and individual time
//! steps, on 1 and 2 threads.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A point explosion with twenty snapshots, so that a checkpoint is written
/// every few tenths of a second; `{steps}` is the `[time]` line of the kind of
/// time step.
fn scene(steps: &str) -> String {
    format!(
        r#"
name = "kill"
[domain]
min = [-0.5, -0.5]
max = [0.5, 0.5]
periodic = [true, true]
[initial_conditions]
kind = "sedov_blast"
lattice = "hexagonal"
particles_across = 64
density = 1.0
pressure = 1e-6
energy = 1.0
[eos]
kind = "ideal_gas"
gamma = 1.6666666666666667
[time]
end = 0.03
{steps}
[output]
snapshot_interval = 0.0015
"#
    )
}

fn start(scene: &Path, out: &Path, threads: usize) -> Child {
    Command::new(env!("CARGO_BIN_EXE_feather"))
        .args(["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--resume"])
        .args(["--threads", &threads.to_string()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// Whether a file is being written (its temporary name exists).
fn writing(out: &Path) -> bool {
    std::fs::read_dir(out).is_ok_and(|entries| {
        entries.filter_map(Result::ok).any(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.ends_with(".tmp") || name.ends_with(".partial")
        })
    })
}

/// The same sequence of kill moments on every machine (xorshift64).
struct Moments(u64);

impl Moments {
    fn next_fraction(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Kills a run of `steps` on `threads` threads `kills` times, half of them
/// at a random moment of its run time and half as soon as it is seen writing a
/// file, resumes it to the end, and compares its files with an uninterrupted
/// run. Returns how many kills left a file half written.
fn killed_runs_resume_bit_for_bit(steps: &str, threads: usize, kills: usize, seed: u64) -> usize {
    let dir = tempfile::tempdir().unwrap();
    let scene_path = dir.path().join("scene.toml");
    std::fs::write(&scene_path, scene(steps)).unwrap();
    let (reference, killed) = (dir.path().join("reference"), dir.path().join("killed"));
    let clock = Instant::now();
    assert!(start(&scene_path, &reference, threads).wait().unwrap().success());
    let run_time = clock.elapsed();

    let mut moments = Moments(seed);
    let mut half_written = 0;
    for k in 0..kills {
        let mut child = start(&scene_path, &killed, threads);
        let begun = Instant::now();
        if k % 2 == 0 {
            std::thread::sleep(run_time.mul_f64(moments.next_fraction()));
        } else {
            // Skip a random number of writes, then kill at the first sight of the next.
            let mut skip = (moments.next_fraction() * 4.0) as usize;
            let mut was_writing = false;
            while begun.elapsed() < 2 * run_time {
                let now_writing = writing(&killed);
                if now_writing && !was_writing {
                    if skip == 0 {
                        break;
                    }
                    skip -= 1;
                }
                was_writing = now_writing;
                std::thread::sleep(Duration::from_micros(50));
            }
        }
        child.kill().unwrap();
        child.wait().unwrap();
        if writing(&killed) {
            half_written += 1;
        }
    }
    let status = start(&scene_path, &killed, threads).wait().unwrap();
    assert!(status.success(), "{steps}, {threads} threads: the last resume failed");

    let mut names: Vec<String> = std::fs::read_dir(&reference)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".npz") || n == "conserved.csv")
        .collect();
    names.sort();
    assert_eq!(names.len(), 23, "{names:?}");
    for name in &names {
        let (a, b) = (std::fs::read(reference.join(name)).unwrap(), std::fs::read(killed.join(name)).unwrap());
        assert!(a == b, "{steps}, {threads} threads: {name} differs after {kills} kills");
    }
    half_written
}

#[test]
fn a_run_killed_anywhere_with_global_steps_resumes_bit_for_bit() {
    let steps = "steps = \"global\"";
    let half_written = killed_runs_resume_bit_for_bit(steps, 1, 6, 0x9e37_79b9_7f4a_7c15)
        + killed_runs_resume_bit_for_bit(steps, 2, 6, 0xd1b5_4a32_d192_ed03);
    eprintln!("global steps: 12 kills, {half_written} of them with a file half written");
    assert!(half_written >= 2, "only {half_written} kills landed inside a write");
}

#[test]
fn a_run_killed_anywhere_with_individual_steps_resumes_bit_for_bit() {
    let steps = "steps = \"individual\"";
    let half_written = killed_runs_resume_bit_for_bit(steps, 1, 6, 0x2545_f491_4f6c_dd1d)
        + killed_runs_resume_bit_for_bit(steps, 2, 6, 0x5851_f42d_4c95_7f2d);
    eprintln!("individual steps: 12 kills, {half_written} of them with a file half written");
    assert!(half_written >= 2, "only {half_written} kills landed inside a write");
}
