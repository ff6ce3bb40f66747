//! The pair arithmetic of the force loop (SPEC.md section 4) over blocks of
//! neighbours gathered into contiguous arrays.
//!
//! A particle's neighbours are scattered in memory; their fields are first copied
//! from the particle arrays ([`PairFields`]) into one [`NeighbourBlock`] of at
//! most [`BLOCK`] entries, and the pair terms are
//! then evaluated by a loop over those arrays with no index lookups and no
//! branches, which the compiler turns into vector instructions. The terms are
//! summed afterwards in list order, so the result is the same, bit for bit, as a
//! pair-by-pair loop, and on x86-64 the AVX2 build of the same loop (chosen at run
//! time) gives the same bits as the baseline one: both round every operation
//! alike and neither fuses multiplies into adds.

use crate::domain::Domain;
use crate::eos::EquationOfState;
use crate::kernel::{with_shape, Kernel};
use crate::scheme::conductivity::Conductivity;
use crate::scheme::{Scheme, Viscosity};
use nalgebra::Vector2;

/// Neighbours per block.
pub const BLOCK: usize = 64;

/// The fields of one particle that a pair term reads.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairParticle {
    pub position: Vector2<f64>,
    /// The velocity the viscosity sees (the predicted one, SPEC.md section 5).
    pub velocity: Vector2<f64>,
    pub mass: f64,
    pub h: f64,
    pub inv_h: f64,
    pub sound_speed: f64,
    pub density: f64,
    pub pressure: f64,
    pub inv_rho2: f64,
    /// The viscosity factor f_i (0 when the viscosity is not switched).
    pub switch: f64,
    /// The specific internal energy the pressure was taken from (read by the
    /// conductivity only).
    pub internal_energy: f64,
    /// The conductivity coefficient alpha_i (read by the conductivity only).
    pub conduction: f64,
}

/// The per-particle arrays the pair terms read: views of the particle store,
/// the predicted velocities and energies and the switches, with 1/h and
/// 1/rho^2 taken once per particle.
#[derive(Debug, Clone, Copy)]
pub struct PairFields<'a> {
    pub position: &'a [Vector2<f64>],
    /// The velocities the viscosity sees (the predicted ones, SPEC.md section 5).
    pub velocity: &'a [Vector2<f64>],
    pub mass: &'a [f64],
    pub h: &'a [f64],
    pub inv_h: &'a [f64],
    pub sound_speed: &'a [f64],
    pub density: &'a [f64],
    pub pressure: &'a [f64],
    pub inv_rho2: &'a [f64],
    /// The viscosity factors f_j; empty when the viscosity is not switched (0 is read).
    pub switch: &'a [f64],
    /// The specific internal energies; empty without conductivity (0 is read).
    pub internal_energy: &'a [f64],
    /// The conductivity coefficients alpha_j; empty when every particle has
    /// `constant_conduction`.
    pub conduction: &'a [f64],
    pub constant_conduction: f64,
}

impl PairFields<'_> {
    /// Panics unless every index of `block` is below the length of every
    /// column (the empty optional ones aside), so that the gathers of the
    /// block need no check of their own.
    #[inline]
    fn check_indices(&self, block: &[u32]) {
        let n = self.position.len();
        let required = [self.mass, self.h, self.inv_h, self.sound_speed, self.density, self.pressure, self.inv_rho2];
        let optional = [self.switch, self.internal_energy, self.conduction];
        let columns_fit = self.velocity.len() >= n
            && required.iter().all(|c| c.len() >= n)
            && optional.iter().all(|c| c.is_empty() || c.len() >= n);
        let largest = block.iter().copied().max().map_or(0, |j| j as usize + 1);
        assert!(columns_fit && largest <= n, "neighbour index beyond the particle arrays");
    }

    /// The fields of particle j.
    #[inline]
    pub fn get(&self, j: usize) -> PairParticle {
        PairParticle {
            position: self.position[j],
            velocity: self.velocity[j],
            mass: self.mass[j],
            h: self.h[j],
            inv_h: self.inv_h[j],
            sound_speed: self.sound_speed[j],
            density: self.density[j],
            pressure: self.pressure[j],
            inv_rho2: self.inv_rho2[j],
            switch: self.switch.get(j).copied().unwrap_or(0.0),
            internal_energy: self.internal_energy.get(j).copied().unwrap_or(0.0),
            conduction: self.conduction.get(j).copied().unwrap_or(self.constant_conduction),
        }
    }
}

