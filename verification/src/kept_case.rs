//! A sweep case kept in `results/`: its `result.json` and `analysis.csv`, and
//! for the cases a montage draws a coarse copy of its map at the comparison
//! time, so a study run in chunks can draw its montage again without the
//! scratch folder that holds the full maps and snapshots.

use feather::analysis::{MapGrid, SurfaceDensityMap};
use feather::io::npz::{read_f64, NpzWriter};
use std::path::Path;

/// The kept coarse copy of a case's comparison-time map.
pub const KEPT_MAP: &str = "comparison_map.npz";

/// Pixels of the full map averaged into one pixel of the kept copy, along each
/// axis: the default 400^2 map becomes 100^2 (80 kB), enough for a montage panel.
pub const KEPT_MAP_COARSENING: usize = 4;

/// The small files a kept case copies.
const KEPT_FILES: [&str; 2] = ["result.json", "analysis.csv"];

/// A surface-density map as a case writes it (`crate::galaxy`): `sigma` with
/// shape (ny, nx), row 0 at y_min, over `extent` = [x_min, x_max, y_min, y_max] kpc.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseMap {
    pub nx: usize,
    pub ny: usize,
    pub sigma: Vec<f64>,
    pub extent: [f64; 4],
    pub time_myr: f64,
}

impl CaseMap {
    /// Reads a map file (`map_NNNN.npz` or [`KEPT_MAP`]).
    pub fn read(path: &Path) -> Result<Self, String> {
        let read = |name: &str| read_f64(path, name).map_err(|e| format!("{}: {e}", path.display()));
        let (shape, sigma) = read("sigma")?;
        let [ny, nx] = shape[..] else { return Err(format!("{}: sigma is not a 2D array", path.display())) };
        let extent: [f64; 4] =
            read("extent")?.1.try_into().map_err(|_| format!("{}: extent has not 4 values", path.display()))?;
        let time_myr = read("time_myr")?.1.first().copied().ok_or_else(|| format!("{}: no time", path.display()))?;
        Ok(Self { nx, ny, sigma, extent, time_myr })
    }

    pub fn write(&self, path: &Path) -> Result<(), String> {
        let write = || -> std::io::Result<()> {
            let mut w = NpzWriter::create(path)?;
            w.add_f64("sigma", &[self.ny, self.nx], &self.sigma)?;
            w.add_f64("extent", &[4], &self.extent)?;
            w.add_f64("time_myr", &[], &[self.time_myr])?;
            w.finish()
        };
        write().map_err(|e| format!("cannot write {}: {e}", path.display()))
    }

    /// The map as the analysis takes it.
    pub fn surface_density(self) -> SurfaceDensityMap {
        let [x_min, x_max, y_min, y_max] = self.extent;
        SurfaceDensityMap { grid: MapGrid { x_min, x_max, y_min, y_max, nx: self.nx, ny: self.ny }, values: self.sigma }
    }

    /// The map with each `factor` x `factor` block of pixels replaced by its
    /// mean (which keeps the mass), over the same extent.
    pub fn coarsened(&self, factor: usize) -> Result<Self, String> {
        if factor == 0 || !self.nx.is_multiple_of(factor) || !self.ny.is_multiple_of(factor) {
            return Err(format!("a {} x {} map cannot be coarsened {factor} times", self.nx, self.ny));
        }
        let (nx, ny) = (self.nx / factor, self.ny / factor);
        let mut sigma = vec![0.0; nx * ny];
        for row in 0..self.ny {
            for column in 0..self.nx {
                sigma[(row / factor) * nx + column / factor] += self.sigma[row * self.nx + column];
            }
        }
        let block = (factor * factor) as f64;
        sigma.iter_mut().for_each(|v| *v /= block);
        Ok(Self { nx, ny, sigma, ..self.clone() })
    }
}

/// The comparison-time map of the case in `dir`: the full `map_NNNN.npz` at the
/// `comparison.index` of its `result.json`, else the kept coarse copy. None when
/// the case has no result or neither map.
pub fn comparison_map(dir: &Path) -> Result<Option<CaseMap>, String> {
    let result_path = dir.join("result.json");
    let Ok(text) = std::fs::read_to_string(&result_path) else { return Ok(None) };
    let result: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", result_path.display()))?;
    let index = result["comparison"]["index"]
        .as_u64()
        .ok_or_else(|| format!("{}: no comparison.index", result_path.display()))?;
    let full = dir.join(format!("map_{index:04}.npz"));
    let kept = dir.join(KEPT_MAP);
    match (full.exists(), kept.exists()) {
        (true, _) => CaseMap::read(&full).map(Some),
        (false, true) => CaseMap::read(&kept).map(Some),
        (false, false) => Ok(None),
    }
}

