//! Where the arm lies: the offset of the surface-density peak from the potential
//! minimum at each radius, the number behind WK04's and the thesis's by-eye
//! comparison of arm positions between methods (thesis sec. 1.5, fig. 1.14).

use super::{wrap_pi, SurfaceDensityMap};
use crate::potential::SpiralGalaxy;
use nalgebra::Vector2;
use serde::Serialize;
use std::f64::consts::TAU;

/// The arm at one radius.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ArmOffset {
    pub radius: f64,
    /// Azimuth of the peak minus that of the potential minimum, degrees, positive
    /// downstream (in the direction of rotation).
    pub azimuth_deg: f64,
    /// The same offset as a distance perpendicular to the arm, kpc: `R dphi sin(i)`
    /// (the arm crosses the circle at the pitch angle i).
    pub across_kpc: f64,
    /// The peak surface density, the mean of the two arms.
    pub peak: f64,
}

/// The arm's offset at each of `radii`, from a pattern-frame map: the surface
/// density is sampled (bilinearly) at `samples` arm phases `psi` over one turn on
/// the circle, averaged over the two arms (which share psi) and over one pixel
/// across the arm, and the peak is refined by a parabola through the largest
/// sample and its neighbours. The
/// offset is `wrap(psi_peak) / 2` in azimuth. Radii where the circle leaves the
/// map are skipped.
pub fn arm_offsets(map: &SurfaceDensityMap, galaxy: &SpiralGalaxy, radii: &[f64], samples: usize) -> Vec<ArmOffset> {
    let sin_i = galaxy.pitch_angle.sin();
    radii
        .iter()
        .filter_map(|&radius| {
            let profile: Option<Vec<f64>> = (0..samples)
                .map(|k| {
                    let psi = TAU * k as f64 / samples as f64;
                    let mut sum = 0.0;
                    for arm in 0..2 {
                        let phi = galaxy.minimum_azimuth(radius, 0.0, arm) + 0.5 * psi;
                        sum += map.bilinear(Vector2::new(radius * phi.cos(), radius * phi.sin()))?;
                    }
                    Some(0.5 * sum)
                })
                .collect();
            // A running mean over one pixel across the arm (a phase width of
            // 2 dx / (R sin i)), so that the pixels' interpolation ripple does not
            // decide where a flat peak lies.
            let raw = profile?;
            let half = (map.grid.dx() / (radius * sin_i) / (TAU / samples as f64)).round() as usize;
            let half = half.min(samples / 4);
            let profile: Vec<f64> = (0..samples)
                .map(|k| {
                    let window = (0..=2 * half).map(|j| raw[(k + samples + j - half) % samples]);
                    window.sum::<f64>() / (2 * half + 1) as f64
                })
                .collect();
            let best = (0..samples).max_by(|&a, &b| profile[a].total_cmp(&profile[b]))?;
            let (left, right) = (profile[(best + samples - 1) % samples], profile[(best + 1) % samples]);
            let curvature = left - 2.0 * profile[best] + right;
            let shift = if curvature < 0.0 { 0.5 * (left - right) / curvature } else { 0.0 };
            let psi = wrap_pi(TAU * (best as f64 + shift) / samples as f64);
            let dphi = 0.5 * psi;
            Some(ArmOffset {
                radius,
                azimuth_deg: dphi.to_degrees(),
                across_kpc: radius * dphi * sin_i,
                peak: profile[best],
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{pattern_phase, MapGrid};

    /// A map whose two arms are Gaussians in arm phase, centred `shift` downstream
    /// of the potential minimum.
    fn arms(shift: f64) -> SurfaceDensityMap {
        let g = SpiralGalaxy::standard();
        SurfaceDensityMap::from_fn(MapGrid::default(), |p| {
            let d = wrap_pi(pattern_phase(&g, p) - shift);
            1.0 + 5.0 * (-d * d / 0.5).exp()
        })
    }

    #[test]
    fn finds_the_peak_shifted_from_the_minimum() {
        let g = SpiralGalaxy::standard();
        for shift in [0.0, 0.4, -0.7] {
            let offsets = arm_offsets(&arms(shift), &g, &[1.0, 1.5, 2.0, 2.5], 720);
            assert_eq!(offsets.len(), 4);
            // Within a tenth of a 20 pc pixel across the arm.
            for o in &offsets {
                let across = o.radius * 0.5 * shift * g.pitch_angle.sin();
                assert!((o.across_kpc - across).abs() < 2e-3, "{shift}: {o:?}");
                assert!((o.across_kpc - o.radius * o.azimuth_deg.to_radians() * g.pitch_angle.sin()).abs() < 1e-12);
                assert!((o.peak - 6.0).abs() < 0.2, "{o:?}");
            }
        }
    }

    #[test]
    fn radii_off_the_map_are_skipped() {
        let g = SpiralGalaxy::standard();
        assert_eq!(arm_offsets(&arms(0.0), &g, &[2.0, 5.0], 360).len(), 1);
    }
}