/// The sums of the pair terms of one particle.
#[derive(Debug, Clone, Copy, Default)]
pub struct PairSums {
    /// sum_j -m_j (pressure term + Pi_ij) gW_ij.
    pub acceleration: Vector2<f64>,
    /// sum_j m_j (P_i/rho_i^2 + Pi_ij/2) v_ij . gW_ij.
    pub energy_rate: f64,
    /// max_j |mu_ij|.
    pub max_mu: f64,
}

/// The pair physics: kernel, scheme, viscosity and conductivity (the equation of
/// state enters as a type parameter only, for whether du/dt is wanted).
#[derive(Debug, Clone, Copy)]
pub struct PairModel<K, S, V> {
    pub kernel: K,
    pub scheme: S,
    pub viscosity: V,
    /// Artificial conductivity (ideal gas only; ignored otherwise).
    pub conductivity: Option<Conductivity>,
    /// The grad-h form of the pressure terms (h from the density).
    pub grad_h: bool,
}

/// Up to [`BLOCK`] neighbours of one particle, field by field, with the pair
/// terms of each once evaluated.
#[derive(Debug, Clone)]
pub struct NeighbourBlock {
    len: usize,
    dx: [f64; BLOCK],
    dy: [f64; BLOCK],
    dvx: [f64; BLOCK],
    dvy: [f64; BLOCK],
    mass: [f64; BLOCK],
    h: [f64; BLOCK],
    inv_h: [f64; BLOCK],
    sound_speed: [f64; BLOCK],
    density: [f64; BLOCK],
    pressure: [f64; BLOCK],
    inv_rho2: [f64; BLOCK],
    switch: [f64; BLOCK],
    internal_energy: [f64; BLOCK],
    conduction: [f64; BLOCK],
    ax: [f64; BLOCK],
    ay: [f64; BLOCK],
    du: [f64; BLOCK],
    mu: [f64; BLOCK],
}

impl Default for NeighbourBlock {
    fn default() -> Self {
        let zeros = [0.0; BLOCK];
        Self {
            len: 0,
            dx: zeros,
            dy: zeros,
            dvx: zeros,
            dvy: zeros,
            mass: zeros,
            h: zeros,
            inv_h: zeros,
            sound_speed: zeros,
            density: zeros,
            pressure: zeros,
            inv_rho2: zeros,
            switch: zeros,
            internal_energy: zeros,
            conduction: zeros,
            ax: zeros,
            ay: zeros,
            du: zeros,
            mu: zeros,
        }
    }
}

impl NeighbourBlock {
    /// Adds the pair terms of `centre` with every neighbour in `neighbours` (any
    /// length) to `sums`, block by block, in list order, with the pair loop
    /// compiled for the model's kernel shape and for whether it conducts heat.
    pub fn accumulate<K: Kernel, S: Scheme, V: Viscosity, E: EquationOfState>(
        &mut self,
        centre: &PairParticle,
        neighbours: &[u32],
        particles: &PairFields<'_>,
        domain: &Domain,
        model: &PairModel<K, S, V>,
        sums: &mut PairSums,
    ) {
        let PairModel { kernel, scheme, viscosity, conductivity, grad_h } = *model;
        let (c, n, p, d) = (centre, neighbours, particles, domain);
        let conducts = conductivity.is_some() && E::EVOLVES_ENERGY;
        with_shape!(kernel, |shape| {
            let model = PairModel { kernel: shape, scheme, viscosity, conductivity, grad_h };
            match (conducts, grad_h) {
                (true, false) => self.accumulate_shape::<_, S, V, E, true, false>(c, n, p, d, &model, sums),
                (false, false) => self.accumulate_shape::<_, S, V, E, false, false>(c, n, p, d, &model, sums),
                (true, true) => self.accumulate_shape::<_, S, V, E, true, true>(c, n, p, d, &model, sums),
                (false, true) => self.accumulate_shape::<_, S, V, E, false, true>(c, n, p, d, &model, sums),
            }
        })
    }

