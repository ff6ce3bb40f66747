//! The interarm-structure statistic: an objective "amount of interarm structure"
//! (thesis "Future Research"; SPEC.md section 7).

use super::map::{surface_density, MapGrid, SurfaceDensityMap};
use super::{pattern_phase, wrap_pi};
use crate::ic::disk::{Disk, Placement};
use crate::particles::Particles;
use crate::potential::SpiralGalaxy;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Choices behind [`interarm_structure`] (and the residual field that
/// [`super::spur_pitch`] uses).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StructureConfig {
    /// The surface-density map, when the statistic is computed from particles.
    pub grid: MapGrid,
    /// Inner radius of the annulus analysed, kpc. Default 1: inside it the spiral
    /// term is weak (its shape factor a R^2 / (R^2 + a^2)^(3/2) is below 0.25 of
    /// Phi0 at R < 0.75 kpc) and the arms wind through few pixels.
    pub r_min: f64,
    /// Outer radius, kpc. Default 2.6: 0.4 kpc (several interarm smoothing
    /// lengths, h ~ 0.04–0.12 kpc for N = 50k–5k) inside the initial disk edge at
    /// 3 kpc, whose steep fall-off would otherwise dominate the outermost bin.
    pub r_max: f64,
    /// Radial bins of the smooth background. Default 8 (0.2 kpc): one bin spans
    /// 0.2 / sin(10 deg) = 1.15 kpc along the arm, four to ten spur spacings
    /// (0.1–0.3 kpc: WK04 and the thesis, sec. 3.6), so spurs stay in the residual.
    pub radial_bins: usize,
    /// Arm-phase bins over psi in [0, 2 pi). Default 64: 0.1 rad, a perpendicular
    /// width of 0.1 R sin(i) / 2 = 17 pc at R = 2 kpc, below the 20 pc pixel, so
    /// the binned background resolves the arm profile.
    pub phase_bins: usize,
    /// Phase bins left out between the arm half and the interarm region (the
    /// arm's flanks). Default 4 (0.39 rad: 34, 68 and 88 pc at R = 1, 2 and 2.6 kpc,
    /// about one interarm smoothing length at N = 50 000): where the shocked layer's
    /// edge wiggles, ln Sigma changes by ~2 over that width, and the residual there
    /// measures the arm's edge, not the interarm region.
    pub edge_bins: usize,
    /// `ln(Sigma + floor)` with `floor = floor_fraction * mean Sigma` in the annulus.
    /// Default 1e-3: an empty pixel counts as a contrast of ln(1e3) = 6.9, so voids
    /// register as structure without one empty pixel dominating the variance.
    pub floor_fraction: f64,
}

impl Default for StructureConfig {
    fn default() -> Self {
        Self {
            grid: MapGrid::default(),
            r_min: 1.0,
            r_max: 2.6,
            radial_bins: 8,
            phase_bins: 64,
            edge_bins: 4,
            floor_fraction: 1e-3,
        }
    }
}

/// The interarm contrast statistic; see [`interarm_structure_of_map`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InterarmStructure {
    /// Mean square of the residual ln Sigma over the interarm pixels (the
    /// statistic).
    pub variance: f64,
    /// sqrt(variance): the rms relative surface-density contrast.
    pub rms: f64,
    /// The same mean square over the whole annulus (arms included).
    pub variance_annulus: f64,
    /// Mean Sigma outside the interarm region over mean Sigma inside it (annulus).
    pub arm_contrast: f64,
    pub interarm_pixels: usize,
    pub annulus_pixels: usize,
}

/// ln Sigma minus its smooth spiral background, on the map's pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct ResidualField {
    pub grid: MapGrid,
    /// `ln(Sigma + floor) - background`; NaN outside the annulus.
    pub residual: Vec<f64>,
    /// Whether a pixel lies in the annulus and in the interarm region.
    pub interarm: Vec<bool>,
    /// Arm phase psi in [0, 2 pi) of each pixel centre (0 on the potential minimum).
    pub phase: Vec<f64>,
    /// Phase of each annulus pixel downstream of its radius bin's density arm,
    /// `(psi - arm_phase) mod 2 pi` in [0, 2 pi); NaN outside the annulus.
    pub phase_from_arm: Vec<f64>,
    /// The density arm's phase `psi_arm` per radius bin (innermost first): the phase
    /// of the first Fourier component in psi of the bins' `exp(mean ln Sigma)`.
    pub arm_phase: Vec<f64>,
    /// The radial bins: `r_min + k (r_max - r_min) / radial_bins`.
    pub r_min: f64,
    pub r_max: f64,
    /// The floor added to Sigma before the logarithm.
    pub floor: f64,
}

