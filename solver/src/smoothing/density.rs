//! Smoothing length from density (SPEC.md section 8.2; Springel & Hernquist
//! 2002, MNRAS 333, 649, sec. 2; Price 2012, J. Comput. Phys. 231, 759,
//! sec. 3.1): in 2D `h_i = eta (m_i / rho_i)^(1/2)` with
//! `rho_i = sum_j m_j W(r_ij, h_i)`, solved per particle, so that h is a smooth
//! function of the positions and the equations of motion gain the grad-h term
//!
//! ```text
//! Omega_i = 1 + (h_i / (2 rho_i)) sum_j m_j dW(r_ij, h_i)/dh_i
//! ```
//!
//! (`crate::pair_block` with it). A support S h holding N neighbours of a
//! uniform gas gives N = pi S^2 eta^2, so eta = (N_av / (pi S^2))^(1/2): 1.596
//! for the count rule's N_av = 32.
//!
//! The root of `f(h) = h^2 rho(h) - m eta^2` is found by Newton–Raphson,
//! `f'(h) = 2 h rho Omega`, inside a bracket: h^2 W(r, h) is a function of r/h
//! that does not grow with r/h for these kernels, so f never decreases with h
//! and the bracket holds the root. A Newton step that leaves the bracket is
//! replaced by the false-position point of its ends (the root often sits at
//! the end, where a neighbour's r_ij reaches the support and f has a kink),
//! or by bisection.

use super::SmoothingRule;
use crate::kernel::Kernel;

/// Converged when |f| is at most this fraction of m eta^2, or a step changes h
/// by at most this fraction.
pub const TOLERANCE: f64 = 1e-8;
/// Newton or bisection steps before the solve is declared stuck.
pub const MAX_ITERATIONS: usize = 100;
/// Neighbours are gathered out to this multiple of the trial support, so
/// that the steps of a solve rarely gather again.
const SEARCH_SKIN: f64 = 1.25;

/// The r_ij^2 and m_j of one neighbour.
pub type Neighbour = (f64, f64);

impl SmoothingRule {
    /// eta of `h = eta (m / rho)^(1/2)` from N_av, for a kernel of support `support` h.
    pub fn eta(&self, support: f64) -> f64 {
        (self.n_av / (std::f64::consts::PI * support * support)).sqrt()
    }

    /// h of a particle of mass `mass` from the guess `h`, with
    /// `gather(radius, neighbours)` replacing `neighbours` by every particle
    /// (self included) within `radius`. Returns h, or the last trial h when the
    /// solve does not converge.
    pub fn solve_density_h<K: Kernel>(
        &self,
        kernel: K,
        mass: f64,
        mut h: f64,
        neighbours: &mut Vec<Neighbour>,
        mut gather: impl FnMut(f64, &mut Vec<Neighbour>),
    ) -> Result<f64, f64> {
        let target = mass * self.eta(K::SUPPORT).powi(2);
        // The bracket's ends and f there.
        let (mut below, mut above) = ((0.0_f64, -target), (f64::INFINITY, f64::INFINITY));
        let mut reach = 0.0;
        for _ in 0..MAX_ITERATIONS {
            if K::SUPPORT * h > reach {
                reach = SEARCH_SKIN * K::SUPPORT * h;
                gather(reach, neighbours);
            }
            let (rho, drho_dh) = density_and_derivative(kernel, h, neighbours);
            let f = h * h * rho - target;
            if f.abs() <= TOLERANCE * target {
                return Ok(h);
            }
            if f < 0.0 {
                below = (h, f);
            } else {
                above = (h, f);
            }
            let slope = 2.0 * h * rho + h * h * drho_dh;
            let inside = |x: f64| x > below.0 && x < above.0;
            let newton = h - f / slope;
            let false_position = below.0 - below.1 * (above.0 - below.0) / (above.1 - below.1);
            let next = if inside(newton) {
                newton
            } else if !above.0.is_finite() {
                2.0 * h
            } else if inside(false_position) {
                false_position
            } else {
                0.5 * (below.0 + above.0)
            };
            if (next - h).abs() <= TOLERANCE * h {
                return Ok(next);
            }
            h = next;
        }
        Err(h)
    }
}

/// (rho(h), d rho / dh) over the `neighbours` within the support of h.
fn density_and_derivative<K: Kernel>(kernel: K, h: f64, neighbours: &[Neighbour]) -> (f64, f64) {
    let inv_h = 1.0 / h;
    let (mut rho, mut drho_dh) = (0.0, 0.0);
    for &(r2, m) in neighbours {
        let r = r2.sqrt();
        let w = kernel.w_inv(r, inv_h);
        rho += m * w;
        drho_dh -= m * (2.0 * w + r * kernel.dw_dr_inv(r, inv_h)) * inv_h;
    }
    (rho, drho_dh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{CubicSpline2D, WendlandC4};
    use crate::smoothing::SmoothingKind;

    /// The (r^2, m) of a square lattice of spacing 1 and unit masses around a
    /// point offset from a lattice site by (0.3, 0.1), out to `radius`.
    fn lattice(radius: f64, out: &mut Vec<Neighbour>) {
        out.clear();
        let n = radius.ceil() as i32 + 1;
        for i in -n..=n {
            for j in -n..=n {
                let r2 = (f64::from(i) - 0.3).powi(2) + (f64::from(j) - 0.1).powi(2);
                if r2 < radius * radius {
                    out.push((r2, 1.0));
                }
            }
        }
    }

    /// On a unit-density lattice the solved h gives h^2 rho = m eta^2 to the
    /// tolerance, from guesses far too small and far too large, and
    /// h ~ eta (the density is ~1).
    #[test]
    fn solved_h_satisfies_the_density_relation() {
        let rule = SmoothingRule { rule: SmoothingKind::Density, ..SmoothingRule::default() };
        for guess in [0.05, 1.0, 1.6, 40.0] {
            let mut buffer = Vec::new();
            let h = rule.solve_density_h(CubicSpline2D, 1.0, guess, &mut buffer, lattice).unwrap();
            let mut all = Vec::new();
            lattice(2.0 * h, &mut all);
            let (rho, _) = density_and_derivative(CubicSpline2D, h, &all);
            let eta = rule.eta(2.0);
            assert!((h * h * rho / (eta * eta) - 1.0).abs() < 1e-6, "guess {guess}: h {h}, rho {rho}");
            assert!((h / eta - 1.0).abs() < 0.02, "guess {guess}: h {h} against eta {eta}");
        }
    }

    /// d rho / dh is the derivative of rho(h): against a central difference.
    #[test]
    fn density_derivative_matches_finite_differences() {
        let mut all = Vec::new();
        lattice(6.0, &mut all);
        for h in [1.3, 1.7, 2.4] {
            let (_, analytic) = density_and_derivative(WendlandC4, h, &all);
            let step = 1e-5 * h;
            let (up, _) = density_and_derivative(WendlandC4, h + step, &all);
            let (down, _) = density_and_derivative(WendlandC4, h - step, &all);
            let numeric = (up - down) / (2.0 * step);
            assert!((analytic - numeric).abs() < 1e-6 * analytic.abs().max(1e-3), "h {h}: {analytic} vs {numeric}");
        }
    }

    /// eta for N_av = 32 within a support of 2h: N = pi (2 eta)^2.
    #[test]
    fn eta_gives_the_target_neighbour_number() {
        let eta = SmoothingRule::default().eta(2.0);
        assert!((std::f64::consts::PI * (2.0 * eta).powi(2) - 32.0).abs() < 1e-12);
    }
}