    /// [`Self::accumulate`] with a kernel of a fixed shape, with the conductivity
    /// term when `CONDUCT` and the grad-h pressure terms when `GRAD_H`.
    fn accumulate_shape<
        K: Kernel,
        S: Scheme,
        V: Viscosity,
        E: EquationOfState,
        const CONDUCT: bool,
        const GRAD_H: bool,
    >(
        &mut self,
        centre: &PairParticle,
        neighbours: &[u32],
        particles: &PairFields<'_>,
        domain: &Domain,
        model: &PairModel<K, S, V>,
        sums: &mut PairSums,
    ) {
        for block in neighbours.chunks(BLOCK) {
            self.gather::<CONDUCT>(centre, block, particles, domain);
            self.evaluate_dispatch::<K, S, V, E, CONDUCT, GRAD_H>(centre, model);
            for k in 0..self.len {
                sums.acceleration.x += self.ax[k];
                sums.acceleration.y += self.ay[k];
                if E::EVOLVES_ENERGY {
                    sums.energy_rate += self.du[k];
                }
                sums.max_mu = sums.max_mu.max(self.mu[k]);
            }
        }
    }

    /// Copies the fields of the neighbours in `block`, all of one neighbour in
    /// one pass (the viscosity factors only when the viscosity is switched, the
    /// internal energies and conductivity coefficients only when `CONDUCT`).
    fn gather<const CONDUCT: bool>(
        &mut self,
        centre: &PairParticle,
        block: &[u32],
        particles: &PairFields<'_>,
        domain: &Domain,
    ) {
        let block = &block[..block.len().min(BLOCK)];
        self.len = block.len();
        let f = particles;
        f.check_indices(block);
        // A local copy, so that the domain's fields stay in registers across the loop.
        let domain = *domain;
        let switched = !f.switch.is_empty();
        let constant_conduction = f.conduction.is_empty();
        for (k, &j) in block.iter().enumerate() {
            let j = j as usize;
            // SAFETY: `check_indices` found every j of the block below the length of every column.
            let (position, velocity) = unsafe { (f.position.get_unchecked(j), f.velocity.get_unchecked(j)) };
            let d = domain.separation(&centre.position, position);
            let dv = centre.velocity - velocity;
            self.dx[k] = d.x;
            self.dy[k] = d.y;
            self.dvx[k] = dv.x;
            self.dvy[k] = dv.y;
            // SAFETY: as above.
            unsafe {
                self.mass[k] = *f.mass.get_unchecked(j);
                self.h[k] = *f.h.get_unchecked(j);
                self.inv_h[k] = *f.inv_h.get_unchecked(j);
                self.sound_speed[k] = *f.sound_speed.get_unchecked(j);
                self.density[k] = *f.density.get_unchecked(j);
                self.pressure[k] = *f.pressure.get_unchecked(j);
                self.inv_rho2[k] = *f.inv_rho2.get_unchecked(j);
                if switched {
                    self.switch[k] = *f.switch.get_unchecked(j);
                }
                if CONDUCT {
                    self.internal_energy[k] = *f.internal_energy.get_unchecked(j);
                    self.conduction[k] =
                        if constant_conduction { f.constant_conduction } else { *f.conduction.get_unchecked(j) };
                }
            }
        }
    }

