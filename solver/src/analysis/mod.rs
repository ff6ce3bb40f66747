//! Analysis of galaxy snapshots: the quantities behind the thesis's chapter 3
//! figures, and the objective interarm-structure measure its "Future Research"
//! section asks for (SPEC.md section 7).
//!
//! # Frame
//!
//! Everything here is measured in the frame co-rotating with the spiral pattern:
//! positions **and** velocities are rotated by `-Omega_p t` ([`pattern_rotation`]),
//! so that the potential minima lie on the fixed curves
//! `phi' = -cot(i) ln(R / R0) + n pi` (the arm phase
//! `psi = 2 phi' + 2 cot(i) ln(R / R0)` is zero there). Velocities are the inertial
//! velocities expressed in the rotated axes; the frame velocity `Omega_p x r` is not
//! subtracted unless a function's configuration says so ([`ShearBox`]). Rotating
//! both vectors leaves the angular momentum unchanged.
//!
//! # Contents (thesis figure each one corresponds to)
//!
//! - [`surface_density`]: SPH-interpolated surface-density map (the snapshots of
//!   figs. 3.1, 3.3–3.4, 3.7–3.8, 3.13–3.15, drawn there as particle plots).
//! - [`angular_momentum`]: total L_z of the gas (figs. 3.11–3.12 plot L(t)/L(0)).
//! - [`shear_profile`]: velocity along the arm against distance from the potential
//!   minimum in the 0.4 x 0.8 kpc box, and its slope (figs. 3.5–3.6, 3.9–3.10).
//! - [`interarm_structure`]: the interarm contrast statistic that turns "amount of
//!   interarm structure" (figs. 3.3–3.4, 3.7–3.8, 3.13–3.14) into a number.
//! - [`spur_spacing`], [`spur_pitch`]: spacing and pitch angle of the spurs
//!   (fig. 3.15, sec. 3.1 and 3.6).
//! - [`arm_offsets`]: the arm's offset from the potential minimum at each radius
//!   (the methods' comparison of fig. 1.14, as numbers).
//!
//! Every function is pure: the same particles give the same numbers, whatever the
//! number of threads.

mod arms;
mod map;
mod shear;
mod spurs;
mod structure;

pub use arms::{arm_offsets, ArmOffset};
pub use map::{surface_density, surface_density_of_points, MapGrid, SurfaceDensityMap};
pub use shear::{shear_profile, ShearBox, ShearProfile};
pub use spurs::{
    spur_pitch, spur_pitch_of_map, spur_spacing, spur_spacing_of_map, PhaseBandPitch, PitchConfig, SpacingConfig,
    SpurPitch, SpurSpacing,
};
pub use structure::{
    interarm_structure, interarm_structure_of_map, quiescent_disk_noise_floor, residual_field, InterarmStructure,
    ResidualField, StructureConfig,
};

use crate::particles::Particles;
use crate::potential::SpiralGalaxy;
use nalgebra::{Rotation2, Vector2};

/// The rotation by `-Omega_p t` that takes inertial vectors into the pattern frame.
pub fn pattern_rotation(galaxy: &SpiralGalaxy, time: f64) -> Rotation2<f64> {
    Rotation2::new(-galaxy.pattern_speed * time)
}

/// The arm phase `psi = 2 phi + 2 cot(i) ln(R / R0)` of a pattern-frame point
/// (zero on the potential minima, increasing downstream, i.e. in the direction the
/// gas overtakes the pattern inside corotation). Not wrapped.
pub fn pattern_phase(galaxy: &SpiralGalaxy, point: Vector2<f64>) -> f64 {
    galaxy.arm_phase(point.norm(), point.y.atan2(point.x), 0.0)
}

