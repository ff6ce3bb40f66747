//! `feather crosscheck`: the galaxy on a grid (`scripts/grid_reference.py`, PyClaw)
//! beside feather's run of the same scene, as WK04 set SPH beside the grid codes
//! AUSM and CIP (thesis sec. 1.5, fig. 1.14). Both methods are measured alike, on
//! the same 400^2 pattern-frame map (the grid's cells interpolated bilinearly onto
//! it): the arm's offset from the potential minimum per radius, the arm contrast,
//! the interarm statistic, the shear across the arm in the thesis's box, and
//! L/L0.

use crate::configuration::SchemeConfig;
use crate::csv::read_columns;
use crate::kept_case::CaseMap;
use crate::plot::{write_map_montage_png, MapImage};
use feather::analysis::{
    arm_offsets, interarm_structure_of_map, minimum_curves, pattern_rotation, shear_profile, ArmOffset, MapGrid,
    ShearBox, StructureConfig, SurfaceDensityMap,
};
use feather::io::npz::read_f64;
use feather::particles::Particles;
use feather::potential::SpiralGalaxy;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Radii of the arm offsets, kpc: the analysis annulus (1-2.6 kpc) in 0.25 kpc steps.
pub const ARM_RADII: [f64; 7] = [1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5];
/// Arm phases sampled on each circle (0.5 deg of azimuth).
const ARM_SAMPLES: usize = 720;
/// Snapshots of the two methods are the same when their times differ by less, Myr
/// (both are k times the scene's interval, and the end).
const SAME_TIME_MYR: f64 = 1e-6;
/// The thesis's comparison time, Myr.
const COMPARISON_MYR: f64 = 74.8;

/// One method's numbers at one snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Numbers {
    pub time_myr: f64,
    /// (radius, offset across the arm in kpc), from [`arm_offsets`].
    pub arm_offsets: Vec<(f64, f64)>,
    pub arm_contrast: f64,
    pub interarm_variance: f64,
    /// dv/dx in the thesis's box at R = 2 kpc, (km/s)/kpc.
    pub shear_slope: f64,
    pub l_over_l0: f64,
    /// The method's resolution: the grid's cell, or the median smoothing length of
    /// the particles in the analysis annulus, kpc.
    pub resolution_kpc: f64,
    /// The interarm statistic of the method's control (the same run with
    /// eps0 = 0) at this time, when one was given: the method's own noise.
    #[serde(default)]
    pub control_variance: Option<f64>,
}

/// A method's run: its label and numbers per snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Method {
    pub label: String,
    pub snapshots: Vec<Numbers>,
}

/// A grid snapshot of `scripts/grid_reference.py` (pattern frame).
struct GridSnapshot {
    map: SurfaceDensityMap,
    vx: Vec<f64>,
    vy: Vec<f64>,
    time_myr: f64,
}

fn read_grid_snapshot(path: &Path) -> Result<GridSnapshot, String> {
    let map = CaseMap::read(path)?;
    let read = |name: &str| read_f64(path, name).map(|a| a.1).map_err(|e| format!("{}: {e}", path.display()));
    let (vx, vy) = (read("vx")?, read("vy")?);
    if vx.len() != map.sigma.len() || vy.len() != map.sigma.len() {
        return Err(format!("{}: vx, vy and sigma differ in size", path.display()));
    }
    let time_myr = map.time_myr;
    Ok(GridSnapshot { map: map.surface_density(), vx, vy, time_myr })
}

/// `map` on the analysis grid, by bilinear interpolation (0 outside its cell centres).
fn resampled(map: &SurfaceDensityMap) -> SurfaceDensityMap {
    SurfaceDensityMap::from_fn(MapGrid::default(), |p| map.bilinear(p).unwrap_or(0.0))
}

/// The map-based numbers of one snapshot.
fn map_numbers(map: &SurfaceDensityMap, galaxy: &SpiralGalaxy) -> (Vec<(f64, f64)>, f64, f64) {
    let structure = interarm_structure_of_map(map, galaxy, &StructureConfig::default());
    let offsets = arm_offsets(map, galaxy, &ARM_RADII, ARM_SAMPLES);
    let offsets = offsets.iter().map(|o: &ArmOffset| (o.radius, o.across_kpc)).collect();
    (offsets, structure.arm_contrast, structure.variance)
}