/// Keeps the finished case in `from` in `to`: its small files and, with
/// `with_map`, the coarse copy of its comparison map. Ok(false), and nothing
/// written, when the case has not finished (no `result.json`).
pub fn keep_case(from: &Path, to: &Path, with_map: bool) -> Result<bool, String> {
    if !from.join("result.json").exists() {
        return Ok(false);
    }
    let map = if with_map {
        let map = comparison_map(from)?.ok_or_else(|| format!("{}: the comparison map is missing", from.display()))?;
        Some(map.coarsened(KEPT_MAP_COARSENING)?)
    } else {
        None
    };
    std::fs::create_dir_all(to).map_err(|e| format!("cannot create {}: {e}", to.display()))?;
    for name in KEPT_FILES {
        let (source, target) = (from.join(name), to.join(name));
        std::fs::copy(&source, &target)
            .map_err(|e| format!("cannot copy {} to {}: {e}", source.display(), target.display()))?;
    }
    if let Some(map) = map {
        map.write(&to.join(KEPT_MAP))?;
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(nx: usize, ny: usize) -> CaseMap {
        let sigma = (0..nx * ny).map(|k| (k % 5) as f64 + 0.5 * (k / nx) as f64).collect();
        CaseMap { nx, ny, sigma, extent: [-6.0, 6.0, -3.0, 3.0], time_myr: 74.8 }
    }

    #[test]
    fn coarsening_averages_blocks_and_keeps_the_mass() {
        let fine = map(8, 4);
        let coarse = fine.coarsened(2).unwrap();
        assert_eq!((coarse.nx, coarse.ny, coarse.extent), (4, 2, fine.extent));
        let block = |r: usize, c: usize| fine.sigma[r * 8 + c];
        let expected = (block(2, 2) + block(2, 3) + block(3, 2) + block(3, 3)) / 4.0;
        assert_eq!(coarse.sigma[4 + 1], expected);
        let total = |m: &CaseMap| m.sigma.iter().sum::<f64>() / (m.nx * m.ny) as f64;
        assert!((total(&coarse) - total(&fine)).abs() < 1e-12);
        let e = fine.coarsened(3).unwrap_err();
        assert!(e.contains("8 x 4") && e.contains('3'), "{e}");
    }

    #[test]
    fn a_kept_case_holds_its_small_files_and_its_coarse_map() {
        let scratch = tempfile::tempdir().unwrap();
        let results = tempfile::tempdir().unwrap();
        let (from, to) = (scratch.path().join("case"), results.path().join("case"));
        assert!(!keep_case(&from, &to, true).unwrap(), "an unfinished case is not kept");
        assert!(!to.exists());
        std::fs::create_dir_all(&from).unwrap();
        std::fs::write(from.join("result.json"), r#"{"comparison": {"index": 2}}"#).unwrap();
        std::fs::write(from.join("analysis.csv"), "time_myr,interarm_variance\n0,0.1\n").unwrap();
        let e = keep_case(&from, &to, true).unwrap_err();
        assert!(e.contains("comparison map"), "{e}");
        let full = map(8, 8);
        full.write(&from.join("map_0002.npz")).unwrap();
        assert!(keep_case(&from, &to, true).unwrap());
        assert_eq!(std::fs::read(to.join("analysis.csv")).unwrap(), std::fs::read(from.join("analysis.csv")).unwrap());
        let kept = CaseMap::read(&to.join(KEPT_MAP)).unwrap();
        assert_eq!(kept, full.coarsened(KEPT_MAP_COARSENING).unwrap());
        assert_eq!(comparison_map(&to).unwrap(), Some(kept), "the kept copy stands in for the full map");
        assert_eq!(comparison_map(&from).unwrap(), Some(full), "the full map comes first");
        let other = results.path().join("without_map");
        assert!(keep_case(&from, &other, false).unwrap());
        assert!(other.join("result.json").exists() && !other.join(KEPT_MAP).exists());
    }
}