impl ResidualField {
    /// The density arm's phase at radius r: linear between radial bin centres (on
    /// the branch nearest the inner bin's), constant beyond the outer centres.
    pub fn arm_phase_at(&self, r: f64) -> f64 {
        let n = self.arm_phase.len();
        if n == 0 {
            return f64::NAN;
        }
        let dr = (self.r_max - self.r_min) / n as f64;
        let v = ((r - self.r_min) / dr - 0.5).clamp(0.0, (n - 1) as f64);
        let k = (v.floor() as usize).min(n.saturating_sub(2));
        if n == 1 {
            return self.arm_phase[0];
        }
        let t = v - k as f64;
        let (a, b) = (self.arm_phase[k], self.arm_phase[k + 1]);
        a + t * wrap_pi(b - a)
    }
}

/// The residual field of [`interarm_structure_of_map`], steps 1–3.
pub fn residual_field(map: &SurfaceDensityMap, galaxy: &SpiralGalaxy, config: &StructureConfig) -> ResidualField {
    let grid = map.grid;
    let (nr, np) = (config.radial_bins.max(1), config.phase_bins.max(2));
    let dr = (config.r_max - config.r_min) / nr as f64;
    let dpsi = TAU / np as f64;
    let pixels = grid.nx * grid.ny;
    // Per pixel: (radius, phase, bin) for pixels in the annulus.
    let mut radius = vec![f64::NAN; pixels];
    let mut phase = vec![f64::NAN; pixels];
    let mut bin = vec![usize::MAX; pixels];
    for iy in 0..grid.ny {
        for ix in 0..grid.nx {
            let k = iy * grid.nx + ix;
            let c = grid.centre(ix, iy);
            let r = c.norm();
            phase[k] = pattern_phase(galaxy, c).rem_euclid(TAU);
            if r >= config.r_min && r < config.r_max {
                radius[k] = r;
                let (br, bp) = (((r - config.r_min) / dr) as usize, (phase[k] / dpsi) as usize);
                bin[k] = br.min(nr - 1) * np + bp.min(np - 1);
            }
        }
    }
    let in_annulus: Vec<usize> = (0..pixels).filter(|&k| bin[k] != usize::MAX).collect();
    let mean_sigma = in_annulus.iter().map(|&k| map.values[k]).sum::<f64>() / in_annulus.len().max(1) as f64;
    let floor = config.floor_fraction * mean_sigma.max(0.0);
    let log = |k: usize| (map.values[k].max(0.0) + floor).ln();
    // Step 1: bin means of ln(Sigma + floor).
    let mut sum = vec![0.0; nr * np];
    let mut count = vec![0usize; nr * np];
    for &k in &in_annulus {
        sum[bin[k]] += log(k);
        count[bin[k]] += 1;
    }
    let mut means: Vec<f64> =
        sum.iter().zip(&count).map(|(s, &c)| if c > 0 { s / c as f64 } else { f64::NAN }).collect();
    fill_empty_phase_bins(&mut means, nr, np);
    // Step 2: the background, bilinear in (psi, R) between bin centres, periodic in
    // psi, extrapolated linearly in R over the outer half bins.
    let background = |r: f64, psi: f64| {
        let u = psi / dpsi - 0.5;
        let p0 = u.floor();
        let tp = u - p0;
        let (p0, p1) = ((p0 as i64).rem_euclid(np as i64) as usize, ((p0 as i64) + 1).rem_euclid(np as i64) as usize);
        let at_ring = |br: usize| (1.0 - tp) * means[br * np + p0] + tp * means[br * np + p1];
        if nr == 1 {
            return at_ring(0);
        }
        let v = (r - config.r_min) / dr - 0.5;
        let r0 = (v.floor().max(0.0) as usize).min(nr - 2);
        let tr = v - r0 as f64;
        (1.0 - tr) * at_ring(r0) + tr * at_ring(r0 + 1)
    };
    let mut residual = vec![f64::NAN; pixels];
    for &k in &in_annulus {
        residual[k] = log(k) - background(radius[k], phase[k]);
    }
    // Step 3: the interarm region: at each radius, phases within
    // pi / 2 - edge_bins dpsi of psi_arm + pi, with psi_arm the phase of the first
    // Fourier component of the bins' geometric-mean surface density.
    let half_width = (0.5 * PI - config.edge_bins as f64 * dpsi).max(0.0);
    let mut interarm_bin = vec![false; nr * np];
    let mut arm_phase = vec![0.0; nr];
    for br in 0..nr {
        // Weighted by exp(mean ln Sigma), the bins' geometric-mean surface density, so
        // that the dense arm sets the phase rather than deep interarm voids.
        let top = means[br * np..(br + 1) * np].iter().copied().filter(|m| m.is_finite()).fold(f64::MIN, f64::max);
        let (mut re, mut im) = (0.0, 0.0);
        for bp in 0..np {
            let m = means[br * np + bp];
            if m.is_finite() {
                let psi = (bp as f64 + 0.5) * dpsi;
                let weight = (m - top).exp();
                re += weight * psi.cos();
                im += weight * psi.sin();
            }
        }
        let arm = im.atan2(re);
        arm_phase[br] = arm;
        for bp in 0..np {
            let psi = (bp as f64 + 0.5) * dpsi;
            interarm_bin[br * np + bp] = wrap_pi(psi - arm - PI).abs() < half_width;
        }
    }
    let interarm =
        (0..pixels).map(|k| bin[k] != usize::MAX && interarm_bin[bin[k]] && residual[k].is_finite()).collect();
    let phase_from_arm = (0..pixels)
        .map(|k| if bin[k] == usize::MAX { f64::NAN } else { (phase[k] - arm_phase[bin[k] / np]).rem_euclid(TAU) })
        .collect();
    ResidualField {
        grid,
        residual,
        interarm,
        phase,
        phase_from_arm,
        arm_phase,
        r_min: config.r_min,
        r_max: config.r_max,
        floor,
    }
}

