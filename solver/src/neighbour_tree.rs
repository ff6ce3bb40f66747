//! Neighbour search for a few active particles among many: a k-d tree whose
//! nodes hold the bounding box of their particles and the widest kernel
//! support S h_j among them (as the tree of GADGET-2 stores the largest
//! smoothing length of each node for its symmetric SPH search; Springel 2005,
//! MNRAS 364, 1105, section 4).
//!
//! A substep of individual time steps (`crate::integrate`) needs, for its active
//! particles only, every j with r_ij < S max(h_i, h_j): a single grid would have
//! to be searched out to the support of the widest kernel anywhere (in a galaxy,
//! a particle of the sparse outskirts), or be rebuilt whole with lists for all.
//! The tree answers both halves in one walk: a node is opened when the distance
//! from x_i to its box is below max(S h_i, the widest support in the node).
//! Nearby particles share the walk: it is made once for their bounding box,
//! and each then searches only the leaves it finds.
//!
//! [`NeighbourTree::build`] splits the particles at the median of the longer
//! side of their box, down to leaves of `LEAF`; [`NeighbourTree::refit`]
//! measures the boxes and supports again for new positions and smoothing
//! lengths, keeping the split. Boxes then grow as the particles drift, and the
//! results stay exact. The split and the walk (depth first, lower half first)
//! depend on the positions alone, not on the number of threads.

use crate::domain::Domain;
use nalgebra::Vector2;
use rayon::prelude::*;

/// Particles per leaf.
const LEAF: usize = 16;
/// Below this many particles a split is not worth a parallel task.
const PARALLEL_SPLIT: usize = 4096;

/// A node's bounding box and the widest support S h_j of its particles
/// (an empty box and -inf when it has none).
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: Vector2<f64>,
    hi: Vector2<f64>,
    reach: f64,
}

const EMPTY: Node = Node {
    lo: Vector2::new(f64::INFINITY, f64::INFINITY),
    hi: Vector2::new(f64::NEG_INFINITY, f64::NEG_INFINITY),
    reach: f64::NEG_INFINITY,
};

impl Node {
    fn union(&self, other: &Node) -> Node {
        Node { lo: self.lo.inf(&other.lo), hi: self.hi.sup(&other.hi), reach: self.reach.max(other.reach) }
    }
}

/// The tree in heap order: node 1 is the root, node k has children 2k and
/// 2k + 1, and leaf l is node `leaves + l`, holding the slots `LEAF l..LEAF (l + 1)`.
#[derive(Debug, Default)]
pub struct NeighbourTree {
    domain: Option<Domain>,
    /// Number of leaves, a power of two (those past the particles are empty).
    leaves: usize,
    /// Particle index of each slot.
    order: Vec<u32>,
    /// Leaf of each particle, by particle index.
    leaf_of: Vec<u32>,
    /// Positions and supports S h_j in slot order, as of the last refit.
    positions: Vec<Vector2<f64>>,
    supports: Vec<f64>,
    nodes: Vec<Node>,
}

impl NeighbourTree {
    /// Splits the particles at `positions` into a new tree and refits it for
    /// smoothing lengths `h` and kernel support `support` (in units of h).
    pub fn build(&mut self, positions: &[Vector2<f64>], h: &[f64], support: f64, domain: &Domain) {
        let n = positions.len();
        self.leaves = n.div_ceil(LEAF).next_power_of_two();
        self.order.clear();
        self.order.extend(0..n as u32);
        split(&mut self.order, positions, self.leaves);
        self.leaf_of.resize(n, 0);
        for (slot, &j) in self.order.iter().enumerate() {
            self.leaf_of[j as usize] = (slot / LEAF) as u32;
        }
        self.refit(positions, h, support, domain);
    }

    /// Measures every node's box and widest support again, for the particles
    /// at `positions` with smoothing lengths `h`, in the split of the last build.
    pub fn refit(&mut self, positions: &[Vector2<f64>], h: &[f64], support: f64, domain: &Domain) {
        let n = self.order.len();
        assert_eq!(n, positions.len(), "tree refitted for other particles than it was built for");
        self.domain = Some(*domain);
        self.positions.resize(n, Vector2::zeros());
        self.supports.resize(n, 0.0);
        let leaf: Vec<Node> = self
            .order
            .par_chunks(LEAF)
            .zip(self.positions.par_chunks_mut(LEAF))
            .zip(self.supports.par_chunks_mut(LEAF))
            .map(|((members, x), s)| {
                let mut node = EMPTY;
                for ((&j, x), s) in members.iter().zip(x).zip(s) {
                    *x = positions[j as usize];
                    *s = support * h[j as usize];
                    node = Node { lo: node.lo.inf(x), hi: node.hi.sup(x), reach: node.reach.max(*s) };
                }
                node
            })
            .collect();
        self.nodes.clear();
        self.nodes.resize(2 * self.leaves, EMPTY);
        self.nodes[self.leaves..self.leaves + leaf.len()].copy_from_slice(&leaf);
        for k in (1..self.leaves).rev() {
            self.nodes[k] = self.nodes[2 * k].union(&self.nodes[2 * k + 1]);
        }
    }