/// A pattern-frame point on the potential-minimum curve of arm `arm` (0 or 1) at
/// radius `radius`.
pub fn minimum_point(galaxy: &SpiralGalaxy, radius: f64, arm: i32) -> Vector2<f64> {
    let phi = galaxy.minimum_azimuth(radius, 0.0, arm);
    Vector2::new(radius * phi.cos(), radius * phi.sin())
}

/// The potential-minimum curves of both arms in the pattern frame, as polylines in
/// kpc from `r_min` to `r_max` (`samples` points each), for drawing over a map.
pub fn minimum_curves(galaxy: &SpiralGalaxy, r_min: f64, r_max: f64, samples: usize) -> Vec<Vec<(f64, f64)>> {
    (0..2)
        .map(|arm| {
            (0..samples)
                .map(|k| {
                    // Uniform in ln R: the curve is a logarithmic spiral.
                    let f = k as f64 / (samples.max(2) - 1) as f64;
                    let r = r_min * (r_max / r_min).powf(f);
                    let p = minimum_point(galaxy, r, arm);
                    (p.x, p.y)
                })
                .collect()
        })
        .collect()
}

/// Total angular momentum about the origin, `L_z = sum_j m_j (x_j v_y,j - y_j v_x,j)`,
/// summed in storage order (figs. 3.11–3.12 plot `L(t) / L(0)`).
///
/// The rotation into the pattern frame turns r and v together, so this is the same
/// number in inertial and pattern axes; it needs neither the galaxy nor the time.
/// (Subtracting the frame velocity would lower it by `Omega_p sum m R^2`; the thesis's
/// L(t)/L(0) is the inertial one, which the spiral torque changes.)
pub fn angular_momentum(particles: &Particles) -> f64 {
    (0..particles.len())
        .map(|i| {
            let (x, v) = (particles.position[i], particles.velocity[i]);
            particles.mass[i] * (x.x * v.y - x.y * v.x)
        })
        .sum()
}

/// `x` wrapped into (-pi, pi].
pub(crate) fn wrap_pi(x: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let w = x - tau * (x / tau).round();
    if w <= -std::f64::consts::PI {
        w + tau
    } else {
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn minimum_points_have_zero_phase_and_the_right_time_dependence() {
        let g = SpiralGalaxy::standard();
        for r in [0.5, 1.0, 2.0, 3.5] {
            for arm in [0, 1] {
                let p = minimum_point(&g, r, arm);
                assert!(wrap_pi(pattern_phase(&g, p)).abs() < 1e-12, "R = {r}, arm {arm}");
            }
        }
        // A pattern-frame minimum, rotated back by +Omega_p t, is the inertial minimum at t.
        let t = 0.05;
        let inertial = pattern_rotation(&g, t).inverse() * minimum_point(&g, 2.0, 0);
        let expected = g.minimum_azimuth(2.0, t, 0);
        assert!(wrap_pi(inertial.y.atan2(inertial.x) - expected).abs() < 1e-12);
    }

    #[test]
    fn angular_momentum_of_a_ring() {
        let n = 100;
        let position: Vec<_> =
            (0..n).map(|k| 2.0 * Vector2::new((k as f64 * 0.1).cos(), (k as f64 * 0.1).sin())).collect();
        let velocity: Vec<_> = position.iter().map(|p| Vector2::new(-p.y, p.x) * 100.0 / 2.0).collect();
        let p = Particles::new(position, velocity, vec![0.01; n], vec![0.1; n], vec![0.0; n]);
        // sum m R v = 1 * 2 * 100.
        assert!((angular_momentum(&p) - 200.0).abs() < 1e-10);
    }

    #[test]
    fn wrap_pi_range() {
        for x in [-7.0, -PI, -1.0, 0.0, 1.0, PI, 4.0, 100.0] {
            let w = wrap_pi(x);
            assert!(w > -PI && w <= PI, "{x} -> {w}");
            assert!(((x - w) / std::f64::consts::TAU - ((x - w) / std::f64::consts::TAU).round()).abs() < 1e-12);
        }
    }
}
