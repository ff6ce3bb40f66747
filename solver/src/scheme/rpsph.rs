//! Relative-pressure SPH (rpSPH) of Abel (2011, MNRAS 413, 271; arXiv:1003.0937),
//! thesis eq. (2.18) with its leading minus sign restored (SPEC.md section 4):
//! `dv_i/dt = - sum_j m_j ((P_j - P_i)/rho_j^2 + Pi_ij) gW_ij`.
//!
//! The pressure force vanishes exactly where pressure is uniform, which removes the
//! lattice noise of standard SPH; the pair forces are not antisymmetric, so linear
//! and angular momentum are not conserved exactly (thesis sections 2.2 and 3.4).

use super::Scheme;

/// rpSPH (Abel 2011).
#[derive(Debug, Clone, Copy, Default)]
pub struct RelativePressureSph;

impl Scheme for RelativePressureSph {
    const NAME: &'static str = "rpsph";
    const CONSERVES_MOMENTUM: bool = false;

    #[inline]
    fn pressure_term(&self, p_i: f64, _inv_rho2_i: f64, p_j: f64, inv_rho2_j: f64) -> f64 {
        (p_j - p_i) * inv_rho2_j
    }

    /// The grad-h form of Springel & Hernquist (2002, eq. 8), on which Abel
    /// built rpSPH, with P_i subtracted from both pressures: the h_i term vanishes.
    #[inline]
    fn pressure_terms(&self, p_i: f64, _inv_rho2_i: f64, p_j: f64, inv_rho2_j: f64) -> (f64, f64) {
        (0.0, (p_j - p_i) * inv_rho2_j)
    }
}
