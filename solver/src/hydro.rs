//! The SPH sums: density (SPEC.md section 3) and the momentum and energy
//! equations (SPEC.md section 4), generic over kernel, scheme, viscosity and
//! equation of state so that a scene pays only for the terms it uses.
//!
//! Each particle gathers over its own neighbours in list order, so the results do
//! not depend on the number of threads.

use crate::domain::Domain;
use crate::eos::EquationOfState;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourLists;
use crate::pair_block::{NeighbourBlock, PairModel, PairParticle, PairSums};
use crate::particles::Particles;
use crate::potential::ExternalPotential;
use crate::scheme::{Scheme, Viscosity};
use nalgebra::Vector2;
use rayon::prelude::*;

/// Density by summation over r_ij < S h_i, self included: `rho_i = sum_j m_j W(r_ij, h_i)`,
/// with the r_ij the neighbour lists hold. Also records the neighbour count N_i.
pub fn compute_density<K: Kernel>(particles: &mut Particles, lists: &NeighbourLists, kernel: K) {
    let Particles { mass, h, density, neighbour_count, .. } = particles;
    let (mass, h) = (&*mass, &*h);
    density.par_iter_mut().zip(neighbour_count.par_iter_mut()).enumerate().for_each(|(i, (rho, count))| {
        let (own, r2) = lists.own_with_r2(i);
        let inv_h = 1.0 / h[i];
        let mut sum = 0.0;
        for (&j, &r2) in own.iter().zip(r2) {
            sum += mass[j as usize] * kernel.w_inv(r2.sqrt(), inv_h);
        }
        *rho = sum;
        *count = own.len() as u32;
    });
}

/// Pressure and sound speed from density and the given specific internal energy
/// (the particles' own, or a predicted one).
pub fn apply_equation_of_state<E: EquationOfState>(particles: &mut Particles, internal_energy: &[f64], eos: E) {
    let Particles { density, pressure, sound_speed, .. } = particles;
    pressure
        .par_iter_mut()
        .zip(sound_speed.par_iter_mut())
        .zip(density.par_iter().zip(internal_energy.par_iter()))
        .for_each(|((p, c), (&rho, &u))| {
            *p = eos.pressure(rho, u);
            *c = eos.sound_speed(rho, u);
        });
}

/// Everything the force loop needs besides the particles.
pub struct ForceModel<K, S, V, E, P> {
    pub kernel: K,
    pub scheme: S,
    pub viscosity: V,
    pub eos: E,
    pub potential: P,
}

/// Accelerations, du/dt (ideal gas only) and max_j |mu_ij|, with the viscosity
/// evaluated at `viscosity_velocity` (the predicted velocity, SPEC.md section 5)
/// and, for a viscosity with the shear switch, scaled by (f_i + f_j)/2 of
/// `shear_switch` (not read otherwise).
///
/// Pairs are r_ij < S max(h_i, h_j) with the kernel-averaged gradient
/// `gW_ij = 0.5 [grad_i W(r_ij, h_i) + grad_i W(r_ij, h_j)]`. The energy equation is
/// `du_i/dt = sum_j m_j (P_i/rho_i^2 + Pi_ij/2) v_ij . gW_ij`.
///
/// The pair terms are evaluated in blocks of gathered neighbours
/// (`crate::pair_block`): 1/h and 1/rho^2 are taken once per particle, and the
/// kernel and the viscosity are branch-free, so the pair loop vectorises.
pub fn compute_forces<K, S, V, E, P>(
    particles: &mut Particles,
    viscosity_velocity: &[Vector2<f64>],
    shear_switch: &[f64],
    lists: &NeighbourLists,
    domain: &Domain,
    model: &ForceModel<K, S, V, E, P>,
    time: f64,
) where
    K: Kernel,
    S: Scheme,
    V: Viscosity,
    E: EquationOfState,
    P: ExternalPotential,
{
    let Particles {
        position, mass, h, density, pressure, sound_speed, acceleration, internal_energy_rate, max_mu, ..
    } = particles;
    let (position, mass, h, density, pressure, sound_speed) =
        (&*position, &*mass, &*h, &*density, &*pressure, &*sound_speed);
    let pair_particles: Vec<PairParticle> = (0..position.len())
        .into_par_iter()
        .map(|i| PairParticle {
            position: position[i],
            velocity: viscosity_velocity[i],
            mass: mass[i],
            h: h[i],
            inv_h: 1.0 / h[i],
            sound_speed: sound_speed[i],
            density: density[i],
            pressure: pressure[i],
            inv_rho2: 1.0 / (density[i] * density[i]),
            switch: if V::SHEAR_SWITCH { shear_switch[i] } else { 0.0 },
        })
        .collect();
    let pair_model = PairModel { kernel: model.kernel, scheme: model.scheme, viscosity: model.viscosity };
    acceleration
        .par_iter_mut()
        .zip(internal_energy_rate.par_iter_mut())
        .zip(max_mu.par_iter_mut())
        .enumerate()
        .for_each_init(Box::<NeighbourBlock>::default, |block, (i, ((acc, dudt), mu_max))| {
            let centre = pair_particles[i];
            let mut sums = PairSums::default();
            for neighbours in [lists.own(i), lists.extra(i)] {
                block.accumulate::<K, S, V, E>(&centre, neighbours, &pair_particles, domain, &pair_model, &mut sums);
            }
            *acc = sums.acceleration + model.potential.acceleration(&position[i], time);
            *dudt = sums.energy_rate;
            *mu_max = sums.max_mu;
        });
}
