//! The SPH sums: density (SPEC.md section 3) and the momentum and energy
//! equations (SPEC.md section 4), generic over kernel, scheme, viscosity and
//! equation of state so that a scene pays only for the terms it uses.
//!
//! Each particle gathers over its own neighbours in list order, so the results do
//! not depend on the number of threads.

use crate::active::{evaluate, evaluate_with, Active};
use crate::domain::Domain;
use crate::eos::EquationOfState;
use crate::kernel::{with_shape, Kernel};
use crate::neighbours::NeighbourLists;
use crate::pair_block::{NeighbourBlock, PairFields, PairModel, PairSums};
use crate::particles::Particles;
use crate::potential::ExternalPotential;
use crate::scheme::conductivity::Conductivity;
use crate::scheme::{Scheme, Viscosity};
use nalgebra::Vector2;
use rayon::prelude::*;

/// Density by summation over r_ij < S h_i, self included: `rho_i = sum_j m_j W(r_ij, h_i)`,
/// with the r_ij the neighbour lists hold, for the `active` particles. Also
/// records their neighbour counts N_i and, with `grad_h`, their grad-h factors
/// `Omega_i = 1 + (h_i / (2 rho_i)) sum_j m_j dW(r_ij, h_i)/dh` (SPEC.md section 8.2).
pub fn compute_density<K: Kernel>(
    particles: &mut Particles,
    lists: &NeighbourLists,
    kernel: K,
    grad_h: bool,
    active: Active<'_>,
) {
    with_shape!(kernel, |shape| match grad_h {
        true => density_with_shape::<_, true>(particles, lists, shape, active),
        false => density_with_shape::<_, false>(particles, lists, shape, active),
    })
}

/// [`compute_density`] with a kernel of a fixed shape.
fn density_with_shape<K: Kernel, const GRAD_H: bool>(
    particles: &mut Particles,
    lists: &NeighbourLists,
    kernel: K,
    active: Active<'_>,
) {
    let Particles { mass, h, density, neighbour_count, omega, .. } = particles;
    let (mass, h) = (&*mass, &*h);
    let sum = |i: usize| {
        let (own, r2) = lists.own_with_r2(i);
        let inv_h = 1.0 / h[i];
        let (mut sum, mut dsum_dh) = (0.0, 0.0);
        for (&j, &r2) in own.iter().zip(r2) {
            let r = r2.sqrt();
            let w = kernel.w_inv(r, inv_h);
            sum += mass[j as usize] * w;
            if GRAD_H {
                dsum_dh -= mass[j as usize] * (2.0 * w + r * kernel.dw_dr_inv(r, inv_h)) * inv_h;
            }
        }
        let omega = if GRAD_H { 1.0 + h[i] * dsum_dh / (2.0 * sum) } else { 1.0 };
        (sum, own.len() as u32, omega)
    };
    evaluate(active, h.len(), sum, |i, (rho, count, o)| {
        density[i] = rho;
        neighbour_count[i] = count;
        omega[i] = o;
    });
}

/// Pressure and sound speed of the `active` particles from density and the given
/// specific internal energy (the particles' own, or a predicted one).
pub fn apply_equation_of_state<E: EquationOfState>(
    particles: &mut Particles,
    internal_energy: &[f64],
    eos: E,
    active: Active<'_>,
) {
    let Particles { density, pressure, sound_speed, .. } = particles;
    let density = &*density;
    let state =
        |i: usize| (eos.pressure(density[i], internal_energy[i]), eos.sound_speed(density[i], internal_energy[i]));
    evaluate(active, density.len(), state, |i, (p, c)| {
        pressure[i] = p;
        sound_speed[i] = c;
    });
}

/// 1/h and 1/rho^2 of every particle, as the force loop last took them
/// ([`compute_forces`]).
#[derive(Debug, Clone, Default)]
pub struct PairReciprocals {
    inv_h: Vec<f64>,
    inv_rho2: Vec<f64>,
}

/// Everything the force loop needs besides the particles.
pub struct ForceModel<K, S, V, E, P> {
    pub kernel: K,
    pub scheme: S,
    pub viscosity: V,
    pub eos: E,
    pub potential: P,
    /// Artificial conductivity (Price 2008), for an ideal gas.
    pub conductivity: Option<Conductivity>,
}

