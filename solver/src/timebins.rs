//! Hierarchical power-of-two time bins for individual time steps (as in GADGET-2,
//! Springel 2005, section 5, and SWIFT).
//!
//! A block step of length `base` is divided into [`TICKS`] = 2^[`MAX_DEPTH`] integer
//! ticks. A particle in bin b takes steps of `TICKS >> b` ticks (`base / 2^b`),
//! each starting on a multiple of its length, so that every particle's step ends
//! on the ticks of all coarser bins and all particles meet again at the end of
//! the block. A particle may move to a shorter bin at the end of any of its
//! steps; to a longer one only where that step would start on a multiple of its
//! length, and by at most one bin at a time.
//!
//! The Saitoh & Makino (2009, ApJ 697, L99) limiter keeps each particle's step
//! within [`LIMITER_RATIO`] of its neighbours' (bin at least the largest
//! neighbour bin minus [`LIMITER_BINS`]), so that a shock running into gas on long steps wakes
//! it before it arrives.

/// Levels of halving below the block step.
pub const MAX_DEPTH: u32 = 40;
/// Ticks per block step.
pub const TICKS: u64 = 1 << MAX_DEPTH;
/// Largest ratio of a particle's step to a neighbour's under the limiter.
/// Saitoh & Makino (2009) use 4; 2 conserves energy far better on
/// `scenes/sedov.toml` (energy change 5.1e-5 against 3.6e-3) for nearly the
/// same saving of particle updates (5.1x against 5.4x).
pub const LIMITER_RATIO: u32 = 2;
/// Bins between a particle and its neighbours that the limiter allows (log2 of [`LIMITER_RATIO`]).
pub const LIMITER_BINS: u8 = LIMITER_RATIO.trailing_zeros() as u8;

/// Length in ticks of a step in bin `bin`.
#[inline]
pub fn length(bin: u8) -> u64 {
    TICKS >> bin
}

/// The longest bin whose step, `base / 2^b`, is at most `dt`; `None` when even
/// the deepest bin is too long.
pub fn bin_for(dt: f64, base: f64) -> Option<u8> {
    if dt >= base {
        return Some(0);
    }
    let ratio = base / dt;
    let mut bin = ratio.log2().ceil().max(0.0) as u32;
    // log2 can round across a power of two; settle the bin on the exact condition.
    while bin > 0 && base / 2f64.powi(bin as i32 - 1) <= dt {
        bin -= 1;
    }
    while base / 2f64.powi(bin as i32) > dt {
        bin += 1;
    }
    (bin <= MAX_DEPTH).then_some(bin as u8)
}

/// The largest power of two at most `dt` (`dt` itself when it is not a
/// positive finite number).
pub fn power_of_two_at_most(dt: f64) -> f64 {
    if !(dt.is_finite() && dt > 0.0) {
        return dt;
    }
    let mut power = 2f64.powi(dt.log2().floor() as i32);
    // log2 can round across a power of two; settle on the exact condition.
    while power > dt {
        power *= 0.5;
    }
    while 2.0 * power <= dt {
        power *= 2.0;
    }
    power
}

/// The longest bin whose steps may start at `tick` (tick 0 allows bin 0).
#[inline]
pub fn shortest_aligned(tick: u64) -> u8 {
    if tick == 0 {
        0
    } else {
        (MAX_DEPTH - tick.trailing_zeros().min(MAX_DEPTH)) as u8
    }
}

/// The bin of a particle's next step starting at `tick`: the criterion's bin
/// `wanted`, no longer than one bin above its last bin `last`, than the steps that
/// may start at `tick`, or (with the limiter) than [`LIMITER_BINS`] above its
/// shortest neighbour's bin `neighbours`.
pub fn next_bin(wanted: u8, last: u8, tick: u64, neighbours: Option<u8>) -> u8 {
    let mut bin = wanted.max(last.saturating_sub(1)).max(shortest_aligned(tick));
    if let Some(shortest) = neighbours {
        bin = bin.max(shortest.saturating_sub(LIMITER_BINS));
    }
    bin
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bin_is_the_longest_step_within_the_criterion() {
        assert_eq!(bin_for(2.0, 1.0), Some(0));
        assert_eq!(bin_for(1.0, 1.0), Some(0));
        assert_eq!(bin_for(0.5, 1.0), Some(1));
        assert_eq!(bin_for(0.4999, 1.0), Some(2));
        assert_eq!(bin_for(0.3, 1.0), Some(2));
        assert_eq!(bin_for(1e-13, 1.0), None);
        for k in 0..200 {
            let dt = 1.37f64.powi(-k);
            let bin = bin_for(dt, 1.0).unwrap_or(u8::MAX);
            if bin as u32 <= MAX_DEPTH {
                assert!(1.0 / 2f64.powi(bin as i32) <= dt, "dt {dt}, bin {bin}");
                assert!(bin == 0 || 1.0 / 2f64.powi(bin as i32 - 1) > dt, "dt {dt}, bin {bin}");
            }
        }
    }

    #[test]
    fn blocks_are_powers_of_two() {
        assert_eq!(power_of_two_at_most(1.0), 1.0);
        assert_eq!(power_of_two_at_most(0.0042), 1.0 / 256.0);
        assert_eq!(power_of_two_at_most(3.0), 2.0);
        assert_eq!(power_of_two_at_most(0.0), 0.0);
        for k in -60..60 {
            let dt = 1.37f64.powi(k);
            let p = power_of_two_at_most(dt);
            assert!(p <= dt && 2.0 * p > dt && p.log2().fract() == 0.0, "dt {dt}, power {p}");
        }
    }

    #[test]
    fn steps_start_on_multiples_of_their_length() {
        assert_eq!(shortest_aligned(0), 0);
        assert_eq!(shortest_aligned(TICKS / 2), 1);
        assert_eq!(shortest_aligned(TICKS / 4 * 3), 2);
        assert_eq!(shortest_aligned(1), MAX_DEPTH as u8);
        for tick in [1u64, 6, 1 << 20, TICKS / 8 * 5] {
            let bin = shortest_aligned(tick);
            assert_eq!(tick % length(bin), 0);
            assert_ne!(tick % length(bin - 1), 0);
        }
    }

    #[test]
    fn a_step_grows_by_one_bin_at_most_and_only_where_aligned() {
        // Wants bin 0 after bin 3, at the middle of the block: one bin up, to 2.
        assert_eq!(next_bin(0, 3, TICKS / 2, None), 2);
        // At an odd multiple of an eighth only bin 3 or deeper can start.
        assert_eq!(next_bin(0, 3, TICKS / 8 * 3, None), 3);
        // Shortening is always allowed.
        assert_eq!(next_bin(7, 3, TICKS / 8 * 3, None), 7);
    }

    #[test]
    fn the_limiter_keeps_steps_within_twice_the_neighbours() {
        assert_eq!(LIMITER_BINS, 1);
        assert_eq!(next_bin(0, 0, 0, Some(5)), 4);
        assert_eq!(next_bin(4, 4, 0, Some(5)), 4);
    }
}