    /// The leaf that holds particle `i` (fixed by the last build).
    pub fn leaf_of(&self, i: usize) -> u32 {
        self.leaf_of[i]
    }

    /// Appends to `leaves`, in the walk's order, every leaf that the search of
    /// [`Self::collect_pairs`] can open for a particle in the box `lo..hi`
    /// with a radius up to `radius`: a node is opened when the gap between
    /// its box and this one is below max(`radius`, its widest support), so one
    /// walk serves a group of nearby particles (the shared walk of Barnes
    /// 1990, J. Comput. Phys. 87, 161).
    pub fn leaves_near(&self, lo: &Vector2<f64>, hi: &Vector2<f64>, radius: f64, leaves: &mut Vec<u32>) {
        let mut visit = |slots: std::ops::Range<usize>| leaves.push((slots.start / LEAF) as u32);
        if self.is_open() {
            self.walk::<false>(lo, hi, |node| radius.max(node.reach), &mut visit);
        } else {
            self.walk::<true>(lo, hi, |node| radius.max(node.reach), &mut visit);
        }
    }

    /// Appends to `own` every particle j with r_ij < `radius` and r_ij^2 to
    /// `own_r2`, and to `extra` every j with `radius` <= r_ij < S h_j (h_j of
    /// the last refit), each in the tree's order, searching the `leaves` that
    /// [`Self::leaves_near`] gave for a box holding x and a radius at least
    /// `radius`. Of those it searches the ones that a walk for x alone would
    /// open, so the lists are the same, in the same order, as from that walk.
    pub fn collect_pairs(
        &self,
        x: &Vector2<f64>,
        radius: f64,
        leaves: &[u32],
        own: &mut Vec<u32>,
        own_r2: &mut Vec<f64>,
        extra: &mut Vec<u32>,
    ) {
        if self.is_open() {
            self.collect_pairs_in::<false>(x, radius, leaves, own, own_r2, extra);
        } else {
            self.collect_pairs_in::<true>(x, radius, leaves, own, own_r2, extra);
        }
    }

    #[inline]
    fn collect_pairs_in<const PERIODIC: bool>(
        &self,
        x: &Vector2<f64>,
        radius: f64,
        leaves: &[u32],
        own: &mut Vec<u32>,
        own_r2: &mut Vec<f64>,
        extra: &mut Vec<u32>,
    ) {
        let r2_own = radius * radius;
        for &l in leaves {
            let node = &self.nodes[self.leaves + l as usize];
            let open = radius.max(node.reach);
            if self.gap_squared::<PERIODIC>(x, x, node) >= open * open {
                continue;
            }
            let slots = l as usize * LEAF..((l as usize + 1) * LEAF).min(self.order.len());
            // The separations of the whole leaf first, in a loop without
            // branches, then a bit per candidate for each list; the kept
            // ones are appended in slot order.
            let mut r2 = [f64::INFINITY; LEAF];
            let mut reach2 = [0.0; LEAF];
            for ((r2, reach2), (xj, &reach)) in r2
                .iter_mut()
                .zip(&mut reach2)
                .zip(self.positions[slots.clone()].iter().zip(&self.supports[slots.clone()]))
            {
                *r2 = self.separation::<PERIODIC>(x, xj).norm_squared();
                *reach2 = reach * reach;
            }
            let (mut own_bits, mut extra_bits) = (0u32, 0u32);
            for (k, (&r2, &reach2)) in r2.iter().zip(&reach2).enumerate() {
                own_bits |= u32::from(r2 < r2_own) << k;
                extra_bits |= u32::from((r2 >= r2_own) & (r2 < reach2)) << k;
            }
            let members = &self.order[slots];
            while own_bits != 0 {
                let k = own_bits.trailing_zeros() as usize;
                own.push(members[k]);
                own_r2.push(r2[k]);
                own_bits &= own_bits - 1;
            }
            while extra_bits != 0 {
                let k = extra_bits.trailing_zeros() as usize;
                extra.push(members[k]);
                extra_bits &= extra_bits - 1;
            }
        }
    }