/// The grid's cells as particles in the inertial frame at `time`: mass Sigma dA at
/// the cell centre, the pattern-frame velocity plus the frame's rotation.
fn cell_particles(snapshot: &GridSnapshot, galaxy: &SpiralGalaxy, time: f64) -> Particles {
    let g = &snapshot.map.grid;
    let back = pattern_rotation(galaxy, time).inverse();
    let area = g.dx() * g.dy();
    let (mut position, mut velocity, mut mass) = (Vec::new(), Vec::new(), Vec::new());
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            let k = iy * g.nx + ix;
            let p = g.centre(ix, iy);
            let v = Vector2::new(snapshot.vx[k], snapshot.vy[k]) + galaxy.pattern_speed * Vector2::new(-p.y, p.x);
            position.push(back * p);
            velocity.push(back * v);
            mass.push(snapshot.map.values[k] * area);
        }
    }
    let n = mass.len();
    Particles::new(position, velocity, mass, vec![g.dx(); n], vec![0.0; n])
}

/// `grid_0000.npz`, `grid_0001.npz`, ... of the grid run in `dir`, up to the first missing.
fn grid_snapshot_paths(dir: &Path) -> Vec<std::path::PathBuf> {
    (0..).map(|k| dir.join(format!("grid_{k:04}.npz"))).take_while(|path| path.exists()).collect()
}

/// The grid run in `dir`: every `grid_NNNN.npz` with `series.csv`'s L/L0 (so a
/// run still going in chunks is read as far as it got).
pub fn grid_method(dir: &Path, galaxy: &SpiralGalaxy) -> Result<Method, String> {
    let series = read_columns(&dir.join("series.csv"), &["time_myr", "angular_momentum"])?;
    let l0 = *series[1].first().ok_or_else(|| format!("{}: series.csv is empty", dir.display()))?;
    let (mut snapshots, mut cells) = (Vec::new(), 0);
    for path in grid_snapshot_paths(dir) {
        let snapshot = read_grid_snapshot(&path)?;
        cells = snapshot.map.grid.nx;
        let time = snapshot.time_myr * crate::galaxy::MYR;
        let (arm_offsets, arm_contrast, interarm_variance) = map_numbers(&resampled(&snapshot.map), galaxy);
        let shear = shear_profile(&cell_particles(&snapshot, galaxy, time), galaxy, time, &ShearBox::default());
        let row = series[0]
            .iter()
            .position(|t| (t - snapshot.time_myr).abs() < SAME_TIME_MYR)
            .ok_or_else(|| format!("{}: series.csv has no row at {} Myr", dir.display(), snapshot.time_myr))?;
        snapshots.push(Numbers {
            time_myr: snapshot.time_myr,
            arm_offsets,
            arm_contrast,
            interarm_variance,
            shear_slope: shear.slope,
            l_over_l0: series[1][row] / l0,
            resolution_kpc: snapshot.map.grid.dx(),
            control_variance: None,
        });
    }
    if snapshots.is_empty() {
        return Err(format!("{}: no grid_NNNN.npz", dir.display()));
    }
    Ok(Method { label: format!("grid {cells}^2"), snapshots })
}

/// The median smoothing length of the particles within the analysis annulus.
fn annulus_smoothing_length(particles: &Particles) -> f64 {
    let config = StructureConfig::default();
    let mut h: Vec<f64> = (0..particles.len())
        .filter(|&i| (config.r_min..=config.r_max).contains(&particles.position[i].norm()))
        .map(|i| particles.h[i])
        .collect();
    h.sort_by(f64::total_cmp);
    h.get(h.len() / 2).copied().unwrap_or(f64::NAN)
}

