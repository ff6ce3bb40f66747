//! Helpers shared by the run tests.

use feather::run::{run_scene, RunFailure, RunOptions, RunSummary};
use feather::scene::Scene;
use std::path::Path;

/// Runs `scene` into `out` on a pool of `threads` threads.
pub fn run_with_threads(scene: &Scene, threads: usize, out: &Path) -> Result<RunSummary, RunFailure> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let options = RunOptions { out: out.to_path_buf(), progress: false, resume: false };
    pool.install(|| run_scene(scene, &options))
}

/// Asserts that each of the files `names` is byte for byte the same in `a` and `b`.
pub fn same_files(a: &Path, b: &Path, names: &[&str]) {
    for name in names {
        let (x, y) = (std::fs::read(a.join(name)).unwrap(), std::fs::read(b.join(name)).unwrap());
        assert!(x == y, "{name} differs between {} and {}", a.display(), b.display());
    }
}