/// Accelerations, du/dt (ideal gas only) and max_j |mu_ij| of the `active`
/// particles (their neighbours may be any), with the viscosity
/// evaluated at `viscosity_velocity` (the predicted velocity, SPEC.md section 5)
/// and, for a switched viscosity, scaled by (f_i + f_j)/2 of
/// `viscosity_factor` (not read otherwise); with conductivity, heat flows between
/// the `internal_energy` values (the predicted ones the pressure was taken from),
/// which pressure–energy SPH also reads for its a_i, with the particles'
/// coefficients `conduction_alpha` when the conductivity is switched (its
/// constant alpha otherwise).
///
/// Pairs are r_ij < S max(h_i, h_j) with the kernel-averaged gradient
/// `gW_ij = 0.5 [grad_i W(r_ij, h_i) + grad_i W(r_ij, h_j)]`. The energy equation is
/// `du_i/dt = sum_j m_j (P_i/rho_i^2 + Pi_ij/2) v_ij . gW_ij`. With `grad_h` (h
/// from the density) the pressure terms take each particle's own gradient and
/// 1/(Omega rho^2) instead (SPEC.md section 8.2, `crate::pair_block`).
///
/// The pair terms are evaluated in blocks of gathered neighbours
/// (`crate::pair_block`): 1/h and 1/rho^2 are taken once per particle, into
/// `per_particle`, and the kernel and the viscosity are branch-free, so the
/// pair loop vectorises. For fewer than a quarter of the particles active,
/// only theirs and their neighbours' 1/h and 1/rho^2 are written (the others
/// are left as they were and not read), so a substep with few active
/// particles costs little more than their pairs.
#[allow(clippy::too_many_arguments)]
pub fn compute_forces<K, S, V, E, P>(
    particles: &mut Particles,
    viscosity_velocity: &[Vector2<f64>],
    viscosity_factor: &[f64],
    internal_energy: &[f64],
    conduction_alpha: &[f64],
    per_particle: &mut PairReciprocals,
    lists: &NeighbourLists,
    domain: &Domain,
    model: &ForceModel<K, S, V, E, P>,
    grad_h: bool,
    time: f64,
    active: Active<'_>,
) where
    K: Kernel,
    S: Scheme,
    V: Viscosity,
    E: EquationOfState,
    P: ExternalPotential,
{
    let Particles {
        position,
        mass,
        h,
        density,
        pressure,
        sound_speed,
        acceleration,
        internal_energy_rate,
        max_mu,
        omega,
        ..
    } = particles;
    let (position, mass, h, density, pressure, sound_speed, omega) =
        (&*position, &*mass, &*h, &*density, &*pressure, &*sound_speed, &*omega);
    let conducts = E::EVOLVES_ENERGY && model.conductivity.is_some();
    let switched_conduction = conducts && model.conductivity.is_some_and(|c| c.switch.is_some());
    let reciprocals = |i: usize| {
        let inv_rho2 = if S::SMOOTHED_PRESSURE {
            model.eos.pressure(1.0, internal_energy[i]) / pressure[i]
        } else if grad_h {
            1.0 / (omega[i] * density[i] * density[i])
        } else {
            1.0 / (density[i] * density[i])
        };
        (1.0 / h[i], inv_rho2)
    };
    let n = position.len();
    let PairReciprocals { inv_h, inv_rho2 } = per_particle;
    match active {
        Active::Only(indices) if 4 * indices.len() < n => {
            inv_h.resize(n, 0.0);
            inv_rho2.resize(n, 0.0);
            let mut needed = vec![false; n];
            for &i in indices {
                for j in lists.all(i) {
                    needed[j] = true;
                }
            }
            let read: Vec<usize> = needed.par_iter().enumerate().filter(|(_, &r)| r).map(|(j, _)| j).collect();
            let values: Vec<(f64, f64)> = read.par_iter().map(|&j| reciprocals(j)).collect();
            for (&j, (a, b)) in read.iter().zip(values) {
                (inv_h[j], inv_rho2[j]) = (a, b);
            }
        }
        _ => {
            inv_h.resize(n, 0.0);
            inv_rho2.resize(n, 0.0);
            inv_h.par_iter_mut().zip(inv_rho2.par_iter_mut()).enumerate().for_each(|(i, (a, b))| {
                (*a, *b) = reciprocals(i);
            });
        }
    }
    let fields = PairFields {
        position,
        velocity: viscosity_velocity,
        mass,
        h,
        inv_h,
        sound_speed,
        density,
        pressure,
        inv_rho2,
        switch: if V::SWITCHED { viscosity_factor } else { &[] },
        internal_energy: if conducts { internal_energy } else { &[] },
        conduction: if switched_conduction { conduction_alpha } else { &[] },
        constant_conduction: model.conductivity.map_or(0.0, |c| c.alpha),
    };
    let pair_model = PairModel {
        kernel: model.kernel,
        scheme: model.scheme,
        viscosity: model.viscosity,
        conductivity: model.conductivity,
        grad_h,
    };
    let pair_sums = |block: &mut Box<NeighbourBlock>, i: usize| {
        let centre = fields.get(i);
        let mut sums = PairSums::default();
        for neighbours in [lists.own(i), lists.extra(i)] {
            block.accumulate::<K, S, V, E>(&centre, neighbours, &fields, domain, &pair_model, &mut sums);
        }
        (sums.acceleration + model.potential.acceleration(&position[i], time), sums.energy_rate, sums.max_mu)
    };
    evaluate_with(active, position.len(), Box::<NeighbourBlock>::default, pair_sums, |i, (a, dudt, mu)| {
        acceleration[i] = a;
        internal_energy_rate[i] = dudt;
        max_mu[i] = mu;
    });
}
