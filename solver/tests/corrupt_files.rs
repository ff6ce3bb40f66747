//! A checkpoint or snapshot cut short or with a bit flipped, as a crash or a bad
//! disk leaves it, reads as an error that names the file, or (where the flip
//! hit bytes that carry no data, such as a header's timestamp) as exactly the
//! original state; never a panic and never a different state.

use feather::io::output::{read_checkpoint, read_snapshot};
use feather::run::{run_scene, RunOptions};
use feather::scene::Scene;
use std::path::{Path, PathBuf};

const SCENE: &str = r#"
name = "corrupt"
[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
periodic = [true, true]
[initial_conditions]
kind = "lattice"
lattice = "hexagonal"
particles_across = 8
density = 1.0
jitter = 0.3
seed = 2
pressure = 1.0
[eos]
kind = "ideal_gas"
gamma = 1.4
[time]
end = 0.02
[output]
snapshot_interval = 0.01
"#;

/// A finished run's folder: its checkpoint and snapshots to corrupt.
fn finished_run(dir: &Path) -> PathBuf {
    let out = dir.join("run");
    let scene = Scene::from_toml_str(SCENE, "corrupt scene").unwrap();
    run_scene(&scene, &RunOptions { out: out.clone(), progress: false, resume: false }).unwrap();
    out
}

/// Every state read back from a damaged copy of `original` (as `read` shows it)
/// is an error naming the copy or the original state itself; returns (errors,
/// unchanged reads).
fn damaged_copies<T: std::fmt::Debug>(
    original: &Path,
    copy: &Path,
    read: impl Fn(&Path) -> std::io::Result<T>,
    damages: impl Iterator<Item = Vec<u8>>,
) -> (usize, usize) {
    let intact = format!("{:?}", read(original).unwrap());
    let (mut errors, mut unchanged) = (0, 0);
    for (k, bytes) in damages.enumerate() {
        std::fs::write(copy, &bytes).unwrap();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| read(copy)));
        let outcome = outcome.unwrap_or_else(|_| panic!("reading {} panicked", copy.display()));
        match outcome {
            Err(e) => {
                let message = e.to_string();
                assert!(message.contains(&copy.display().to_string()), "the error does not name the file: {message}");
                assert!(!message.contains('\n'), "{message}");
                errors += 1;
            }
            Ok(state) => {
                assert!(format!("{state:?}") == intact, "damaged copy {k} read as a different state");
                unchanged += 1;
            }
        }
    }
    (errors, unchanged)
}

fn truncations(bytes: &[u8]) -> impl Iterator<Item = Vec<u8>> + '_ {
    (0..bytes.len()).step_by(7).map(|len| bytes[..len].to_vec())
}

/// One bit flipped in every byte of the file (which bit cycles with the byte).
fn bit_flips(bytes: &[u8]) -> impl Iterator<Item = Vec<u8>> + '_ {
    (0..bytes.len()).map(|k| {
        let mut flipped = bytes.to_vec();
        flipped[k] ^= 1 << (k % 8);
        flipped
    })
}

#[test]
fn damaged_checkpoints_and_snapshots_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = finished_run(dir.path());
    let copy = dir.path().join("damaged.npz");
    for (name, is_checkpoint) in [("checkpoint.npz", true), ("snapshot_0001.npz", false)] {
        let original = out.join(name);
        let bytes = std::fs::read(&original).unwrap();
        let read = |path: &Path| -> std::io::Result<String> {
            if is_checkpoint {
                read_checkpoint(path).map(|c| format!("{c:?}"))
            } else {
                read_snapshot(path).map(|s| format!("{s:?}"))
            }
        };
        let (cut_errors, cut_unchanged) = damaged_copies(&original, &copy, read, truncations(&bytes));
        assert_eq!(cut_unchanged, 0, "{name}: a truncated copy read as whole");
        let (flip_errors, flip_unchanged) = damaged_copies(&original, &copy, read, bit_flips(&bytes));
        eprintln!(
            "{name} ({} bytes): {cut_errors} truncations, all errors; {} bit flips: {flip_errors} errors, \
             {flip_unchanged} read as the intact state",
            bytes.len(),
            bytes.len()
        );
        assert!(flip_errors > bytes.len() * 9 / 10, "{name}: only {flip_errors} of {} flips detected", bytes.len());
    }
}
