//! Final-state hashes: one 64-bit FNV-1a hash of each run's last snapshot, so that
//! a rerun can be checked bit for bit against a report.

use feather::io::output::read_snapshot;
use feather::particles::Particles;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The hash of one run's final state.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StateHash {
    /// The run folder, relative to the report folder.
    pub run: String,
    /// The snapshot hashed (the run's last, at its end time).
    pub snapshot: String,
    pub particles: usize,
    /// 16 hex digits.
    pub hash: String,
}

/// FNV-1a (Fowler, Noll & Vo) over 64-bit words.
struct Fnv1a(u64);

impl Fnv1a {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn word(&mut self, word: u64) {
        for byte in word.to_le_bytes() {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// The hash of time, step and every particle's id, position, velocity, mass, h,
/// density, pressure and internal energy, taken in order of id (so the cell
/// order of the particles does not enter), over the bits of each f64.
pub fn hash_state(particles: &Particles, time: f64, step: u64) -> u64 {
    let mut order: Vec<usize> = (0..particles.len()).collect();
    order.sort_by_key(|&i| particles.id[i]);
    let mut hash = Fnv1a::new();
    hash.word(time.to_bits());
    hash.word(step);
    for i in order {
        hash.word(particles.id[i]);
        for value in [
            particles.position[i].x,
            particles.position[i].y,
            particles.velocity[i].x,
            particles.velocity[i].y,
            particles.mass[i],
            particles.h[i],
            particles.density[i],
            particles.pressure[i],
            particles.internal_energy.get(i).copied().unwrap_or(0.0),
        ] {
            hash.word(value.to_bits());
        }
    }
    hash.0
}

/// Hashes the last snapshot of every run folder (a folder holding
/// `snapshot_NNNN.npz`) under `root`, sorted by folder.
pub fn hash_runs(root: &Path) -> Result<Vec<StateHash>, String> {
    let mut folders = Vec::new();
    collect_run_folders(root, &mut folders)?;
    folders.sort();
    folders
        .into_iter()
        .map(|(folder, snapshot)| {
            let (particles, time, step) =
                read_snapshot(&snapshot).map_err(|e| format!("cannot read {}: {e}", snapshot.display()))?;
            let relative = folder.strip_prefix(root).unwrap_or(&folder);
            Ok(StateHash {
                run: relative.display().to_string(),
                snapshot: snapshot.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default(),
                particles: particles.len(),
                hash: format!("{:016x}", hash_state(&particles, time, step)),
            })
        })
        .collect()
}

/// Adds (folder, its last snapshot) for `dir` and every folder below it.
fn collect_run_folders(dir: &Path, found: &mut Vec<(PathBuf, PathBuf)>) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    let mut last_snapshot: Option<PathBuf> = None;
    for entry in entries {
        let path = entry.map_err(|e| format!("cannot list {}: {e}", dir.display()))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        if path.is_dir() {
            collect_run_folders(&path, found)?;
        } else if name.starts_with("snapshot_")
            && name.ends_with(".npz")
            && last_snapshot.as_ref().is_none_or(|l| path > *l)
        {
            last_snapshot = Some(path);
        }
    }
    if let Some(snapshot) = last_snapshot {
        found.push((dir.to_path_buf(), snapshot));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::hash_state;
    use feather::ic::lattice::{Lattice, LatticeKind};

    #[test]
    fn the_hash_ignores_particle_order_and_sees_one_bit() {
        let lattice = Lattice { kind: LatticeKind::Square, nx: 8, density: 1.0, jitter: 0.1, seed: 3 };
        let particles = lattice.build([0.0, 0.0], [1.0, 1.0], 32.0);
        let base = hash_state(&particles, 0.5, 10);
        let mut reversed = particles.clone();
        let order: Vec<u32> = (0..particles.len() as u32).rev().collect();
        reversed.permute(&order, &mut Default::default());
        assert_eq!(hash_state(&reversed, 0.5, 10), base);
        let mut nudged = particles.clone();
        nudged.velocity[5].y = f64::from_bits(nudged.velocity[5].y.to_bits() ^ 1);
        assert_ne!(hash_state(&nudged, 0.5, 10), base);
        assert_ne!(hash_state(&particles, 0.5, 11), base);
    }
}
