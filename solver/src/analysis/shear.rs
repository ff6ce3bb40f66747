//! Velocity shear across the spiral arm (thesis sec. 3.2–3.3, figs. 3.5–3.6 and
//! 3.9–3.10).

use super::{minimum_point, pattern_phase, pattern_rotation, wrap_pi};
use crate::particles::Particles;
use crate::potential::SpiralGalaxy;
use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

/// The box of the shear profile, centred on the potential minimum of one arm.
///
/// The thesis uses a 0.4 x 0.8 kpc rectangle ("marked as red box") but does not
/// give its position in the text; we centre it on the potential minimum at
/// R = 2 kpc: mid-way through the 1–3 kpc part of the disk where the arms are
/// developed (the spiral term's shape factor a R^2 / (R^2 + a^2)^(3/2) is near its
/// peak, 0.36 at R = sqrt(2) a, vs 0.18 at R = 0.5 and 0.24 at 3 kpc), and far
/// enough from the R = 3 kpc disk edge that the 0.8 kpc long side, which runs
/// nearly radially (pitch 10 deg: R changes by 0.8 sin(10 deg) = 0.14 kpc end to
/// end), stays inside the gas. The long side lies along the arm.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShearBox {
    /// Radius of the box centre on the potential minimum, kpc.
    pub radius: f64,
    /// Which arm (0 or 1; arm 1 is arm 0 turned by pi).
    pub arm: i32,
    /// Side along the arm, kpc (thesis: 0.8).
    pub length: f64,
    /// Side across the arm, kpc (thesis: 0.4).
    pub width: f64,
    /// Subtract the frame velocity `Omega_p z x r` before projecting (default
    /// false: inertial velocities in rotated axes). It shifts the slope by about
    /// -Omega_p = -26 (km/s)/kpc.
    pub subtract_frame_rotation: bool,
}

impl Default for ShearBox {
    fn default() -> Self {
        Self { radius: 2.0, arm: 0, length: 0.8, width: 0.4, subtract_frame_rotation: false }
    }
}

/// The particles in the box: velocity along the arm against signed distance from
/// the potential minimum, and the least-squares line through them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShearProfile {
    /// Box centre (pattern frame, kpc).
    pub centre: [f64; 2],
    /// Unit vector along the arm at the centre (pattern frame), in the sense of the
    /// gas's rotation.
    pub along: [f64; 2],
    /// (distance from the potential-minimum curve in kpc, positive downstream;
    /// velocity along the arm in km/s), one per particle in the box.
    pub points: Vec<(f64, f64)>,
    /// Least-squares slope dv/dx, (km/s)/kpc, each point weighted by its mass (as
    /// unweighted for equal-mass particles; a grid's cells enter with their gas);
    /// NaN with fewer than 3 particles or no spread in x.
    pub slope: f64,
    /// Least-squares value at x = 0, km/s.
    pub intercept: f64,
}

/// The velocity component along the arm against signed distance from the
/// potential-minimum curve, for the particles in `shear_box` (thesis figs. 3.5–3.6,
/// 3.9–3.10, bottom rows), in the pattern frame; and the least-squares slope dv/dx
/// in (km/s)/kpc.
///
/// - Box: a `width` x `length` rectangle centred on the potential minimum at
///   `radius`, its long side along the arm's tangent there (the arm crosses circles
///   at the pitch angle i).
/// - Distance: `x = wrap(psi) R sin(i) / 2`, where psi is the arm phase and
///   `|grad psi| = 2 / (R sin i)`: the perpendicular distance from the logarithmic
///   spiral of the minimum, exact to first order in x / R (the thesis approximated
///   the curve by three straight lines). Positive downstream (psi increasing: ahead
///   of the minimum in the direction of rotation, where gas inside corotation,
///   R < v / Omega_p = 8 kpc, goes after crossing the arm).
/// - Velocity: projected on the arm's tangent at each particle's own position,
///   `t = cos(i) e_phi - sin(i) e_R` (the direction of rotation along the arm).
pub fn shear_profile(particles: &Particles, galaxy: &SpiralGalaxy, time: f64, shear_box: &ShearBox) -> ShearProfile {
    let rotation = pattern_rotation(galaxy, time);
    let (sin_i, cos_i) = galaxy.pitch_angle.sin_cos();
    let tangent_at = |p: Vector2<f64>| {
        let r = p.norm();
        let (e_r, e_phi) = (p / r, Vector2::new(-p.y, p.x) / r);
        (cos_i * e_phi - sin_i * e_r, cos_i * e_r + sin_i * e_phi)
    };
    let centre = minimum_point(galaxy, shear_box.radius, shear_box.arm);
    let (along, across) = tangent_at(centre);
    let (mut points, mut weights) = (Vec::new(), Vec::new());
    for i in 0..particles.len() {
        let p = rotation * particles.position[i];
        let offset = p - centre;
        if offset.dot(&along).abs() > 0.5 * shear_box.length || offset.dot(&across).abs() > 0.5 * shear_box.width {
            continue;
        }
        let mut v = rotation * particles.velocity[i];
        if shear_box.subtract_frame_rotation {
            v -= galaxy.pattern_speed * Vector2::new(-p.y, p.x);
        }
        let x = wrap_pi(pattern_phase(galaxy, p)) * p.norm() * sin_i / 2.0;
        points.push((x, v.dot(&tangent_at(p).0)));
        weights.push(particles.mass[i]);
    }
    let (slope, intercept) = least_squares(&points, &weights);
    ShearProfile { centre: [centre.x, centre.y], along: [along.x, along.y], points, slope, intercept }
}

