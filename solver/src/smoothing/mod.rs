//! How each particle's smoothing length h is set (SPEC.md sections 3 and 8.2):
//! Wada & Koda's (2004) neighbour-count rule ([`count`], the thesis's and the
//! default), or h from the density with the grad-h terms ([`density`]). Both
//! aim at the same mean number N_av of neighbours within the support.

pub mod count;
pub mod density;

use serde::{Deserialize, Serialize};

/// Which rule sets h.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SmoothingKind {
    /// WK04's rule: h adapts to the neighbour count N_i, kept within [n_min, n_max].
    #[default]
    Count,
    /// h_i = eta (m_i / rho_i)^(1/2) solved with the density, eta from N_av.
    Density,
}

/// A scene's `[smoothing]` section: the rule, its target neighbour number and
/// the count rule's window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmoothingRule {
    pub rule: SmoothingKind,
    /// Target neighbour number N_av.
    pub n_av: f64,
    /// Smallest accepted N_i (count rule).
    pub n_min: u32,
    /// Largest accepted N_i (count rule).
    pub n_max: u32,
}

impl Default for SmoothingRule {
    /// WK04 and the thesis: the count rule with N_av = 32, N_i within 22–42.
    fn default() -> Self {
        Self { rule: SmoothingKind::Count, n_av: 32.0, n_min: 22, n_max: 42 }
    }
}

impl SmoothingRule {
    /// Whether h comes from the density, with the grad-h terms in the forces.
    pub fn from_density(&self) -> bool {
        self.rule == SmoothingKind::Density
    }
}
