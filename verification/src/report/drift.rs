//! The conserved quantities of a galaxy run over its whole length, from its
//! `conserved.csv`: mass (exact), total energy and angular momentum as changes
//! per Gyr, whether every total stayed finite and whether the run reached its
//! end. The standard scene's drifts are judged against what was measured for it.

use crate::galaxy::{GalaxyResult, MYR};
use crate::metric::{Cost, Metric, Row};
use std::path::Path;

/// A drift measured for one scene and scheme, the threshold's base.
struct MeasuredDrift {
    scene: &'static str,
    scheme: &'static str,
    /// |E(end) - E(0)| / |E(0)| per Gyr.
    energy_per_gyr: f64,
    /// |L(end) - L(0)| / |L(0)| per Gyr.
    angular_momentum_per_gyr: f64,
}

/// The standard scene to 180 Myr, global and individual steps, as measured.
const MEASURED: [MeasuredDrift; 2] = [
    MeasuredDrift { scene: "galaxy_standard", scheme: "sph", energy_per_gyr: 9.3791, angular_momentum_per_gyr: 4.6801 },
    MeasuredDrift {
        scene: "galaxy_standard_individual",
        scheme: "sph",
        energy_per_gyr: 9.3279,
        angular_momentum_per_gyr: 4.6627,
    },
];

/// The margin on a measured drift: the two seeds of the standard scene's global
/// step differ by 2.2 % in the energy drift and 1.4 % in the angular-momentum drift.
const MARGIN: f64 = 0.05;

const MEASURED_AT: &str = "measured at commit 399b0e6 (results/galaxy_standard and \
     results/galaxy_standard_individual_group_walk, the same bits), margin 5 % (the seeds differ by up to 2.2 %)";

/// The drift metrics of the galaxy run whose output is in `folder` (its run in `folder/run/`).
pub fn drift_metrics(folder: &Path, scheme: &str, end: f64, r: &GalaxyResult) -> Result<Vec<Metric>, String> {
    let path = folder.join("run").join("conserved.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| format!("{}: no `{name}` column", path.display()))
    };
    let (time, mass, energy, angular) =
        (column("time")?, column("mass")?, column("total_energy")?, column("angular_momentum")?);
    let rows: Vec<Vec<f64>> =
        lines.map(|line| line.split(',').map(|v| v.parse::<f64>().unwrap_or(f64::NAN)).collect()).collect();
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return Err(format!("{}: no rows", path.display()));
    };
    let values = rows.iter().map(Vec::len).sum::<usize>();
    let finite = rows.iter().flatten().filter(|v| v.is_finite()).count();
    let mass_change = rows.iter().map(|row| (row[mass] - first[mass]).abs()).fold(0.0, f64::max) / first[mass];
    let gyr = (last[time] - first[time]) / MYR / 1000.0;
    let per_gyr = |k: usize| (last[k] - first[k]).abs() / first[k].abs() / gyr;

    let cost = Cost { wall_s: r.wall_seconds, steps: r.steps, particles: r.particles };
    let row = Row { problem: &r.name, scheme, resolution: r.particles, cost };
    let measured = MEASURED.iter().find(|m| m.scene == r.name && m.scheme == scheme);
    let drift = |name: &str, value: f64, measured: Option<f64>| match measured {
        Some(m) => Metric::at_most(&row, name, value, m * (1.0 + MARGIN), MEASURED_AT),
        None => Metric::info(&row, name, value, "conserved.csv (no measured drift for this scene and scheme)"),
    };
    let mut metrics = vec![
        Metric::at_most(
            &row,
            "mass_change",
            mass_change,
            0.0,
            "exact: the particles' masses are constant and, in a disk, equal, so their sum is the same in any order",
        ),
        Metric::at_least(
            &row,
            "conserved_finite",
            finite as f64 / values as f64,
            1.0,
            "every total of conserved.csv finite (the share of finite values)",
        ),
        Metric::at_least(&row, "reached_end", last[time] / end, 1.0, "the run reaches its end time"),
        drift("energy_drift_per_gyr", per_gyr(energy), measured.map(|m| m.energy_per_gyr)),
        drift("angular_momentum_drift_per_gyr", per_gyr(angular), measured.map(|m| m.angular_momentum_per_gyr)),
    ];
    if let Some(h) = &r.time_step_history {
        metrics.push(Metric::info(&row, "smallest_dt", h.smallest, "conserved.csv: the smallest criterion step"));
    }
    Ok(metrics)
}
