//! Neighbour search for a few active particles among many: one
//! [`NeighbourGrid`] of all particles, and the particles binned by smoothing
//! length into levels, each level a grid of its own members.
//!
//! A substep of individual time steps (`crate::integrate`) needs, for its active
//! particles only, every j with r_ij < S max(h_i, h_j): a single grid would have
//! to be searched out to the support of the widest kernel anywhere (in a galaxy,
//! a particle of the sparse outskirts), or be rebuilt whole with lists for all.
//! The grid of all particles finds the j with r_ij < S h_i. Level k holds the
//! particles with `2^k h_min <= h < 2^(k+1) h_min`; only the levels whose widest
//! support reaches beyond S h_i are searched, out to that support, which is at
//! most twice the level's narrowest (a few of the level's cells), for the j with
//! S h_i <= r_ij < S h_j.
//!
//! Nothing reorders the particles; results depend on positions and smoothing
//! lengths alone, not on the number of threads.

use crate::domain::Domain;
use crate::neighbours::{median, NeighbourGrid};
use nalgebra::Vector2;

/// Levels beyond the last share it (a spread of 2^16 in h).
const MAX_LEVELS: usize = 16;

/// Some particles in a grid of their own, sorted by its cells.
#[derive(Debug, Default)]
struct SortedSet {
    grid: NeighbourGrid,
    /// Particle index of each sorted slot.
    members: Vec<u32>,
    /// Positions in sorted order.
    positions: Vec<Vector2<f64>>,
    /// Supports S h_j in sorted order (levels only).
    supports: Vec<f64>,
    /// The widest support S h_j of a member (levels only).
    reach: f64,
}

impl SortedSet {
    /// Grids the particles `members` (their positions in `positions`, in the
    /// same order) in cells sized for searches out to `cell_reach`.
    fn build(&mut self, members: &[u32], positions: &[Vector2<f64>], cell_reach: f64, domain: &Domain) {
        let order = self.grid.build_for_reach(positions, cell_reach, domain);
        self.positions.clear();
        self.positions.extend(order.iter().map(|&s| positions[s as usize]));
        self.members.clear();
        self.members.extend(order.iter().map(|&s| members[s as usize]));
    }

    /// The members' supports S h_j in sorted order and the widest of them.
    fn record_supports(&mut self, h: &[f64], support: f64) {
        self.supports.clear();
        self.supports.extend(self.members.iter().map(|&j| support * h[j as usize]));
        self.reach = self.supports.iter().copied().fold(0.0, f64::max);
    }
}

/// All particles in one grid, and binned by smoothing length into levels.
#[derive(Debug, Default)]
pub struct NeighbourLevels {
    all: SortedSet,
    levels: Vec<SortedSet>,
    identity: Vec<u32>,
    level_of: Vec<u8>,
    /// The particles grouped by level, `first[k]` the start of level k.
    by_level: Vec<u32>,
    first: Vec<usize>,
    member_positions: Vec<Vector2<f64>>,
    median_scratch: Vec<f64>,
}

impl NeighbourLevels {
    /// Grids all particles, bins them by `h` and grids each level, for kernel
    /// support `support` (in units of h). The grid of all particles has cells
    /// sized for the supports of the particles `searching` (the active ones,
    /// whose smoothing lengths are mostly below the median).
    pub fn build(&mut self, positions: &[Vector2<f64>], h: &[f64], searching: &[usize], support: f64, domain: &Domain) {
        self.build_all(positions, h, searching, support, domain);
        self.build_levels(positions, h, support, domain);
    }

    /// The first part of [`Self::build`]: the grid of all particles, enough for
    /// [`Self::count_within`].
    pub fn build_all(
        &mut self,
        positions: &[Vector2<f64>],
        h: &[f64],
        searching: &[usize],
        support: f64,
        domain: &Domain,
    ) {
        if self.identity.len() != h.len() {
            self.identity = (0..h.len() as u32).collect();
        }
        let reach = support * median(searching.iter().map(|&i| h[i]), &mut self.median_scratch);
        self.all.build(&self.identity, positions, reach, domain);
    }