/// Weighted least-squares (slope, intercept) of y on x; NaN when undetermined.
fn least_squares(points: &[(f64, f64)], weights: &[f64]) -> (f64, f64) {
    let total: f64 = weights.iter().sum();
    if points.len() < 3 || total <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let pairs = || points.iter().zip(weights);
    let (mx, my) = pairs().fold((0.0, 0.0), |(a, b), (&(x, y), &w)| (a + w * x / total, b + w * y / total));
    let (sxx, sxy) =
        pairs().fold((0.0, 0.0), |(a, b), (&(x, y), &w)| (a + w * (x - mx) * (x - mx), b + w * (x - mx) * (y - my)));
    if sxx <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Particles in and around the box with a known linear along-arm velocity
    /// profile v = 150 + 80 x (x the distance from the minimum) plus an across-arm
    /// component that must not leak in; rotated to an inertial frame at time t.
    #[test]
    fn recovers_a_linear_shear_and_selects_the_box() {
        let g = SpiralGalaxy::standard();
        let t = 0.03;
        let sb = ShearBox::default();
        let (sin_i, cos_i) = g.pitch_angle.sin_cos();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let back = pattern_rotation(&g, t).inverse();
        let (mut position, mut velocity) = (Vec::new(), Vec::new());
        let centre = minimum_point(&g, sb.radius, sb.arm);
        for _ in 0..4000 {
            let p = centre + Vector2::new(rng.random::<f64>() * 1.6 - 0.8, rng.random::<f64>() * 1.6 - 0.8);
            let r = p.norm();
            let x = wrap_pi(pattern_phase(&g, p)) * r * sin_i / 2.0;
            let (e_r, e_phi) = (p / r, Vector2::new(-p.y, p.x) / r);
            let v = (150.0 + 80.0 * x) * (cos_i * e_phi - sin_i * e_r) + 30.0 * (cos_i * e_r + sin_i * e_phi);
            position.push(back * p);
            velocity.push(back * v);
        }
        let n = position.len();
        let particles = Particles::new(position, velocity, vec![1.0; n], vec![0.05; n], vec![0.0; n]);
        let profile = shear_profile(&particles, &g, t, &sb);
        // 4000 points in 2.56 kpc^2 -> about 500 in the 0.32 kpc^2 box.
        assert!(profile.points.len() > 350 && profile.points.len() < 650, "{}", profile.points.len());
        assert!((profile.slope - 80.0).abs() < 1e-6, "{}", profile.slope);
        assert!((profile.intercept - 150.0).abs() < 1e-6);
        let c = Vector2::from(profile.centre);
        assert!((c.norm() - 2.0).abs() < 1e-12);
        for &(x, _) in &profile.points {
            // Half width 0.2 plus the box's straight edges against the curved arm.
            assert!(x.abs() < 0.25, "{x}");
        }
        // Subtracting the frame velocity of a rigid rotation lowers the slope by
        // about Omega_p (the along-arm component of Omega R e_phi grows across the arm
        // as Omega cos^2 i, plus the change of the tangent).
        let rigid = shear_profile(&particles, &g, t, &ShearBox { subtract_frame_rotation: true, ..sb });
        assert!((rigid.slope - (80.0 - g.pattern_speed)).abs() < 0.1 * g.pattern_speed, "{}", rigid.slope);
    }

    #[test]
    fn points_weigh_by_their_mass() {
        let points = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (3.0, 30.0)];
        let (slope, intercept) = least_squares(&points, &[1.0, 1.0, 1.0, 0.0]);
        assert!((slope - 1.0).abs() < 1e-12 && intercept.abs() < 1e-12, "a massless point does not count");
        let equal = least_squares(&points, &[2.0; 4]);
        let doubled: Vec<(f64, f64)> = points.iter().chain(&points).copied().collect();
        let repeated = least_squares(&doubled, &[1.0; 8]);
        assert!((equal.0 - repeated.0).abs() < 1e-12 && (equal.1 - repeated.1).abs() < 1e-12);
    }

    #[test]
    fn empty_box_gives_nan() {
        let g = SpiralGalaxy::standard();
        let p = Particles::new(vec![Vector2::new(10.0, 10.0)], vec![Vector2::zeros()], vec![1.0], vec![0.1], vec![0.0]);
        let profile = shear_profile(&p, &g, 0.0, &ShearBox::default());
        assert!(profile.points.is_empty() && profile.slope.is_nan());
    }
}