/// feather's galaxy run in `dir` (`feather run` of a galaxy scene): its maps,
/// `analysis.csv` and snapshots, labelled with its scheme configuration and N.
pub fn feather_method(dir: &Path, galaxy: &SpiralGalaxy) -> Result<Method, String> {
    let columns = ["time_myr", "shear_slope_km_s_kpc", "l_over_l0"];
    let analysis = read_columns(&dir.join("analysis.csv"), &columns)?;
    let mut snapshots = Vec::new();
    for (k, &time_myr) in analysis[0].iter().enumerate() {
        let map = CaseMap::read(&dir.join(format!("map_{k:04}.npz")))?.surface_density();
        let (arm_offsets, arm_contrast, interarm_variance) = map_numbers(&map, galaxy);
        let path = dir.join("run").join(format!("snapshot_{k:04}.npz"));
        let (particles, _, _) =
            feather::io::output::read_snapshot(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        snapshots.push(Numbers {
            time_myr,
            arm_offsets,
            arm_contrast,
            interarm_variance,
            shear_slope: analysis[1][k],
            l_over_l0: analysis[2][k],
            resolution_kpc: annulus_smoothing_length(&particles),
            control_variance: None,
        });
    }
    let particles = feather::io::output::read_snapshot(&dir.join("run/snapshot_0000.npz"))
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .0
        .len();
    let scene_path = dir.join("run/used_scene.toml");
    let scene = feather::scene::Scene::from_file(&scene_path).map_err(|e| format!("{}: {e}", scene_path.display()))?;
    let scheme = SchemeConfig::of_scene(&scene).label();
    Ok(Method { label: format!("feather {scheme}, N = {particles}"), snapshots })
}

/// (time in Myr, interarm statistic) of a grid control's snapshots.
pub fn grid_control(dir: &Path, galaxy: &SpiralGalaxy) -> Result<Vec<(f64, f64)>, String> {
    grid_snapshot_paths(dir)
        .iter()
        .map(|path| {
            let snapshot = read_grid_snapshot(path)?;
            Ok((snapshot.time_myr, map_numbers(&resampled(&snapshot.map), galaxy).2))
        })
        .collect()
}

/// (time in Myr, interarm statistic) of a feather control's `analysis.csv` (a run
/// folder, or one kept in `results/`).
pub fn run_control(dir: &Path) -> Result<Vec<(f64, f64)>, String> {
    let columns = read_columns(&dir.join("analysis.csv"), &["time_myr", "interarm_variance"])?;
    Ok(columns[0].iter().copied().zip(columns[1].iter().copied()).collect())
}

/// Sets each snapshot's control statistic from `control` at the same time.
pub fn add_control(method: &mut Method, control: &[(f64, f64)]) {
    for snapshot in &mut method.snapshots {
        snapshot.control_variance =
            control.iter().find(|(t, _)| (t - snapshot.time_myr).abs() < SAME_TIME_MYR).map(|c| c.1);
    }
}

/// The snapshot of `method` at `time_myr`.
fn at(method: &Method, time_myr: f64) -> Option<&Numbers> {
    method.snapshots.iter().find(|s| (s.time_myr - time_myr).abs() < SAME_TIME_MYR)
}

/// The times every method has, and of them the one nearest 74.8 Myr and the last.
fn shared_times(methods: &[Method]) -> Vec<f64> {
    let Some(first) = methods.first() else { return Vec::new() };
    first.snapshots.iter().map(|s| s.time_myr).filter(|&t| methods.iter().all(|m| at(m, t).is_some())).collect()
}

fn key_times(methods: &[Method]) -> Vec<f64> {
    let times = shared_times(methods);
    let nearest =
        times.iter().copied().min_by(|a, b| (a - COMPARISON_MYR).abs().total_cmp(&(b - COMPARISON_MYR).abs()));
    let mut key: Vec<f64> = nearest.into_iter().chain(times.last().copied()).collect();
    key.dedup();
    key
}

/// The table: each quantity at the key times for every method, the arm offsets
/// per radius at the first key time against the coarser resolution of each
/// grid-feather pair, and the differences.
pub fn markdown(methods: &[Method]) -> String {
    let mut md = String::new();
    let header: Vec<&str> = methods.iter().map(|m| m.label.as_str()).collect();
    for time in key_times(methods) {
        let rows: Vec<&Numbers> = methods.iter().filter_map(|m| at(m, time)).collect();
        let _ = writeln!(md, "### t = {time:.1} Myr\n");
        let _ = writeln!(md, "| quantity | {} |\n|---|{}", header.join(" | "), "---:|".repeat(methods.len()));
        let line = |md: &mut String, name: &str, value: &dyn Fn(&Numbers) -> String| {
            let cells: Vec<String> = rows.iter().map(|n| value(n)).collect();
            let _ = writeln!(md, "| {name} | {} |", cells.join(" | "));
        };
        line(&mut md, "interarm statistic", &|n| format!("{:.4}", n.interarm_variance));
        if rows.iter().any(|n| n.control_variance.is_some()) {
            let control = |n: &Numbers| n.control_variance.map_or("-".to_string(), |c| format!("{c:.2e}"));
            line(&mut md, "interarm statistic of the control (eps0 = 0)", &control);
            let excess =
                |n: &Numbers| n.control_variance.map_or("-".to_string(), |c| format!("{:.4}", n.interarm_variance - c));
            line(&mut md, "excess over the control", &excess);
        }
        line(&mut md, "arm contrast", &|n| format!("{:.2}", n.arm_contrast));
        line(&mut md, "shear dv/dx ((km/s)/kpc)", &|n| format!("{:.0}", n.shear_slope));
        line(&mut md, "L / L0", &|n| format!("{:.4}", n.l_over_l0));
        line(&mut md, "resolution (pc)", &|n| format!("{:.0}", 1e3 * n.resolution_kpc));
        for (k, &radius) in ARM_RADII.iter().enumerate() {
            line(&mut md, &format!("arm offset across the arm at R = {radius} kpc (pc)"), &|n| {
                n.arm_offsets.get(k).map_or("-".to_string(), |o| format!("{:.0}", 1e3 * o.1))
            });
        }
        md.push('\n');
    }
    md.push_str(&arm_agreement(methods));
    md.push_str(&pair_differences(methods));
    md
}

/// Every (grid, feather run) pair of `methods`.
fn grid_feather_pairs(methods: &[Method]) -> Vec<(&Method, &Method)> {
    let (grids, particles): (Vec<&Method>, Vec<&Method>) = methods.iter().partition(|m| m.label.starts_with("grid"));
    grids.iter().flat_map(|&grid| particles.iter().map(move |&sph| (grid, sph))).collect()
}

/// Per grid-feather pair at the time nearest 74.8 Myr: the largest difference of
/// the arm offsets against the larger of the two resolutions (the target).
fn arm_agreement(methods: &[Method]) -> String {
    let Some(&time) = key_times(methods).first() else { return String::new() };
    let mut md = format!("Arm position at t = {time:.1} Myr, the largest difference over R = 1-2.5 kpc:\n\n");
    for (grid, sph) in grid_feather_pairs(methods) {
        let (Some(a), Some(b)) = (at(grid, time), at(sph, time)) else { continue };
        let largest = a.arm_offsets.iter().zip(&b.arm_offsets).map(|(x, y)| (x.1 - y.1).abs()).fold(0.0, f64::max);
        let resolution = a.resolution_kpc.max(b.resolution_kpc);
        let verdict = if largest <= resolution { "within" } else { "**beyond**" };
        let _ = writeln!(
            md,
            "- {} against {}: {:.0} pc, {verdict} the larger resolution {:.0} pc.",
            grid.label,
            sph.label,
            1e3 * largest,
            1e3 * resolution
        );
    }
    md
}

/// Per grid-feather pair: grid minus feather in the shear and L/L0 at the last key
/// time, and the largest L/L0 difference over the pair's shared snapshots, so that
/// a reader sees whether a difference shrinks as either method is refined.
fn pair_differences(methods: &[Method]) -> String {
    let Some(&last) = key_times(methods).last() else { return String::new() };
    let mut md = format!(
        "\nGrid minus feather at t = {last:.1} Myr, and the largest L / L0 difference over the shared snapshots:\n\n\
         | grid | feather | shear dv/dx ((km/s)/kpc) | L / L0 | largest L / L0 difference |\n|---|---|---:|---:|---:|\n"
    );
    for (grid, sph) in grid_feather_pairs(methods) {
        let (Some(a), Some(b)) = (at(grid, last), at(sph, last)) else { continue };
        let largest = grid
            .snapshots
            .iter()
            .filter_map(|s| Some((s.l_over_l0 - at(sph, s.time_myr)?.l_over_l0).abs()))
            .fold(0.0, f64::max);
        let _ = writeln!(
            md,
            "| {} | {} | {:+.0} | {:+.4} | {largest:.4} |",
            grid.label,
            sph.label,
            a.shear_slope - b.shear_slope,
            a.l_over_l0 - b.l_over_l0
        );
    }
    md
}

/// `path`: each grid's map beside each feather map at the key times, on one colour
/// scale, with the potential minima.
pub fn write_maps(
    path: &Path,
    grid_dirs: &[&Path],
    run_dirs: &[&Path],
    methods: &[Method],
    galaxy: &SpiralGalaxy,
) -> Result<(), String> {
    let times = key_times(methods);
    let mut maps = Vec::new();
    for &time in &times {
        for (dir, method) in grid_dirs.iter().zip(methods) {
            let k = method.snapshots.iter().position(|s| (s.time_myr - time).abs() < SAME_TIME_MYR).unwrap_or(0);
            let snapshot = read_grid_snapshot(&dir.join(format!("grid_{k:04}.npz")))?;
            maps.push((format!("{}, {time:.1} Myr", method.label), image(resampled(&snapshot.map))));
        }
        for (dir, method) in run_dirs.iter().zip(&methods[grid_dirs.len()..]) {
            let k = method.snapshots.iter().position(|s| (s.time_myr - time).abs() < SAME_TIME_MYR).unwrap_or(0);
            let map = CaseMap::read(&dir.join(format!("map_{k:04}.npz")))?.surface_density();
            maps.push((format!("{}, {time:.1} Myr", method.label), image(map)));
        }
    }
    let overlays = minimum_curves(galaxy, 0.3, 6.0, 400);
    let title = "The galaxy on a grid (PyClaw) and in feather, pattern frame";
    write_map_montage_png(path, &maps, &overlays, methods.len(), title).map_err(|e| format!("{}: {e}", path.display()))
}

fn image(map: SurfaceDensityMap) -> MapImage {
    let g = map.grid;
    MapImage {
        extent: [g.x_min, g.x_max, g.y_min, g.y_max],
        length_unit: "kpc".to_string(),
        nx: g.nx,
        ny: g.ny,
        values: map.values,
        label: "surface density (disk mass / kpc^2)".to_string(),
        range: None,
    }
}

/// The worst difference between the first grid and the first feather run, per
/// quantity, over their shared times: (name, |grid - feather|, scale), where the
/// scale is the larger of the two values' magnitudes.
pub fn differences(methods: &[Method]) -> Vec<(String, f64, f64)> {
    let (Some(grid), Some(sph)) =
        (methods.iter().find(|m| m.label.starts_with("grid")), methods.iter().find(|m| !m.label.starts_with("grid")))
    else {
        return Vec::new();
    };
    let mut out: Vec<(String, f64, f64)> = Vec::new();
    let mut add = |name: String, a: f64, b: f64| {
        let (difference, scale) = ((a - b).abs(), a.abs().max(b.abs()));
        match out.iter_mut().find(|(n, _, _)| *n == name) {
            Some(entry) => {
                entry.1 = entry.1.max(difference);
                entry.2 = entry.2.max(scale);
            }
            None => out.push((name, difference, scale)),
        }
    };
    for time in shared_times(&[grid.clone(), sph.clone()]) {
        let (Some(a), Some(b)) = (at(grid, time), at(sph, time)) else { continue };
        add("interarm statistic".to_string(), a.interarm_variance, b.interarm_variance);
        add("arm contrast".to_string(), a.arm_contrast, b.arm_contrast);
        add("shear dv/dx".to_string(), a.shear_slope, b.shear_slope);
        add("L / L0".to_string(), a.l_over_l0, b.l_over_l0);
        for (x, y) in a.arm_offsets.iter().zip(&b.arm_offsets) {
            add(format!("arm offset at R = {}", x.0), x.1, y.1);
        }
    }
    out
}

/// A difference may grow by this fraction of the baseline's before it fails. Both
/// methods are deterministic, so the small case of CI repeats to round-off; the
/// margin is a choice: a change may move a quantity away from the grid by a tenth
/// of the methods' present difference.
pub const GROWTH_MARGIN: f64 = 0.1;
/// ... and by this fraction of the quantity's scale (so a difference of zero does
/// not fail on round-off).
pub const SCALE_MARGIN: f64 = 1e-3;

/// The quantities whose grid-feather difference in `new` exceeds that in
/// `baseline` by more than the margins, as messages.
pub fn grown_differences(baseline: &[Method], new: &[Method]) -> Vec<String> {
    let before = differences(baseline);
    differences(new)
        .into_iter()
        .filter_map(|(name, now, scale)| {
            let (_, was, _) = before.iter().find(|(n, _, _)| *n == name)?;
            let allowed = was * (1.0 + GROWTH_MARGIN) + SCALE_MARGIN * scale;
            (now > allowed).then(|| format!("{name}: the methods differ by {now:.4e}, the baseline by {was:.4e}"))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grid_cell_particle_carries_the_cells_gas_in_the_inertial_frame() {
        let g = SpiralGalaxy::standard();
        let grid = MapGrid::square(1.0, 2);
        let snapshot = GridSnapshot {
            map: SurfaceDensityMap { grid, values: vec![1.0, 2.0, 3.0, 4.0] },
            vx: vec![0.0; 4],
            vy: vec![0.0; 4],
            time_myr: 10.0,
        };
        let time = 10.0 * crate::galaxy::MYR;
        let p = cell_particles(&snapshot, &g, time);
        assert!((p.mass.iter().sum::<f64>() - 10.0).abs() < 1e-12, "mass = Sigma dA, dA = 1");
        let rotation = pattern_rotation(&g, time);
        for i in 0..4 {
            let x = rotation * p.position[i];
            let v = rotation * p.velocity[i];
            // At rest in the pattern frame: the inertial velocity is the frame's rotation.
            assert!((v - g.pattern_speed * Vector2::new(-x.y, x.x)).norm() < 1e-9);
            assert!((x.norm() - 0.5f64.sqrt()).abs() < 1e-12);
        }
    }

    #[test]
    fn key_times_are_the_comparison_and_the_last() {
        let numbers = |t: f64| Numbers {
            time_myr: t,
            arm_offsets: vec![(1.0, 0.01)],
            arm_contrast: 2.0,
            interarm_variance: 0.1,
            shear_slope: 50.0,
            l_over_l0: 0.9,
            resolution_kpc: 0.02,
            control_variance: None,
        };
        let grid = Method { label: "grid 8^2".into(), snapshots: [0.0, 74.8, 149.6].map(numbers).to_vec() };
        let mut sph =
            Method { label: "feather g, N = 9".into(), snapshots: [0.0, 74.8, 149.6, 180.0].map(numbers).to_vec() };
        (sph.snapshots[0].l_over_l0, sph.snapshots[2].shear_slope) = (0.8, 40.0);
        assert_eq!(key_times(&[grid.clone(), sph.clone()]), [74.8, 149.6]);
        let md = markdown(&[grid.clone(), sph.clone()]);
        assert!(md.contains("### t = 74.8 Myr") && md.contains("| L / L0 | 0.9000 | 0.9000 |"), "{md}");
        assert!(md.contains("grid 8^2 against feather g, N = 9: 0 pc, within"), "{md}");
        assert!(md.contains("| grid 8^2 | feather g, N = 9 | +10 | +0.0000 | 0.1000 |"), "{md}");
        let mut with_control = sph.clone();
        add_control(&mut with_control, &[(74.8, 0.001), (180.0, 0.002)]);
        assert_eq!(with_control.snapshots[1].control_variance, Some(0.001));
        assert_eq!(with_control.snapshots[2].control_variance, None, "no control at 149.6 Myr");
        let md = markdown(&[grid, with_control]);
        assert!(md.contains("| interarm statistic of the control (eps0 = 0) | - | 1.00e-3 |"), "{md}");
        assert!(md.contains("| excess over the control | - | 0.0990 |"), "{md}");
    }

    #[test]
    fn a_grown_difference_fails_and_a_shrunk_one_passes() {
        let numbers = |contrast: f64| Numbers {
            time_myr: 74.8,
            arm_offsets: vec![(1.0, 0.01)],
            arm_contrast: contrast,
            interarm_variance: 0.1,
            shear_slope: 50.0,
            l_over_l0: 0.9,
            resolution_kpc: 0.02,
            control_variance: None,
        };
        let pair = |grid: f64, sph: f64| {
            vec![
                Method { label: "grid 8^2".into(), snapshots: vec![numbers(grid)] },
                Method { label: "feather g, N = 9".into(), snapshots: vec![numbers(sph)] },
            ]
        };
        let baseline = pair(3.0, 2.0);
        assert!(grown_differences(&baseline, &pair(3.0, 2.05)).is_empty(), "closer to the grid");
        assert!(grown_differences(&baseline, &pair(3.0, 1.95)).is_empty(), "within the margin");
        let grown = grown_differences(&baseline, &pair(3.0, 1.8));
        assert_eq!(grown.len(), 1, "{grown:?}");
        assert!(grown[0].starts_with("arm contrast"), "{grown:?}");
    }
}