/// Empty phase bins (possible at small radii or with coarse pixels) take the value
/// linearly interpolated, periodically, between their nearest filled neighbours.
fn fill_empty_phase_bins(means: &mut [f64], nr: usize, np: usize) {
    for br in 0..nr {
        let ring: Vec<f64> = means[br * np..(br + 1) * np].to_vec();
        let filled: Vec<usize> = (0..np).filter(|&p| ring[p].is_finite()).collect();
        if filled.is_empty() || filled.len() == np {
            continue;
        }
        for p in 0..np {
            if ring[p].is_finite() {
                continue;
            }
            let before = *filled.iter().rev().find(|&&q| q < p).unwrap_or(filled.last().unwrap());
            let after = *filled.iter().find(|&&q| q > p).unwrap_or(&filled[0]);
            let gap = (after + np - before) % np;
            let t = ((p + np - before) % np) as f64 / if gap == 0 { np } else { gap } as f64;
            means[br * np + p] = (1.0 - t) * ring[before] + t * ring[after];
        }
    }
}

/// The interarm-structure statistic of a pattern-frame surface-density map.
///
/// Definition (our choice; the thesis asks for "a method more independent from
/// personal judgement" that "quantif[ies] the contrast"):
///
/// 1. Annulus `r_min <= R < r_max` (default 1–2.6 kpc), binned in radius (8 bins of
///    0.2 kpc) and arm phase `psi = 2 phi + 2 cot(i) ln(R / R0)` mod 2 pi (64 bins;
///    both arms share a bin). In each bin, the mean of `f = ln(Sigma + floor)`.
/// 2. The smooth spiral background `b(R, psi)`: those bin means interpolated
///    bilinearly between bin centres. Any smooth pattern `Sigma(R, psi)` (arms of
///    any profile, amplitude and radial trend varying slowly with R) is removed
///    to second order in the bin widths; structure varying along the arm on scales
///    below the bin's 1.15 kpc extent along it (spurs, feathers, clumps) is not.
///    The residual is `delta = f - b`.
/// 3. The interarm region: at each radius bin, the arm phase `psi_arm` is the
///    phase of the first Fourier component in psi of the bins' geometric-mean
///    surface density `exp(mean f)` (the arm's centre of mass, wherever the shock
///    sits relative to the potential minimum);
///    the interarm region is `|psi - psi_arm - pi| < pi / 2 - edge_bins dpsi`: the
///    half of phase away from the arm less the arm's flanks, 3/8 of the annulus by
///    default. Without arms (a quiescent disk) it is still a 3/8 sector per ring,
///    so the noise floor is measured the same way.
/// 4. The statistic: `variance = <delta^2>` over the interarm pixels. For weak
///    stripes of relative amplitude B it is B^2 / 2 (tested); for a smooth spiral it
///    is ~1e-5 of that scale (tested). It is dimensionless: 0.01 is a 10 % rms
///    interarm contrast.
///
/// Particle noise sets a floor: a Poisson disk with N_av = 32 has a relative
/// variance of the SPH estimate of `int W^2 dA / n = 0.094` whatever N (h shrinks
/// with N to keep 32 neighbours), see [`quiescent_disk_noise_floor`].
pub fn interarm_structure_of_map(
    map: &SurfaceDensityMap,
    galaxy: &SpiralGalaxy,
    config: &StructureConfig,
) -> InterarmStructure {
    let field = residual_field(map, galaxy, config);
    let (mut inter_sum, mut inter_n, mut all_sum, mut all_n) = (0.0, 0usize, 0.0, 0usize);
    let (mut sigma_inter, mut sigma_arm, mut arm_n) = (0.0, 0.0, 0usize);
    for (k, &d) in field.residual.iter().enumerate() {
        if !d.is_finite() {
            continue;
        }
        all_sum += d * d;
        all_n += 1;
        if field.interarm[k] {
            inter_sum += d * d;
            inter_n += 1;
            sigma_inter += map.values[k];
        } else {
            sigma_arm += map.values[k];
            arm_n += 1;
        }
    }
    let variance = if inter_n > 0 { inter_sum / inter_n as f64 } else { f64::NAN };
    InterarmStructure {
        variance,
        rms: variance.sqrt(),
        variance_annulus: if all_n > 0 { all_sum / all_n as f64 } else { f64::NAN },
        arm_contrast: (sigma_arm / arm_n.max(1) as f64) / (sigma_inter / inter_n.max(1) as f64),
        interarm_pixels: inter_n,
        annulus_pixels: all_n,
    }
}