    /// Number of particles with |x - x_j| < radius (positions of the last refit).
    pub fn count_within(&self, x: &Vector2<f64>, radius: f64) -> u32 {
        if self.is_open() {
            self.count_within_in::<false>(x, radius)
        } else {
            self.count_within_in::<true>(x, radius)
        }
    }

    fn count_within_in<const PERIODIC: bool>(&self, x: &Vector2<f64>, radius: f64) -> u32 {
        let r2max = radius * radius;
        let mut count = 0;
        self.walk::<PERIODIC>(
            x,
            x,
            |_| radius,
            |slots| {
                for xj in &self.positions[slots] {
                    count += u32::from(self.separation::<PERIODIC>(x, xj).norm_squared() < r2max);
                }
            },
        );
        count
    }

    /// Calls `visit(j, r_ij^2)` for every particle j with |x - x_j| < radius
    /// (positions of the last refit), in the order of the walk.
    pub fn for_each_within(&self, x: &Vector2<f64>, radius: f64, visit: impl FnMut(usize, f64)) {
        if self.is_open() {
            self.for_each_within_in::<false>(x, radius, visit);
        } else {
            self.for_each_within_in::<true>(x, radius, visit);
        }
    }

    fn for_each_within_in<const PERIODIC: bool>(
        &self,
        x: &Vector2<f64>,
        radius: f64,
        mut visit: impl FnMut(usize, f64),
    ) {
        let r2max = radius * radius;
        self.walk::<PERIODIC>(
            x,
            x,
            |_| radius,
            |slots| {
                for slot in slots {
                    let r2 = self.separation::<PERIODIC>(x, &self.positions[slot]).norm_squared();
                    if r2 < r2max {
                        visit(self.order[slot] as usize, r2);
                    }
                }
            },
        );
    }

    fn is_open(&self) -> bool {
        self.domain.as_ref().expect("tree searched before refit").periodic == [false, false]
    }

    /// Calls `leaf(slots)` for every leaf whose box, and every ancestor's,
    /// lies closer to the box `lo..hi` (a point when they are equal) than
    /// `opening(node)`, depth first, lower half first.
    #[inline]
    fn walk<const PERIODIC: bool>(
        &self,
        lo: &Vector2<f64>,
        hi: &Vector2<f64>,
        opening: impl Fn(&Node) -> f64,
        mut leaf: impl FnMut(std::ops::Range<usize>),
    ) {
        let opens = |k: usize| {
            let node = &self.nodes[k];
            let open = opening(node);
            self.gap_squared::<PERIODIC>(lo, hi, node) < open * open
        };
        if !opens(1) {
            return;
        }
        let mut stack = [0usize; 64];
        let mut depth = 0;
        let mut k = 1;
        loop {
            if k >= self.leaves {
                let l = k - self.leaves;
                leaf(l * LEAF..((l + 1) * LEAF).min(self.order.len()));
            } else {
                match (opens(2 * k), opens(2 * k + 1)) {
                    (true, true) => {
                        stack[depth] = 2 * k + 1;
                        depth += 1;
                        k *= 2;
                        continue;
                    }
                    (true, false) => {
                        k *= 2;
                        continue;
                    }
                    (false, true) => {
                        k = 2 * k + 1;
                        continue;
                    }
                    (false, false) => {}
                }
            }
            if depth == 0 {
                return;
            }
            depth -= 1;
            k = stack[depth];
        }
    }

    /// a - b, by the minimum image on periodic axes when `PERIODIC`.
    #[inline]
    fn separation<const PERIODIC: bool>(&self, a: &Vector2<f64>, b: &Vector2<f64>) -> Vector2<f64> {
        if PERIODIC {
            self.domain.as_ref().expect("tree searched before refit").separation(a, b)
        } else {
            a - b
        }
    }

    /// Square of a lower bound on the distance from any point of the box
    /// `lo..hi` to any point of the node's box (the minimum image on periodic
    /// axes); infinite when the node is empty.
    #[inline]
    fn gap_squared<const PERIODIC: bool>(&self, lo: &Vector2<f64>, hi: &Vector2<f64>, node: &Node) -> f64 {
        if node.lo.x > node.hi.x {
            return f64::INFINITY;
        }
        let domain = self.domain.as_ref().expect("tree searched before refit");
        let mut gap2 = 0.0;
        for axis in 0..2 {
            let gap = if PERIODIC && domain.periodic[axis] {
                // The minimum-image distance is 1-Lipschitz: at least the
                // distance between the box centres less the half-widths. Both
                // centres lie in the domain, so one period folds the distance.
                let period = domain.size(axis);
                let d = (0.5 * (lo[axis] + hi[axis]) - 0.5 * (node.lo[axis] + node.hi[axis])).abs();
                d.min(period - d) - 0.5 * (node.hi[axis] - node.lo[axis]) - 0.5 * (hi[axis] - lo[axis])
            } else {
                (node.lo[axis] - hi[axis]).max(lo[axis] - node.hi[axis])
            };
            let gap = gap.max(0.0);
            gap2 += gap * gap;
        }
        gap2
    }
}

