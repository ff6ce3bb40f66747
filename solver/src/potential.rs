//! External potentials: the acceleration a_ext(r, t) of SPEC.md section 4.

use nalgebra::Vector2;

/// A (possibly time-dependent) external potential.
pub trait ExternalPotential: Sync + Send + 'static {
    /// Phi(r, t).
    fn potential(&self, position: &Vector2<f64>, time: f64) -> f64;
    /// -grad Phi(r, t).
    fn acceleration(&self, position: &Vector2<f64>, time: f64) -> Vector2<f64>;
}

/// No external potential.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoPotential;

impl ExternalPotential for NoPotential {
    #[inline]
    fn potential(&self, _: &Vector2<f64>, _: f64) -> f64 {
        0.0
    }

    #[inline]
    fn acceleration(&self, _: &Vector2<f64>, _: f64) -> Vector2<f64> {
        Vector2::zeros()
    }
}

/// The galaxy potential of the thesis (sec. 2.3), in the corrected forms of
/// SPEC.md section 6: a Plummer core
/// `Phi0(R) = -sqrt(27/4) v_max^2 a / sqrt(R^2 + a^2)`, whose circular velocity
/// peaks at v_max at R = sqrt(2) a, and a two-armed logarithmic spiral rotating
/// at the pattern speed Omega_p,
/// `Phi1 = eps(t) a R^2 / (R^2 + a^2)^(3/2) Phi0(R) cos(2 (phi - Omega_p t) + 2 cot(i) ln(R / R0))`,
/// in the inertial frame (phi counter-clockwise; for counter-clockwise rotation the
/// arms trail). `eps(t) = eps0 min(1, t / ramp_time)` (no ramp when ramp_time = 0).
/// Units: kpc, km/s, kpc/(km/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpiralGalaxy {
    /// Core radius a.
    pub core_radius: f64,
    pub v_max: f64,
    /// Arm pitch angle i, radians.
    pub pitch_angle: f64,
    /// Spiral strength eps0 (0: axisymmetric).
    pub strength: f64,
    /// Reference radius R0 of the arm phase.
    pub reference_radius: f64,
    /// Pattern speed Omega_p (km/s/kpc).
    pub pattern_speed: f64,
    /// Time over which eps grows linearly from 0 to eps0 (0: on at t = 0).
    pub ramp_time: f64,
}

impl SpiralGalaxy {
    /// The thesis standard: a = 1 kpc, v_max = 220 km/s, i = 10 deg, eps0 = 0.1,
    /// R0 = 0.9 kpc, Omega_p = 26.1 km/s/kpc, spiral on at t = 0.
    pub fn standard() -> Self {
        Self {
            core_radius: 1.0,
            v_max: 220.0,
            pitch_angle: 10f64.to_radians(),
            strength: 0.1,
            reference_radius: 0.9,
            pattern_speed: 26.1,
            ramp_time: 0.0,
        }
    }

    /// sqrt(27/4) v_max^2 a, the core's strength.
    fn core_constant(&self) -> f64 {
        (27.0f64 / 4.0).sqrt() * self.v_max * self.v_max * self.core_radius
    }

    /// Phi0(R).
    pub fn axisymmetric(&self, radius: f64) -> f64 {
        -self.core_constant() / (radius * radius + self.core_radius * self.core_radius).sqrt()
    }

    /// Circular velocity of the axisymmetric part, sqrt(R dPhi0/dR).
    pub fn circular_velocity(&self, radius: f64) -> f64 {
        let s = radius * radius + self.core_radius * self.core_radius;
        (self.core_constant() * radius * radius / (s * s.sqrt())).sqrt()
    }

    /// eps(t).
    pub fn strength_at(&self, time: f64) -> f64 {
        if self.ramp_time > 0.0 {
            self.strength * (time / self.ramp_time).clamp(0.0, 1.0)
        } else {
            self.strength
        }
    }

    /// The arm phase psi = 2 (phi - Omega_p t) + 2 cot(i) ln(R / R0).
    pub fn arm_phase(&self, radius: f64, azimuth: f64, time: f64) -> f64 {
        2.0 * (azimuth - self.pattern_speed * time)
            + 2.0 / self.pitch_angle.tan() * (radius / self.reference_radius).ln()
    }

    /// Azimuths of the potential minimum at radius R and time t (cos psi = 1, since
    /// Phi0 < 0): `phi = Omega_p t - cot(i) ln(R / R0) + n pi`.
    pub fn minimum_azimuth(&self, radius: f64, time: f64, n: i32) -> f64 {
        self.pattern_speed * time - (radius / self.reference_radius).ln() / self.pitch_angle.tan()
            + n as f64 * std::f64::consts::PI
    }
}

impl ExternalPotential for SpiralGalaxy {
    fn potential(&self, position: &Vector2<f64>, time: f64) -> f64 {
        let r = position.norm();
        let a = self.core_radius;
        let phi0 = self.axisymmetric(r);
        let eps = self.strength_at(time);
        if eps == 0.0 || r == 0.0 {
            return phi0;
        }
        let shape = eps * a * r * r / (r * r + a * a).powf(1.5);
        phi0 * (1.0 + shape * self.arm_phase(r, position.y.atan2(position.x), time).cos())
    }

