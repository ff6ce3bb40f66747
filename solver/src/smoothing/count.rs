//! The neighbour-count rule of Wada & Koda (2004), thesis eq. (2.5), SPEC.md section 3.
//!
//! After each step `h_i <- h_i * 0.5 * (1 + sqrt(N_av / N_i))`, with N_i the number
//! of particles within 2 h_i (self included). When N_i falls outside
//! [n_min, n_max], the rule is applied again to that particle and N_i re-counted,
//! until it lies inside (at most [`MAX_ITERATIONS`] times).
//!
//! Where the count jumps across the whole window (a strongly compressed sheet of
//! particles, where growing h adds a full row of neighbours at once), the rule
//! alone would oscillate. [`SmoothingRule::settle`] then brackets h between
//! the largest h with too few and the smallest with too many neighbours and
//! bisects; if no h in the bracket lands inside the window, it takes the smallest
//! h with at least `n_min` neighbours (the bracket's upper end). This choice is
//! ours: SPEC.md section 3 is silent on counts that cannot be reached.

use super::SmoothingRule;

/// Re-count iterations before a particle's neighbour count is declared stuck.
pub const MAX_ITERATIONS: usize = 60;

impl SmoothingRule {
    /// One application of the rule.
    #[inline]
    pub fn adapt(&self, h: f64, count: u32) -> f64 {
        h * 0.5 * (1.0 + (self.n_av / count.max(1) as f64).sqrt())
    }

    #[inline]
    pub fn accepts(&self, count: u32) -> bool {
        (self.n_min..=self.n_max).contains(&count)
    }

    /// Adjusts h until `count(h)` (neighbours within 2h, self included) lies in
    /// the window, as the module documentation describes. Returns h, or the last
    /// count when no h with at least `n_min` neighbours was found.
    pub fn settle(&self, mut h: f64, mut count: impl FnMut(f64) -> u32) -> Result<f64, u32> {
        let mut too_few: f64 = 0.0;
        let mut too_many = f64::INFINITY;
        let mut n = count(h);
        for _ in 0..MAX_ITERATIONS {
            if self.accepts(n) {
                return Ok(h);
            }
            if n < self.n_min {
                too_few = too_few.max(h);
            } else {
                too_many = too_many.min(h);
            }
            if too_many.is_finite() && too_many - too_few <= 1e-9 * too_many {
                return Ok(too_many);
            }
            let next = self.adapt(h, n);
            h = if next > too_few && next < too_many { next } else { 0.5 * (too_few + too_many) };
            n = count(h);
        }
        if self.accepts(n) {
            Ok(h)
        } else if too_many.is_finite() {
            Ok(too_many)
        } else {
            Err(n)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Particles on a line, spacing 1: N(h) = 2 floor(2h) + 1 (odd counts only),
    /// reaches 23, 25, ... inside [22, 42].
    #[test]
    fn settles_into_window_on_a_line() {
        let rule = SmoothingRule::default();
        let line = |h: f64| 2 * (2.0 * h - 1e-12).floor() as u32 + 1;
        for start in [0.01, 1.0, 7.0, 100.0] {
            let h = rule.settle(start, line).unwrap();
            assert!(rule.accepts(line(h)), "start {start}: h {h} count {}", line(h));
        }
    }

    /// A count that jumps from 10 straight to 60 at h = 1: no h is inside the
    /// window, so the smallest h with at least n_min neighbours (~1) is taken.
    #[test]
    fn takes_smallest_sufficient_h_when_the_window_is_jumped() {
        let rule = SmoothingRule::default();
        let jump = |h: f64| if h < 1.0 { 10 } else { 60 };
        let h = rule.settle(0.3, jump).unwrap();
        assert!((1.0..1.0 + 1e-6).contains(&h), "h = {h}");
    }
}
