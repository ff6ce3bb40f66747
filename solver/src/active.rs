//! The particles a sum is taken for: all of them (one global time step), or the
//! active ones of an individual-time-step substep (`crate::integrate::block`).
//!
//! [`evaluate`] computes a per-particle function for the chosen particles in
//! parallel and stores the results in index order, so the result does not depend
//! on the number of threads either way.

use rayon::prelude::*;

/// A selection of particles.
#[derive(Debug, Clone, Copy)]
pub enum Active<'a> {
    All,
    /// Sorted, distinct indices.
    Only(&'a [usize]),
}

/// Evaluates `value(i)` for every selected `i` of `n` particles in parallel, then
/// hands each result to `store(i, result)` in index order.
pub fn evaluate<T: Send>(active: Active<'_>, n: usize, value: impl Fn(usize) -> T + Sync, store: impl FnMut(usize, T)) {
    evaluate_with(active, n, || (), |_, i| value(i), store);
}

/// [`evaluate`] with a scratch value that `init` makes once per parallel work
/// item and `value` may reuse from particle to particle.
pub fn evaluate_with<T: Send, W>(
    active: Active<'_>,
    n: usize,
    init: impl Fn() -> W + Sync + Send,
    value: impl Fn(&mut W, usize) -> T + Sync + Send,
    mut store: impl FnMut(usize, T),
) {
    match active {
        Active::All => {
            let values: Vec<T> = (0..n).into_par_iter().map_init(&init, |w, i| value(w, i)).collect();
            values.into_iter().enumerate().for_each(|(i, v)| store(i, v));
        }
        Active::Only(indices) => {
            let values: Vec<T> = indices.par_iter().map_init(&init, |w, &i| value(w, i)).collect();
            indices.iter().zip(values).for_each(|(&i, v)| store(i, v));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_selected_entries_change() {
        let mut out = vec![0usize; 6];
        evaluate(Active::Only(&[1, 4]), out.len(), |i| 10 * i, |i, v| out[i] = v);
        assert_eq!(out, [0, 10, 0, 0, 40, 0]);
        evaluate(Active::All, out.len(), |i| i, |i, v| out[i] = v);
        assert_eq!(out, [0, 1, 2, 3, 4, 5]);
    }
}