    fn acceleration(&self, position: &Vector2<f64>, time: f64) -> Vector2<f64> {
        let r = position.norm();
        if r == 0.0 {
            return Vector2::zeros();
        }
        let a = self.core_radius;
        let s = r * r + a * a;
        let phi0 = -self.core_constant() / s.sqrt();
        let dphi0 = self.core_constant() * r / (s * s.sqrt());
        let (cos_phi, sin_phi) = (position.x / r, position.y / r);
        let mut d_radial = dphi0;
        let mut d_azimuthal = 0.0;
        let eps = self.strength_at(time);
        if eps != 0.0 {
            let shape = eps * a * r * r / (s * s.sqrt());
            let dshape = eps * a * r * (2.0 * a * a - r * r) / (s * s * s.sqrt());
            let psi = self.arm_phase(r, position.y.atan2(position.x), time);
            let (sin_psi, cos_psi) = psi.sin_cos();
            let cot = 1.0 / self.pitch_angle.tan();
            d_radial += (dshape * phi0 + shape * dphi0) * cos_psi - shape * phi0 * sin_psi * 2.0 * cot / r;
            d_azimuthal = -shape * phi0 * sin_psi * 2.0 / r;
        }
        // a = -grad Phi, from polar components to Cartesian.
        Vector2::new(-(d_radial * cos_phi - d_azimuthal * sin_phi), -(d_radial * sin_phi + d_azimuthal * cos_phi))
    }
}

/// A scene's potential, chosen when the scene is read: one build of the
/// integrator serves scenes with and without the galaxy, where a type per
/// potential doubled the integrator's instantiations and the build time.
#[derive(Debug, Clone, Copy)]
pub enum ScenePotential {
    None,
    SpiralGalaxy(SpiralGalaxy),
}

impl ExternalPotential for ScenePotential {
    #[inline]
    fn potential(&self, position: &Vector2<f64>, time: f64) -> f64 {
        match self {
            Self::None => NoPotential.potential(position, time),
            Self::SpiralGalaxy(galaxy) => galaxy.potential(position, time),
        }
    }

    #[inline]
    fn acceleration(&self, position: &Vector2<f64>, time: f64) -> Vector2<f64> {
        match self {
            Self::None => NoPotential.acceleration(position, time),
            Self::SpiralGalaxy(galaxy) => galaxy.acceleration(position, time),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// v_c peaks at v_max at R = sqrt(2) a (SPEC.md section 6), to 1e-12.
    #[test]
    fn circular_velocity_peaks_at_v_max() {
        let g = SpiralGalaxy::standard();
        let peak = 2f64.sqrt() * g.core_radius;
        assert!((g.circular_velocity(peak) / g.v_max - 1.0).abs() < 1e-12);
        for r in [0.5, 1.0, 1.3, 1.5, 2.0, 4.0] {
            assert!(g.circular_velocity(r) < g.v_max * (1.0 + 1e-12), "R = {r}");
        }
        assert!(g.circular_velocity(peak * 0.99) < g.v_max && g.circular_velocity(peak * 1.01) < g.v_max);
    }

    /// a = -grad Phi by central differences at random points and times, relative
    /// 1e-7 (step 1e-5 kpc: truncation ~1e-10, round-off ~1e-11 relative).
    #[test]
    fn acceleration_is_minus_gradient() {
        let g = SpiralGalaxy { ramp_time: 0.05, ..SpiralGalaxy::standard() };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let p = Vector2::new(rng.random::<f64>() * 16.0 - 8.0, rng.random::<f64>() * 16.0 - 8.0);
            let t = rng.random::<f64>() * 0.2;
            let e = 1e-5;
            let dx = Vector2::new(e, 0.0);
            let dy = Vector2::new(0.0, e);
            let grad = Vector2::new(
                (g.potential(&(p + dx), t) - g.potential(&(p - dx), t)) / (2.0 * e),
                (g.potential(&(p + dy), t) - g.potential(&(p - dy), t)) / (2.0 * e),
            );
            let acc = g.acceleration(&p, t);
            assert!((acc + grad).norm() < 1e-7 * acc.norm(), "at {p} t = {t}: {acc} vs {}", -grad);
        }
    }

    /// The potential is lowest, along a circle, on phi = Omega_p t - cot(i) ln(R/R0) + n pi.
    #[test]
    fn potential_minimum_lies_on_the_arm_curve() {
        let g = SpiralGalaxy::standard();
        let t = 0.07;
        for r in [0.8, 2.0, 4.0, 7.0] {
            let at = |phi: f64| g.potential(&Vector2::new(r * phi.cos(), r * phi.sin()), t);
            let samples = 20_000;
            let best = (0..samples)
                .map(|k| k as f64 / samples as f64 * std::f64::consts::TAU)
                .min_by(|a, b| at(*a).total_cmp(&at(*b)))
                .unwrap();
            let expected = g.minimum_azimuth(r, t, 0);
            let off = (best - expected).rem_euclid(std::f64::consts::PI);
            let off = off.min(std::f64::consts::PI - off);
            assert!(off < 2.0 * std::f64::consts::TAU / samples as f64, "R = {r}: {best} vs {expected}");
        }
    }

    /// Trailing arms for counter-clockwise rotation: the minimum's azimuth falls
    /// (lags the rotation) as R grows.
    #[test]
    fn arms_trail() {
        let g = SpiralGalaxy::standard();
        assert!(g.minimum_azimuth(4.0, 0.0, 0) < g.minimum_azimuth(2.0, 0.0, 0));
    }
}
