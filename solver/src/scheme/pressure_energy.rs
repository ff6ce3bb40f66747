//! Pressure–energy SPH (Saitoh & Makino 2013, ApJ 768, 44, eqs. 17–19 with
//! their y = P; Hopkins 2013, MNRAS 428, 2840, sec. 2.2), SPEC.md section 8.5:
//! the pressure is smoothed like the density,
//!
//! ```text
//! Pbar_i = sum_j (gamma - 1) m_j u_j W(r_ij, h_i)
//! dv_i/dt = - sum_j m_j (gamma - 1)^2 u_i u_j (1/Pbar_i + 1/Pbar_j) gW_ij   + viscosity
//! du_i/dt =   sum_j m_j (gamma - 1)^2 u_i u_j / Pbar_i  v_ij . gW_ij        + viscous heating
//! ```
//!
//! so that a contact at uniform pressure, where the density and u jump
//! against each other, feels no force: Pbar is smooth there though rho is not.
//! The pair forces are antisymmetric (momentum is conserved) and du/dt pairs
//! with them (energy is conserved). (gamma - 1) u is the equation of state's
//! P(rho = 1, u), so an isothermal gas (P = c^2 rho) gives Pbar = c^2 rho.
//!
//! In the force loop a particle's pressure field holds Pbar_i and its 1/rho^2
//! field holds a_i = (gamma - 1) u_i / Pbar_i, so the terms are
//! (gamma - 1)^2 u_i u_j / Pbar_i = a_i a_j Pbar_j. The sound speed stays the
//! equation of state's, from u. Its grad-h terms (Hopkins 2013, eq. 18) are
//! not implemented: with h from the density the scene is refused.

use super::Scheme;
use crate::active::{evaluate, Active};
use crate::eos::EquationOfState;
use crate::kernel::{with_shape, Kernel};
use crate::neighbours::NeighbourLists;
use crate::particles::Particles;

/// Pressure–energy SPH (Saitoh & Makino 2013; Hopkins 2013).
#[derive(Debug, Clone, Copy, Default)]
pub struct PressureEnergySph;

impl Scheme for PressureEnergySph {
    const NAME: &'static str = "pesph";
    const CONSERVES_MOMENTUM: bool = true;
    const SMOOTHED_PRESSURE: bool = true;

    #[inline]
    fn pressure_term(&self, p_i: f64, a_i: f64, p_j: f64, a_j: f64) -> f64 {
        a_i * a_j * (p_i + p_j)
    }

    #[inline]
    fn pressure_terms(&self, p_i: f64, a_i: f64, p_j: f64, a_j: f64) -> (f64, f64) {
        (a_i * a_j * p_j, a_i * a_j * p_i)
    }

    #[inline]
    fn energy_term(&self, _p_i: f64, a_i: f64, p_j: f64, a_j: f64) -> f64 {
        a_i * a_j * p_j
    }
}

/// Pbar of the `active` particles into their pressure field, from the
/// neighbours' specific internal energies `internal_energy` (the predicted
/// ones) over the neighbour lists; the kernel's shape is chosen per particle.
pub fn compute_smoothed_pressure<K: Kernel, E: EquationOfState>(
    particles: &mut Particles,
    internal_energy: &[f64],
    lists: &NeighbourLists,
    kernel: K,
    eos: E,
    active: Active<'_>,
) {
    let Particles { mass, h, pressure, .. } = particles;
    let (mass, h) = (&*mass, &*h);
    let sum = |i: usize| {
        let (own, r2) = lists.own_with_r2(i);
        let inv_h = 1.0 / h[i];
        with_shape!(kernel, |shape| {
            let mut sum = 0.0;
            for (&j, &r2) in own.iter().zip(r2) {
                let j = j as usize;
                sum += mass[j] * eos.pressure(1.0, internal_energy[j]) * shape.w_inv(r2.sqrt(), inv_h);
            }
            sum
        })
    };
    evaluate(active, h.len(), sum, |i, p| pressure[i] = p);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pair terms are symmetric in i and j (momentum), and du/dt's term of i
    /// and of j sum to the momentum term (energy).
    #[test]
    fn pair_terms_conserve_momentum_and_energy() {
        let s = PressureEnergySph;
        let (p_i, a_i, p_j, a_j) = (1.3, 0.4, 0.7, 0.9);
        let (t_i, t_j) = s.pressure_terms(p_i, a_i, p_j, a_j);
        let (u_i, u_j) = s.pressure_terms(p_j, a_j, p_i, a_i);
        assert_eq!((t_i, t_j), (u_j, u_i));
        let energy = s.energy_term(p_i, a_i, p_j, a_j) + s.energy_term(p_j, a_j, p_i, a_i);
        assert!((energy - s.pressure_term(p_i, a_i, p_j, a_j)).abs() < 1e-15);
    }
}
