//! The Balsara (1995, J. Comput. Phys. 121, 357, eq. 4.1) shear switch: the
//! pair viscosity Pi_ij is multiplied by f_ij = (f_i + f_j)/2 with
//!
//! ```text
//! f_i = |div v|_i / (|div v|_i + |curl v|_i + 1e-4 c_i / h_i)
//! ```
//!
//! so that viscosity acts in compression (f -> 1) and not in pure shear (f -> 0),
//! where constant-alpha viscosity damps Kelvin–Helmholtz modes and shears rotating
//! disks. Velocity derivatives are the standard SPH estimates (Monaghan 1992,
//! eq. 4.4 and its curl analogue) over the particle's own neighbours,
//! `div v_i = -(1/rho_i) sum_j m_j v_ij . grad_i W(r_ij, h_i)` and
//! `curl v_i = -(1/rho_i) sum_j m_j v_ij x grad_i W(r_ij, h_i)`.

use crate::active::{evaluate, Active};
use crate::domain::Domain;
use crate::kernel::{with_shape, Kernel};
use crate::neighbours::NeighbourLists;
use crate::particles::Particles;
use crate::scheme::Viscosity;
use nalgebra::Vector2;

/// A viscosity with its pair term scaled by the Balsara switch.
#[derive(Debug, Clone, Copy)]
pub struct BalsaraSwitch<V>(pub V);

impl<V: Viscosity> Viscosity for BalsaraSwitch<V> {
    const NAME: &'static str = "balsara";
    const SHEAR_SWITCH: bool = true;

    fn coefficients(&self) -> (f64, f64) {
        self.0.coefficients()
    }

    #[inline]
    fn pair(&self, r_dot_v: f64, r2: f64, h_ij: f64, c_ij: f64, rho_ij: f64) -> (f64, f64) {
        self.0.pair(r_dot_v, r2, h_ij, c_ij, rho_ij)
    }
}

/// The switch f_i of the `active` particles from the velocities `velocity`
/// (their densities, sound speeds and neighbour lists must be current); the
/// other entries of `switch` keep their values.
pub fn compute_shear_switch<K: Kernel>(
    switch: &mut Vec<f64>,
    particles: &Particles,
    velocity: &[Vector2<f64>],
    lists: &NeighbourLists,
    domain: &Domain,
    kernel: K,
    active: Active<'_>,
) {
    with_shape!(kernel, |shape| switch_with_shape(switch, particles, velocity, lists, domain, shape, active))
}

/// [`compute_shear_switch`] with a kernel of a fixed shape.
fn switch_with_shape<K: Kernel>(
    switch: &mut Vec<f64>,
    particles: &Particles,
    velocity: &[Vector2<f64>],
    lists: &NeighbourLists,
    domain: &Domain,
    kernel: K,
    active: Active<'_>,
) {
    let Particles { position, mass, h, density, sound_speed, .. } = particles;
    switch.resize(particles.len(), 0.0);
    let value = |i: usize| {
        let (mut divergence, mut curl) = (0.0, 0.0);
        let inv_h = 1.0 / h[i];
        for &j in lists.own(i) {
            let j = j as usize;
            let d = domain.separation(&position[i], &position[j]);
            let r2 = d.norm_squared();
            let r = r2.sqrt();
            let inv_r = if r2 > 0.0 { 1.0 / r } else { 0.0 };
            let grad = d * (kernel.dw_dr_inv(r, inv_h) * inv_r);
            let v_ij = velocity[i] - velocity[j];
            divergence -= mass[j] * v_ij.dot(&grad);
            curl -= mass[j] * (v_ij.x * grad.y - v_ij.y * grad.x);
        }
        let (divergence, curl) = ((divergence / density[i]).abs(), (curl / density[i]).abs());
        divergence / (divergence + curl + 1e-4 * sound_speed[i] / h[i])
    };
    evaluate(active, particles.len(), value, |i, f| switch[i] = f);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::Isothermal;
    use crate::hydro::ForceModel;
    use crate::ic::lattice::{Lattice, LatticeKind};
    use crate::integrate::{Simulation, TimeStepping};
    use crate::kernel::CubicSpline2D;
    use crate::potential::NoPotential;
    use crate::scheme::{MonaghanViscosity, StandardSph};
    use crate::smoothing::NeighbourCountRule;

    /// The switch of the particles within r < 0.5 of the centre of a lattice moving with `field`.
    fn interior_switch(field: fn(&Vector2<f64>) -> Vector2<f64>) -> Vec<f64> {
        let domain = Domain::open_box([-1.0, -1.0], [1.0, 1.0]);
        let mut p = Lattice { kind: LatticeKind::Hexagonal, nx: 40, density: 1.0, jitter: 0.0, seed: 0 }
            .build(domain.min, domain.max, 32.0);
        p.velocity = p.position.iter().map(field).collect();
        let model = ForceModel {
            kernel: CubicSpline2D,
            scheme: StandardSph,
            viscosity: BalsaraSwitch(MonaghanViscosity { alpha: 1.0, beta: 2.0 }),
            eos: Isothermal { sound_speed: 1.0 },
            potential: NoPotential,
            conductivity: None,
        };
        let sim =
            Simulation::new(p, domain, model, NeighbourCountRule::default(), TimeStepping::default(), 0.0).unwrap();
        let p = &sim.particles;
        (0..p.len()).filter(|&i| p.position[i].norm() < 0.5).map(|i| sim.shear_switch()[i]).collect()
    }

    /// f is ~1 in uniform compression v = -x and ~0 in rigid rotation v = (-y, x): both
    /// linear fields, whose SPH derivatives in a lattice interior are exact to a few
    /// per cent, against a floor 1e-4 c/h ~ 3e-3 that is small beside |div v| = 2.
    #[test]
    fn switch_is_on_in_compression_and_off_in_rotation() {
        assert!(interior_switch(|x| -x).iter().all(|&f| f > 0.99));
        assert!(interior_switch(|x| Vector2::new(-x.y, x.x)).iter().all(|&f| f < 0.01));
    }
}