    #[inline]
    fn evaluate_dispatch<
        K: Kernel,
        S: Scheme,
        V: Viscosity,
        E: EquationOfState,
        const CONDUCT: bool,
        const GRAD_H: bool,
    >(
        &mut self,
        centre: &PairParticle,
        model: &PairModel<K, S, V>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2, checked on the line above.
            unsafe { self.evaluate_avx2::<K, S, V, E, CONDUCT, GRAD_H>(centre, model) };
            return;
        }
        self.evaluate::<K, S, V, E, CONDUCT, GRAD_H>(centre, model);
    }

    /// [`Self::evaluate`] compiled for AVX2 (four f64 lanes instead of two).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn evaluate_avx2<
        K: Kernel,
        S: Scheme,
        V: Viscosity,
        E: EquationOfState,
        const CONDUCT: bool,
        const GRAD_H: bool,
    >(
        &mut self,
        centre: &PairParticle,
        model: &PairModel<K, S, V>,
    ) {
        self.evaluate::<K, S, V, E, CONDUCT, GRAD_H>(centre, model);
    }

    /// The pair terms of every gathered neighbour: SPEC.md section 4 with the
    /// kernel-averaged gradient `gW_ij = 0.5 [grad W(r_ij, h_i) + grad W(r_ij, h_j)]`.
    /// With `CONDUCT`, du/dt gains the artificial conductivity
    /// (`crate::scheme::conductivity`) with Fbar_ij the same averaged dW/dr.
    /// With `GRAD_H` the pressure terms take grad W(r_ij, h_i) and
    /// grad W(r_ij, h_j) apart (the 1/rho^2 fields then hold 1/(Omega rho^2)),
    /// and du/dt's pressure part grad W(r_ij, h_i); the viscosity keeps gW_ij.
    /// The self pair (r_ij = 0, v_ij = 0) gives exact zeros.
    #[inline(always)]
    fn evaluate<K: Kernel, S: Scheme, V: Viscosity, E: EquationOfState, const CONDUCT: bool, const GRAD_H: bool>(
        &mut self,
        centre: &PairParticle,
        model: &PairModel<K, S, V>,
    ) {
        let n = self.len.min(BLOCK);
        let conductivity = model.conductivity.unwrap_or_default();
        for k in 0..n {
            let (dx, dy) = (self.dx[k], self.dy[k]);
            let r2 = dx * dx + dy * dy;
            let r = r2.sqrt();
            let inv_r = if r2 > 0.0 { 1.0 / r } else { 0.0 };
            let (dw_i, dw_j) = (model.kernel.dw_dr_inv(r, centre.inv_h), model.kernel.dw_dr_inv(r, self.inv_h[k]));
            let dwdr = 0.5 * (dw_i + dw_j);
            let (gx, gy) = (dx * (dwdr * inv_r), dy * (dwdr * inv_r));
            let rho_ij = 0.5 * (centre.density + self.density[k]);
            let r_dot_v = self.dvx[k] * dx + self.dvy[k] * dy;
            let (mut pi_ij, mu) = model.viscosity.pair(
                r_dot_v,
                r2,
                0.5 * (centre.h + self.h[k]),
                0.5 * (centre.sound_speed + self.sound_speed[k]),
                rho_ij,
            );
            if V::SWITCHED {
                pi_ij *= 0.5 * (centre.switch + self.switch[k]);
            }
            let v_dot_g = self.dvx[k] * gx + self.dvy[k] * gy;
            if GRAD_H {
                let (term_i, term_j) =
                    model.scheme.pressure_terms(centre.pressure, centre.inv_rho2, self.pressure[k], self.inv_rho2[k]);
                let radial = (term_i * dw_i + term_j * dw_j + pi_ij * dwdr) * inv_r;
                let weight = self.mass[k] * radial;
                self.ax[k] = -(dx * weight);
                self.ay[k] = -(dy * weight);
            } else {
                let term =
                    model.scheme.pressure_term(centre.pressure, centre.inv_rho2, self.pressure[k], self.inv_rho2[k])
                        + pi_ij;
                let weight = self.mass[k] * term;
                self.ax[k] = -(gx * weight);
                self.ay[k] = -(gy * weight);
            }
            if E::EVOLVES_ENERGY {
                let energy_pressure =
                    model.scheme.energy_term(centre.pressure, centre.inv_rho2, self.pressure[k], self.inv_rho2[k]);
                self.du[k] = if GRAD_H {
                    self.mass[k] * (energy_pressure * dw_i + 0.5 * pi_ij * dwdr) * (r_dot_v * inv_r)
                } else {
                    self.mass[k] * (energy_pressure + 0.5 * pi_ij) * v_dot_g
                };
                if CONDUCT {
                    let factor = conductivity.pair(
                        0.5 * (centre.conduction + self.conduction[k]),
                        centre.internal_energy - self.internal_energy[k],
                        centre.pressure - self.pressure[k],
                        r_dot_v * inv_r,
                        rho_ij,
                    );
                    self.du[k] += self.mass[k] * factor * dwdr;
                }
            }
            self.mu[k] = mu;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::IdealGas;
    use crate::kernel::SceneKernel;
    use crate::scheme::conductivity::ConductionSignal;
    use crate::scheme::{MonaghanViscosity, StandardSph, SwitchedViscosity, ViscositySwitches};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    type Model = PairModel<SceneKernel, StandardSph, SwitchedViscosity<MonaghanViscosity>>;

    /// The particles' fields as the arrays [`PairFields`] views.
    struct Columns {
        position: Vec<Vector2<f64>>,
        velocity: Vec<Vector2<f64>>,
        scalars: [Vec<f64>; 10],
    }

    impl Columns {
        fn of(particles: &[PairParticle]) -> Self {
            let column = |f: fn(&PairParticle) -> f64| particles.iter().map(f).collect();
            Columns {
                position: particles.iter().map(|p| p.position).collect(),
                velocity: particles.iter().map(|p| p.velocity).collect(),
                scalars: [
                    column(|p| p.mass),
                    column(|p| p.h),
                    column(|p| p.inv_h),
                    column(|p| p.sound_speed),
                    column(|p| p.density),
                    column(|p| p.pressure),
                    column(|p| p.inv_rho2),
                    column(|p| p.switch),
                    column(|p| p.internal_energy),
                    column(|p| p.conduction),
                ],
            }
        }

        fn fields(&self) -> PairFields<'_> {
            let [mass, h, inv_h, sound_speed, density, pressure, inv_rho2, switch, internal_energy, conduction] =
                &self.scalars;
            PairFields {
                position: &self.position,
                velocity: &self.velocity,
                mass,
                h,
                inv_h,
                sound_speed,
                density,
                pressure,
                inv_rho2,
                switch,
                internal_energy,
                conduction,
                constant_conduction: 0.0,
            }
        }
    }

    fn random_particle(rng: &mut ChaCha8Rng) -> PairParticle {
        let h = rng.random_range(0.5..2.0);
        let density = rng.random_range(0.5..2.0);
        PairParticle {
            position: Vector2::new(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)),
            velocity: Vector2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
            mass: rng.random_range(0.5..1.5),
            h,
            inv_h: 1.0 / h,
            sound_speed: rng.random_range(0.5..1.5),
            density,
            pressure: rng.random_range(0.5..1.5),
            inv_rho2: 1.0 / (density * density),
            switch: rng.random_range(0.0..1.0),
            internal_energy: rng.random_range(0.5..1.5),
            conduction: rng.random_range(0.0..1.0),
        }
    }

    fn model(kernel: SceneKernel, grad_h: bool) -> Model {
        PairModel {
            kernel,
            scheme: StandardSph,
            viscosity: SwitchedViscosity {
                viscosity: MonaghanViscosity { alpha: 1.0, beta: 2.0 },
                switches: ViscositySwitches { balsara: true, time_dependent: None },
            },
            conductivity: Some(Conductivity::constant(1.0, ConductionSignal::Combined)),
            grad_h,
        }
    }

    /// The AVX2 build of the pair loop gives the same bits as the baseline build
    /// for every kernel, which the thread- and machine-independence of the
    /// results relies on.
    #[test]
    fn avx2_and_baseline_pair_terms_are_identical() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: nothing to compare");
            return;
        }
        for kernel in SceneKernel::ALL {
            avx2_and_baseline_agree::<false>(kernel);
            avx2_and_baseline_agree::<true>(kernel);
        }
    }

    fn avx2_and_baseline_agree<const GRAD_H: bool>(kernel: SceneKernel) {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let particles: Vec<PairParticle> = (0..BLOCK).map(|_| random_particle(&mut rng)).collect();
        let neighbours: Vec<u32> = (0..BLOCK as u32).collect();
        let domain = Domain::open_box([-2.0, -2.0], [2.0, 2.0]);
        let centre = random_particle(&mut rng);
        let (mut baseline, mut avx2) = (NeighbourBlock::default(), NeighbourBlock::default());
        let columns = Columns::of(&particles);
        baseline.gather::<true>(&centre, &neighbours, &columns.fields(), &domain);
        avx2.gather::<true>(&centre, &neighbours, &columns.fields(), &domain);
        baseline.evaluate::<_, _, _, IdealGas, true, GRAD_H>(&centre, &model(kernel, GRAD_H));
        // SAFETY: the caller checked AVX2 support.
        unsafe { avx2.evaluate_avx2::<_, _, _, IdealGas, true, GRAD_H>(&centre, &model(kernel, GRAD_H)) };
        for k in 0..BLOCK {
            for (a, b) in
                [(baseline.ax, avx2.ax), (baseline.ay, avx2.ay), (baseline.du, avx2.du), (baseline.mu, avx2.mu)]
            {
                assert_eq!(a[k].to_bits(), b[k].to_bits(), "{}: pair {k}", kernel.name());
            }
        }
        assert!(baseline.ax.iter().any(|&a| a != 0.0), "the test pairs must interact");
    }

    /// With a coefficient per particle the conductivity's pair terms stay
    /// antisymmetric: at equal velocities (no pressure or viscous work) the
    /// energy particle i gains from j is what j loses to i, to round-off.
    #[test]
    fn conduction_with_a_coefficient_per_particle_exchanges_energy_antisymmetrically() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut particles: Vec<PairParticle> = (0..BLOCK).map(|_| random_particle(&mut rng)).collect();
        for p in &mut particles {
            p.velocity = Vector2::new(0.2, -0.1);
        }
        let domain = Domain::open_box([-2.0, -2.0], [2.0, 2.0]);
        let model = model(SceneKernel::WendlandC2, false);
        let columns = Columns::of(&particles);
        let gained = |i: usize, j: usize| {
            let (mut block, mut sums) = (NeighbourBlock::default(), PairSums::default());
            let fields = columns.fields();
            block.accumulate::<_, _, _, IdealGas>(&particles[i], &[j as u32], &fields, &domain, &model, &mut sums);
            particles[i].mass * sums.energy_rate
        };
        let mut exchanged = 0;
        for i in 0..BLOCK {
            for j in 0..i {
                let (forward, backward) = (gained(i, j), gained(j, i));
                assert!(
                    (forward + backward).abs() <= 1e-14 * forward.abs(),
                    "pair ({i}, {j}): {forward} vs {backward}"
                );
                exchanged += usize::from(forward != 0.0);
            }
        }
        assert!(exchanged > 100, "only {exchanged} pairs exchanged energy");
    }

    /// A particle's own entry in its list (r = 0, v = 0) adds nothing.
    #[test]
    fn self_pair_adds_exact_zeros() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let centre = random_particle(&mut rng);
        let domain = Domain::open_box([-2.0, -2.0], [2.0, 2.0]);
        for grad_h in [false, true] {
            let mut block = NeighbourBlock::default();
            let mut sums = PairSums::default();
            let model = model(SceneKernel::WendlandC4, grad_h);
            let columns = Columns::of(&[centre]);
            block.accumulate::<_, _, _, IdealGas>(&centre, &[0], &columns.fields(), &domain, &model, &mut sums);
            assert_eq!((sums.acceleration, sums.energy_rate, sums.max_mu), (Vector2::zeros(), 0.0, 0.0));
        }
    }
}