/// [`interarm_structure_of_map`] of the particles' pattern-frame map on
/// `config.grid` (thesis figs. 3.3–3.4, 3.7–3.8, 3.13–3.14 as a number).
pub fn interarm_structure(
    particles: &Particles,
    galaxy: &SpiralGalaxy,
    time: f64,
    config: &StructureConfig,
) -> InterarmStructure {
    interarm_structure_of_map(&surface_density(particles, galaxy, time, &config.grid), galaxy, config)
}

/// The statistic's particle-noise floor: a quiescent disk (the thesis's initial
/// conditions, SPEC.md section 6: N equal-mass particles in R < 3 kpc on circular
/// orbits, no spiral in the gas) with the uniform initial h for N_av = 32
/// neighbours, analysed with the standard galaxy's arm geometry.
///
/// Measured (default configuration, mean of seeds 1–3, seed-to-seed scatter
/// about +-0.01; `results/noise_floor_random_disk.txt`): random placement 0.108,
/// 0.110, 0.103, 0.103, 0.108, 0.095 at N = 5k, 12.5k, 25k, 50k, 100k, 200k; no
/// trend with N, as expected with h set by a fixed neighbour number (the
/// Poisson estimate `int W^2 dA / n` = 0.094 for the relative variance of Sigma,
/// a little more for ln Sigma). Quasi-regular (sunflower) placement: 1e-6 to
/// 2e-6. An evolved SPH disk's particles are far more ordered than Poisson: the
/// controls of `sweeps/noise_floor.toml` (eps0 = 0, evolved with the scene) are
/// the floor the galaxy runs are read against.
pub fn quiescent_disk_noise_floor(
    particles: usize,
    placement: Placement,
    seed: u64,
    config: &StructureConfig,
) -> InterarmStructure {
    let galaxy = SpiralGalaxy::standard();
    let disk = Disk { particles, radius: 3.0, total_mass: 1.0, placement, seed }.build(&galaxy, 32.0);
    interarm_structure(&disk, &galaxy, 0.0, config)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// A smooth two-armed spiral: `Sigma = exp(-R / 1.5) exp(A(R) g(psi))` with a
    /// peaked arm profile g = exp(2 cos(psi - 0.3)) (arm offset 0.3 rad upstream of
    /// nothing in particular) and amplitude A(R) = 0.5 + 0.2 (R - 2).
    pub(crate) fn smooth_spiral(galaxy: &SpiralGalaxy, p: Vector2<f64>) -> f64 {
        let r = p.norm();
        let psi = pattern_phase(galaxy, p);
        (-r / 1.5 + (0.5 + 0.2 * (r - 2.0)) * (2.0 * (psi - 0.3).cos()).exp()).exp()
    }

    /// Feather-like stripes: logarithmic spirals of pitch `pitch` (trailing),
    /// `m` of them around the disk: `cos(m (phi + cot(pitch) ln R))`.
    pub(crate) fn stripes(p: Vector2<f64>, m: f64, pitch: f64) -> f64 {
        (m * (p.y.atan2(p.x) + p.norm().ln() / pitch.tan())).cos()
    }

    #[test]
    fn smooth_spiral_gives_near_zero() {
        let g = SpiralGalaxy::standard();
        let config = StructureConfig::default();
        let map = SurfaceDensityMap::from_fn(config.grid, |p| smooth_spiral(&g, p));
        let s = interarm_structure_of_map(&map, &g, &config);
        // 0.02^2 / 2 = 2e-4 would be a 2 % stripe; the smooth field must sit far below.
        assert!(s.variance < 2e-5, "{s:?}");
        assert!(s.arm_contrast > 2.0, "{s:?}");
        // The annulus: (2.6^2 - 1) pi kpc^2 = 45 239 pixels of 4e-4 kpc^2; the interarm
        // region: (32 - 2 x 4) / 64 = 3/8 of it for this single-peaked arm profile.
        assert!((s.interarm_pixels as f64 / s.annulus_pixels as f64 - 0.375).abs() < 0.03, "{s:?}");
        assert!((s.annulus_pixels as f64 - 45_239.0).abs() < 200.0, "{s:?}");
        // The density arm is at psi = 0.3 at every radius (to the phase bins' pixel
        // sampling, a few hundredths of a radian).
        let field = residual_field(&map, &g, &config);
        for (k, arm) in field.arm_phase.iter().enumerate() {
            assert!(wrap_pi(arm - 0.3).abs() < 0.03, "radial bin {k}: {arm}");
        }
        assert!(wrap_pi(field.arm_phase_at(1.77) - 0.3).abs() < 0.03);
    }

    #[test]
    fn grows_monotonically_with_stripe_amplitude() {
        let g = SpiralGalaxy::standard();
        let config = StructureConfig::default();
        let pitch = 50f64.to_radians();
        let mut last = -1.0;
        for b in [0.0, 0.02, 0.05, 0.1, 0.2, 0.4] {
            let map =
                SurfaceDensityMap::from_fn(config.grid, |p| smooth_spiral(&g, p) * (b * stripes(p, 40.0, pitch)).exp());
            let s = interarm_structure_of_map(&map, &g, &config);
            assert!(s.variance > last, "B = {b}: {} after {last}", s.variance);
            if b > 0.0 {
                // <(B cos)^2> = B^2 / 2; 25 % for what the background absorbs and
                // the sampling of a stripe period by few pixels at small R.
                let ratio = s.variance / (0.5 * b * b);
                assert!((ratio - 1.0).abs() < 0.25, "B = {b}: ratio {ratio}");
            }
            last = s.variance;
        }
    }

    /// Pure noise on the smooth spiral: independent log-normal pixels,
    /// `Sigma = smooth exp(s xi)` with xi standard normal, give the statistic
    /// s^2 (the bins' ~700 pixels each remove a 1/700 part of it with their
    /// means), whatever the amplitude.
    #[test]
    fn white_noise_gives_its_variance() {
        use rand::{RngExt, SeedableRng};
        let g = SpiralGalaxy::standard();
        let config = StructureConfig::default();
        for s in [0.03, 0.3] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
            let mut map = SurfaceDensityMap::from_fn(config.grid, |p| smooth_spiral(&g, p));
            for v in &mut map.values {
                // Box-Muller.
                let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
                let xi = (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos();
                *v *= (s * xi).exp();
            }
            let measured = interarm_structure_of_map(&map, &g, &config).variance;
            // The sample variance of ~17 000 interarm pixels scatters by sqrt(2 / 17 000) = 1.1 %.
            assert!((measured / (s * s) - 1.0).abs() < 0.04, "s = {s}: {measured}");
        }
    }

    /// Empty pixels count through the floor, not as infinities.
    #[test]
    fn empty_map_regions_stay_finite() {
        let g = SpiralGalaxy::standard();
        let config = StructureConfig::default();
        let map = SurfaceDensityMap::from_fn(config.grid, |p| if p.x > 0.0 { smooth_spiral(&g, p) } else { 0.0 });
        let s = interarm_structure_of_map(&map, &g, &config);
        assert!(s.variance.is_finite() && s.variance > 1.0, "{s:?}");
    }

    /// The noise floor against N on a quiescent random disk (see the module
    /// report): `cargo test --release -p feather noise_floor -- --ignored --nocapture`.
    #[test]
    #[ignore]
    fn noise_floor_against_particle_number() {
        let config = StructureConfig::default();
        for placement in [Placement::Random, Placement::QuasiRegular] {
            for n in [5_000, 12_500, 25_000, 50_000, 100_000, 200_000] {
                let floors: Vec<f64> =
                    (1..=3).map(|seed| quiescent_disk_noise_floor(n, placement, seed, &config).variance).collect();
                let mean = floors.iter().sum::<f64>() / 3.0;
                println!("{placement:?} N = {n}: variance {mean:.4e} (seeds {floors:?})");
            }
        }
    }
}