/// Orders `members`, the particles of `leaves` consecutive leaves filled from
/// the first, so that each leaf's particles are the ones its node's splits
/// give it: the lower half of the leaves gets the particles below the median
/// of the longer side of the members' box (ties broken by index).
fn split(members: &mut [u32], positions: &[Vector2<f64>], leaves: usize) {
    if leaves == 1 || members.len() <= LEAF {
        return;
    }
    let half = leaves / 2;
    let at = half * LEAF;
    if at >= members.len() {
        return split(members, positions, half);
    }
    let (lo, hi) =
        members.iter().fold((Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY)), |(lo, hi), &j| {
            (lo.inf(&positions[j as usize]), hi.sup(&positions[j as usize]))
        });
    let axis = usize::from(hi.y - lo.y > hi.x - lo.x);
    members.select_nth_unstable_by(at, |&a, &b| {
        positions[a as usize][axis].total_cmp(&positions[b as usize][axis]).then(a.cmp(&b))
    });
    let (lower, upper) = members.split_at_mut(at);
    if lower.len() >= PARALLEL_SPLIT {
        rayon::join(|| split(lower, positions, half), || split(upper, positions, half));
    } else {
        split(lower, positions, half);
        split(upper, positions, half);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Every pair r_ij < S max(h_i, h_j) by brute force, against the tree, with
    /// smoothing lengths spread over a factor 20, in a periodic and an open
    /// box, before and after the particles move (the split of the first
    /// positions refitted to the second), each from the walk of a particle
    /// alone and from that of a group of two.
    #[test]
    fn pairs_match_brute_force() {
        for domain in [Domain::periodic_box([0.0, 0.0], [1.0, 1.0]), Domain::open_box([0.0, 0.0], [1.0, 1.0])] {
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let n = 600;
            let mut positions: Vec<Vector2<f64>> = (0..n).map(|_| Vector2::new(rng.random(), rng.random())).collect();
            let h: Vec<f64> = (0..n).map(|_| 0.005 * 20f64.powf(rng.random::<f64>())).collect();
            let mut tree = NeighbourTree::default();
            tree.build(&positions, &h, 2.0, &domain);
            for moved in [false, true] {
                if moved {
                    for x in &mut positions {
                        *x = Vector2::new(rng.random(), rng.random());
                    }
                    tree.refit(&positions, &h, 2.0, &domain);
                }
                for i in (0..n).step_by(7) {
                    let r = |j: usize| domain.separation(&positions[i], &positions[j]).norm();
                    let expected_own: Vec<usize> = (0..n).filter(|&j| r(j) < 2.0 * h[i]).collect();
                    let expected_extra: Vec<usize> =
                        (0..n).filter(|&j| r(j) >= 2.0 * h[i] && r(j) < 2.0 * h[j]).collect();
                    // The walk for i alone, and one for a group: i and the
                    // next particle, whose box may be wide and support larger.
                    let (x, y) = (positions[i], positions[(i + 1) % n]);
                    let groups = [(x, x, 2.0 * h[i]), (x.inf(&y), x.sup(&y), 2.0 * h[i].max(h[(i + 1) % n]))];
                    for (lo, hi, radius) in groups {
                        let mut leaves = Vec::new();
                        tree.leaves_near(&lo, &hi, radius, &mut leaves);
                        let (mut own, mut own_r2, mut extra) = (Vec::new(), Vec::new(), Vec::new());
                        tree.collect_pairs(&x, 2.0 * h[i], &leaves, &mut own, &mut own_r2, &mut extra);
                        let mut own: Vec<usize> = own.into_iter().map(|j| j as usize).collect();
                        let mut extra: Vec<usize> = extra.into_iter().map(|j| j as usize).collect();
                        own.sort_unstable();
                        extra.sort_unstable();
                        assert_eq!(own, expected_own, "own neighbours of {i}, moved {moved}, box {lo}..{hi}");
                        assert_eq!(extra, expected_extra, "reaching neighbours of {i}, moved {moved}, box {lo}..{hi}");
                    }
                    let within = (0..n).filter(|&j| r(j) < 0.05).count();
                    assert_eq!(tree.count_within(&positions[i], 0.05), within as u32);
                }
            }
        }
    }
}