    /// The second part of [`Self::build`]: the levels of smoothing length, for
    /// the positions of the last [`Self::build_all`] and the smoothing lengths `h`.
    pub fn build_levels(&mut self, positions: &[Vector2<f64>], h: &[f64], support: f64, domain: &Domain) {
        let h_min = h.iter().copied().fold(f64::INFINITY, f64::min);
        self.level_of.clear();
        self.level_of.extend(h.iter().map(|&hj| floor_log2(hj / h_min).min(MAX_LEVELS - 1) as u8));
        let count = self.level_of.iter().map(|&k| k as usize + 1).max().unwrap_or(0);
        // Counting sort by level: `by_level[first[k]..first[k + 1]]` are level k's members.
        self.first.clear();
        self.first.resize(count + 1, 0);
        for &k in &self.level_of {
            self.first[k as usize + 1] += 1;
        }
        for k in 0..count {
            self.first[k + 1] += self.first[k];
        }
        self.by_level.clear();
        self.by_level.resize(h.len(), 0);
        let mut next = self.first.clone();
        for (j, &k) in self.level_of.iter().enumerate() {
            self.by_level[next[k as usize]] = j as u32;
            next[k as usize] += 1;
        }
        self.levels.resize_with(count, SortedSet::default);
        self.levels.truncate(count);
        for (k, level) in self.levels.iter_mut().enumerate() {
            let members = &self.by_level[self.first[k]..self.first[k + 1]];
            self.member_positions.clear();
            self.member_positions.extend(members.iter().map(|&j| positions[j as usize]));
            // Cells for the middle of the level's range of supports.
            let cell_reach = support * h_min * 2f64.powi(k as i32) * std::f64::consts::SQRT_2;
            level.build(members, &self.member_positions, cell_reach, domain);
            level.record_supports(h, support);
        }
    }

    /// Appends every particle j with r_ij < `radius` to `indices`, and r_ij^2
    /// to `r2`.
    pub fn collect_within(&self, x: &Vector2<f64>, radius: f64, indices: &mut Vec<u32>, r2: &mut Vec<f64>) {
        let all = &self.all;
        let first = indices.len();
        all.grid.collect_within(x, radius, &all.positions, indices, r2);
        for slot in &mut indices[first..] {
            *slot = all.members[*slot as usize];
        }
    }

    /// Calls `visit(j)` for every particle j with `radius` <= r_ij < S h_j (h_j
    /// of the last build), level by level (only levels that reach beyond `radius`).
    pub fn for_each_reaching(&self, x: &Vector2<f64>, radius: f64, mut visit: impl FnMut(usize)) {
        let r2_own = radius * radius;
        for level in self.levels.iter().filter(|level| level.reach > radius) {
            level.grid.for_each_within(x, level.reach, &level.positions, |slot, _, r2| {
                let reach = level.supports[slot];
                if r2 >= r2_own && r2 < reach * reach {
                    visit(level.members[slot] as usize);
                }
            });
        }
    }

    /// Number of particles with |x - x_j| < radius.
    pub fn count_within(&self, x: &Vector2<f64>, radius: f64) -> u32 {
        self.all.grid.count_within(x, radius, &self.all.positions)
    }
}

/// floor(log2 x) for a normal x >= 1, from its binary exponent.
#[inline]
fn floor_log2(x: f64) -> usize {
    ((x.to_bits() >> 52) & 0x7ff).saturating_sub(1023) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every pair r_ij < S max(h_i, h_j) by brute force, against the levels, with
    /// smoothing lengths spread over a factor 20 and a periodic box.
    #[test]
    fn the_level_is_the_binary_exponent() {
        for x in [1.0, 1.5, 2.0, 3.999, 4.0, 1e6] {
            assert_eq!(floor_log2(x), x.log2().floor() as usize, "{x}");
        }
    }

    #[test]
    fn pairs_match_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let n = 600;
        let positions: Vec<Vector2<f64>> = (0..n).map(|_| Vector2::new(rng.random(), rng.random())).collect();
        let h: Vec<f64> = (0..n).map(|_| 0.005 * 20f64.powf(rng.random::<f64>())).collect();
        let domain = Domain::periodic_box([0.0, 0.0], [1.0, 1.0]);
        let mut levels = NeighbourLevels::default();
        let searching: Vec<usize> = (0..n).step_by(7).collect();
        levels.build(&positions, &h, &searching, 2.0, &domain);
        assert!(levels.levels.len() >= 4);
        for i in (0..n).step_by(7) {
            let (mut found, mut r2) = (Vec::new(), Vec::new());
            levels.collect_within(&positions[i], 2.0 * h[i], &mut found, &mut r2);
            levels.for_each_reaching(&positions[i], 2.0 * h[i], |j| found.push(j as u32));
            found.sort_unstable();
            let expected: Vec<u32> = (0..n as u32)
                .filter(|&j| {
                    let j = j as usize;
                    domain.separation(&positions[i], &positions[j]).norm() < 2.0 * h[i].max(h[j])
                })
                .collect();
            assert_eq!(found, expected, "particle {i}");
            let within = (0..n).filter(|&j| domain.separation(&positions[i], &positions[j]).norm() < 0.05).count();
            assert_eq!(levels.count_within(&positions[i], 0.05), within as u32);
        }
    }
}
