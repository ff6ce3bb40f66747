//! Cell-grid neighbour search for variable smoothing lengths.
//!
//! The grid bins particles into square-ish cells of about the kernel support of the
//! median smoothing length (the median, not the mean, so that a galaxy's few
//! large-h particles in the sparse outskirts do not widen the cells of its dense
//! arms). [`NeighbourGrid::build`] returns the order that sorts
//! particles by cell (row-major), so that after the caller reorders the particle
//! store, every cell is a contiguous run of indices and the loops read memory in
//! order. [`NeighbourLists`] then holds, per particle, all j with
//! r_ij < S max(h_i, h_j) (S = kernel support in units of h, 2 for the cubic spline):
//! the *own* list r_ij < S h_i (self included; the density sum and the neighbour
//! count use it) and the *extra* list S h_i <= r_ij < S h_j (the symmetric force
//! needs it when a neighbour's kernel is wider). The own lists keep each entry's
//! r_ij^2, which the density sum reads instead of measuring the pair again.
//! The particles of a cell whose smoothing lengths are nearly equal share one
//! search of the grid, which gives each the list its own search would.
//!
//! Periodic axes wrap cell indices; open axes cover the particles' bounding box and
//! clamp cell coordinates to it. Clamping is monotone, so a query still visits every
//! cell that can hold a particle within its radius, and a few far-flung particles
//! share the edge cells instead of stretching the grid. When the bounding box would
//! need more than [`MAX_CELLS_PER_PARTICLE`] cells per particle, the grid covers the
//! central 98 % of particles per axis instead, so memory stays O(N).
//!
//! All loops are gathers over particles in fixed chunks, each chunk's lists
//! built whole and in particle order: the lists are identical for any number of
//! threads.

use crate::domain::Domain;
use crate::neighbour_tree::NeighbourTree;
use nalgebra::Vector2;
use rayon::prelude::*;

/// Upper bound on grid cells per particle on open axes.
pub const MAX_CELLS_PER_PARTICLE: usize = 4;
/// Particles per parallel work item.
const CHUNK: usize = 512;

/// Geometry of one grid axis.
#[derive(Debug, Clone, Copy, Default)]
struct Axis {
    origin: f64,
    width: f64,
    cells: usize,
    periodic: bool,
}

impl Axis {
    /// floor((x - origin) / width), from the truncation (the same integer as
    /// `f64::floor`, which without SSE4.1 is a library call).
    #[inline]
    fn raw_cell(&self, x: f64) -> i64 {
        let q = (x - self.origin) / self.width;
        let truncated = q as i64;
        truncated.saturating_sub(i64::from((truncated as f64) > q))
    }

    /// The cell of a particle. Periodic positions lie in [min, max) (the domain
    /// wraps them), but (x - min) / width can still round up to `cells` for x one
    /// ulp below max: that particle belongs to the top cell, not to cell 0 on the
    /// far side, so both kinds of axis clamp.
    #[inline]
    fn cell(&self, x: f64) -> usize {
        self.raw_cell(x).clamp(0, self.cells as i64 - 1) as usize
    }

    /// The cells within [lo - radius, hi + radius], each at most once, as up to two
    /// contiguous index ranges `(first, end, shift)`: a periodic range may wrap
    /// around, and `shift` is the periodic image offset to add to the positions
    /// of the particles in it (0 on open axes). `None` marks a range that covers
    /// the whole axis, where the minimum image must be taken per pair.
    #[inline]
    fn ranges(&self, lo: f64, hi: f64, radius: f64) -> [(usize, usize, Option<f64>); 2] {
        let lo = self.raw_cell(lo - radius);
        let hi = self.raw_cell(hi + radius);
        let n = self.cells as i64;
        const EMPTY: (usize, usize, Option<f64>) = (0, 0, Some(0.0));
        if self.periodic {
            if hi - lo + 1 >= n {
                return [(0, self.cells, None), EMPTY];
            }
            let period = self.width * self.cells as f64;
            let q = lo.div_euclid(n);
            let first_end = hi.min((q + 1) * n - 1);
            let first = ((lo - q * n) as usize, (first_end - q * n) as usize + 1, Some(q as f64 * period));
            if hi > first_end {
                [first, (0, (hi - (q + 1) * n) as usize + 1, Some((q + 1) as f64 * period))]
            } else {
                [first, EMPTY]
            }
        } else {
            let a = lo.clamp(0, n - 1) as usize;
            let b = hi.clamp(0, n - 1) as usize;
            [(a, b + 1, Some(0.0)), EMPTY]
        }
    }

    /// Distance from [lo, hi] to the cell interval [origin + c w, origin + (c + 1) w)
    /// shifted by `shift` (0 when they overlap).
    #[inline]
    fn gap(&self, lo: f64, hi: f64, cell: usize, shift: f64) -> f64 {
        let start = self.origin + cell as f64 * self.width + shift;
        (start - hi).max(lo - (start + self.width)).max(0.0)
    }
}

/// Median of `values` (1 for none), sorted in the buffer `scratch`.
fn median(values: impl Iterator<Item = f64>, scratch: &mut Vec<f64>) -> f64 {
    scratch.clear();
    scratch.extend(values);
    if scratch.is_empty() {
        return 1.0;
    }
    let k = scratch.len() / 2;
    *scratch.select_nth_unstable_by(k, f64::total_cmp).1
}

/// Particles binned into cells; rebuilt every step, reusing its buffers.
#[derive(Debug, Default)]
pub struct NeighbourGrid {
    axes: [Axis; 2],
    domain: Option<Domain>,
    /// Cell of each particle, in the order given to `build`.
    cell_of: Vec<u32>,
    /// Permutation that sorts particles by cell.
    order: Vec<u32>,
    /// `cell_start[c]..cell_start[c + 1]` are the (sorted) particles in cell c.
    cell_start: Vec<u32>,
    next_slot: Vec<u32>,
    scratch: Vec<f64>,
}

impl NeighbourGrid {
    /// Bins `positions` for kernel support `support` (in units of h) and returns
    /// the order that sorts them by cell: new index k is old index `order[k]`.
    /// The caller must reorder its positions by it before querying.
    pub fn build(&mut self, positions: &[Vector2<f64>], h: &[f64], support: f64, domain: &Domain) -> &[u32] {
        let median_h = median(h.iter().copied(), &mut self.scratch);
        self.build_for_reach(positions, support * median_h, domain)
    }

    /// As [`Self::build`], with cells sized for searches out to about `reach`.
    fn build_for_reach(&mut self, positions: &[Vector2<f64>], reach: f64, domain: &Domain) -> &[u32] {
        let n = positions.len();
        let target = reach.max(f64::MIN_POSITIVE);
        self.axes = self.choose_axes(positions, target, domain);
        self.domain = Some(*domain);

        let [ax, ay] = self.axes;
        self.cell_of.clear();
        self.cell_of.extend(positions.iter().map(|p| (ay.cell(p.y) * ax.cells + ax.cell(p.x)) as u32));
        let ncells = ax.cells * ay.cells;

        // Counting sort by cell: stable, so ties keep their previous order.
        self.cell_start.clear();
        self.cell_start.resize(ncells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.order.clear();
        self.order.resize(n, 0);
        self.next_slot.clear();
        self.next_slot.extend_from_slice(&self.cell_start[..ncells]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.next_slot[c as usize];
            self.order[*slot as usize] = i as u32;
            *slot += 1;
        }
        &self.order
    }

    fn choose_axes(&mut self, positions: &[Vector2<f64>], target: f64, domain: &Domain) -> [Axis; 2] {
        let n = positions.len().max(1);
        let bounds = |axis: usize, scratch: &mut Vec<f64>, trim: bool| -> (f64, f64) {
            if positions.is_empty() {
                return (domain.min[axis], domain.max[axis]);
            }
            if !trim {
                return positions
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[axis]), hi.max(p[axis])));
            }
            scratch.clear();
            scratch.extend(positions.iter().map(|p| p[axis]));
            let k_lo = scratch.len() / 100;
            let k_hi = scratch.len() - 1 - k_lo;
            let lo = *scratch.select_nth_unstable_by(k_lo, f64::total_cmp).1;
            let hi = *scratch.select_nth_unstable_by(k_hi, f64::total_cmp).1;
            (lo, hi)
        };
        let mut scratch = std::mem::take(&mut self.scratch);
        let make = |trim: bool, scratch: &mut Vec<f64>| -> [Axis; 2] {
            let mut axes = [Axis::default(); 2];
            for (axis, a) in axes.iter_mut().enumerate() {
                if domain.periodic[axis] {
                    let l = domain.size(axis);
                    let cells = ((l / target).floor() as usize).clamp(1, 1 << 20);
                    *a = Axis { origin: domain.min[axis], width: l / cells as f64, cells, periodic: true };
                } else {
                    let (lo, hi) = bounds(axis, scratch, trim);
                    let extent = (hi - lo).max(target);
                    let cells = ((extent / target).ceil() as usize).clamp(1, 1 << 20);
                    *a = Axis { origin: lo, width: extent / cells as f64, cells, periodic: false };
                }
            }
            axes
        };
        let cap = MAX_CELLS_PER_PARTICLE * n + 64;
        let mut axes = make(false, &mut scratch);
        if axes[0].cells * axes[1].cells > cap {
            axes = make(true, &mut scratch);
            // Still too many (an extremely elongated set): widen the cells.
            while axes[0].cells * axes[1].cells > cap {
                for a in axes.iter_mut() {
                    if a.cells > 1 && !a.periodic {
                        a.cells = a.cells.div_ceil(2);
                        a.width *= 2.0;
                    } else if a.cells > 1 {
                        let l = a.width * a.cells as f64;
                        a.cells = a.cells.div_ceil(2);
                        a.width = l / a.cells as f64;
                    }
                }
            }
        }
        self.scratch = scratch;
        axes
    }

    /// Calls `run(start, end, shift)` for every run `start..end` of sorted
    /// particles that can lie within `radius` of a point of the box [lo, hi]:
    /// the cells of each row that the box's reach touches. `shift` is the run's
    /// periodic image offset, so that [`image`]`(x, shift) - x_j` is the
    /// separation of a point x of the box; `None` when the run spans a whole
    /// periodic axis and the minimum image must be taken per pair.
    #[inline]
    fn for_each_candidate_run(
        &self,
        lo: &Vector2<f64>,
        hi: &Vector2<f64>,
        radius: f64,
        mut run: impl FnMut(usize, usize, Option<Vector2<f64>>),
    ) {
        let [ax, ay] = self.axes;
        let r2max = radius * radius;
        for (ylo, yhi, y_shift) in ay.ranges(lo.y, hi.y, radius) {
            for cy in ylo..yhi {
                // Only the part of the row within reach: x half-width sqrt(R^2 - dy^2).
                // Edge rows of an open axis also hold the clamped outliers: no pruning.
                let edge_row = !ay.periodic && (cy == 0 || cy + 1 == ay.cells);
                let dy = match y_shift {
                    Some(shift) if !edge_row => ay.gap(lo.y, hi.y, cy, shift),
                    _ => 0.0,
                };
                if dy >= radius {
                    continue;
                }
                let half_width = (r2max - dy * dy).sqrt();
                let row = cy * ax.cells;
                for (xlo, xhi, x_shift) in ax.ranges(lo.x, hi.x, half_width) {
                    if xlo == xhi {
                        continue;
                    }
                    let start = self.cell_start[row + xlo] as usize;
                    let end = self.cell_start[row + xhi] as usize;
                    let shift = match (x_shift, y_shift) {
                        (Some(sx), Some(sy)) => Some(Vector2::new(sx, sy)),
                        _ => None,
                    };
                    run(start, end, shift);
                }
            }
        }
    }

    /// Calls `visit(j, r_ij_vector, r_ij^2)` for every particle j with
    /// |x - x_j| < radius (minimum image on periodic axes). `positions` must be in
    /// the sorted order of the last `build`.
    #[inline]
    pub fn for_each_within(
        &self,
        x: &Vector2<f64>,
        radius: f64,
        positions: &[Vector2<f64>],
        mut visit: impl FnMut(usize, Vector2<f64>, f64),
    ) {
        let domain = self.domain.as_ref().expect("grid queried before build");
        let r2max = radius * radius;
        self.for_each_candidate_run(x, x, radius, |start, end, shift| {
            for (j, pj) in positions[start..end].iter().enumerate() {
                let d = match shift {
                    Some(shift) => image(x, &shift) - pj,
                    None => domain.separation(x, pj),
                };
                let r2 = d.norm_squared();
                if r2 < r2max {
                    visit(start + j, d, r2);
                }
            }
        });
    }

    /// Appends to `indices` every particle j with |x - x_j| < radius, and its
    /// r_ij^2 to `r2`, in the order of [`Self::for_each_within`].
    #[inline]
    pub fn collect_within(
        &self,
        x: &Vector2<f64>,
        radius: f64,
        positions: &[Vector2<f64>],
        indices: &mut Vec<u32>,
        r2: &mut Vec<f64>,
    ) {
        let domain = self.domain.as_ref().expect("grid queried before build");
        let r2max = radius * radius;
        self.for_each_candidate_run(x, x, radius, |start, end, shift| match shift {
            Some(shift) => {
                let image = image(x, &shift);
                append_inside(positions, start..end, r2max, |pj| image - pj, indices, r2)
            }
            None => append_inside(positions, start..end, r2max, |pj| domain.separation(x, pj), indices, r2),
        });
    }

    /// The own lists of the sorted particles `particles`, appended to
    /// `indices` and `r2` with the end of each list pushed to `ends`: the same
    /// lists as [`Self::collect_within`] with radius `support h_i` gives each.
    /// The particles of a cell share one search for the cell's extent and
    /// widest radius, and each then tests only its candidates. A cell whose
    /// radii spread wider than [`SHARED_SEARCH_SPREAD`], or whose search would
    /// span a whole periodic axis, lists its particles one by one.
    #[allow(clippy::too_many_arguments)]
    pub fn collect_cell_lists(
        &self,
        particles: std::ops::Range<usize>,
        positions: &[Vector2<f64>],
        h: &[f64],
        support: f64,
        indices: &mut Vec<u32>,
        r2: &mut Vec<f64>,
        ends: &mut Vec<u32>,
    ) {
        let [ax, ay] = self.axes;
        let mut runs = Vec::new();
        let mut first = particles.start;
        while first < particles.end {
            let p = &positions[first];
            let cell = ay.cell(p.y) * ax.cells + ax.cell(p.x);
            let group = first..(self.cell_start[cell + 1] as usize).min(particles.end);
            first = group.end;
            let (mut lo, mut hi) = (positions[group.start], positions[group.start]);
            let (mut widest, mut narrowest) = (0.0f64, f64::INFINITY);
            for i in group.clone() {
                lo = lo.inf(&positions[i]);
                hi = hi.sup(&positions[i]);
                widest = widest.max(h[i]);
                narrowest = narrowest.min(h[i]);
            }
            runs.clear();
            if widest <= SHARED_SEARCH_SPREAD * narrowest {
                self.for_each_candidate_run(&lo, &hi, support * widest, |start, end, shift| {
                    runs.push((start, end, shift))
                });
            }
            if runs.is_empty() || runs.iter().any(|&(_, _, shift)| shift.is_none()) {
                for i in group {
                    self.collect_within(&positions[i], support * h[i], positions, indices, r2);
                    ends.push(indices.len() as u32);
                }
                continue;
            }
            for i in group {
                let (x, reach) = (&positions[i], support * h[i]);
                for &(start, end, shift) in &runs {
                    let image = image(x, &shift.expect("checked above"));
                    append_inside(positions, start..end, reach * reach, |pj| image - pj, indices, r2);
                }
                ends.push(indices.len() as u32);
            }
        }
    }

    /// Number of particles with |x - x_j| < radius.
    pub fn count_within(&self, x: &Vector2<f64>, radius: f64, positions: &[Vector2<f64>]) -> u32 {
        let mut n = 0;
        self.for_each_within(x, radius, positions, |_, _, _| n += 1);
        n
    }
}

/// The widest smoothing length of a grid cell, over its narrowest, up to which
/// the cell's particles share one search ([`NeighbourGrid::collect_cell_lists`]):
/// a wider spread would give the narrow ones too many candidates to test.
const SHARED_SEARCH_SPREAD: f64 = 1.25;

/// x moved by a run's periodic image offset, component by component as the
/// separations `image - x_j` of every query take it.
#[inline]
fn image(x: &Vector2<f64>, shift: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(x.x - shift.x, x.y - shift.y)
}

/// Appends the candidates `run` of `positions` with r_ij^2 < `r2max` to
/// `indices` and their r_ij^2 to `r2`. Every candidate is written and the write
/// position advances only for those inside, so the loop has no data-dependent
/// branch.
#[inline]
fn append_inside(
    positions: &[Vector2<f64>],
    run: std::ops::Range<usize>,
    r2max: f64,
    separation: impl Fn(&Vector2<f64>) -> Vector2<f64>,
    indices: &mut Vec<u32>,
    r2: &mut Vec<f64>,
) {
    let (base, base_r2) = (indices.len(), r2.len());
    let start = run.start;
    indices.resize(base + run.len(), 0);
    r2.resize(base_r2 + run.len(), 0.0);
    let (slots, slot_r2) = (&mut indices[base..], &mut r2[base_r2..]);
    let mut kept = 0;
    for (j, pj) in positions[run].iter().enumerate() {
        let dist2 = separation(pj).norm_squared();
        slots[kept] = (start + j) as u32;
        slot_r2[kept] = dist2;
        kept += usize::from(dist2 < r2max);
    }
    indices.truncate(base + kept);
    r2.truncate(base_r2 + kept);
}

/// The leaves of the tree near each of a few particles, from one walk per
/// group of them that shares a leaf: the walk for the group's bounding box
/// and widest support S h_i.
struct LeavesNear {
    /// `leaves[ranges[g].clone()]` are the leaves near group g.
    leaves: Vec<u32>,
    ranges: Vec<std::ops::Range<usize>>,
    /// Group of each particle, in the order given.
    group: Vec<u32>,
}

impl LeavesNear {
    fn of_groups(members: &[usize], tree: &NeighbourTree, positions: &[Vector2<f64>], h: &[f64], support: f64) -> Self {
        let mut by_leaf: Vec<(u32, u32)> =
            members.iter().enumerate().map(|(k, &i)| (tree.leaf_of(i), k as u32)).collect();
        by_leaf.sort_unstable();
        let mut near = LeavesNear { leaves: Vec::new(), ranges: Vec::new(), group: vec![0; members.len()] };
        for group in by_leaf.chunk_by(|a, b| a.0 == b.0) {
            let (mut lo, mut hi) = (Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY));
            let mut radius: f64 = 0.0;
            for &(_, k) in group {
                let i = members[k as usize];
                lo = lo.inf(&positions[i]);
                hi = hi.sup(&positions[i]);
                radius = radius.max(support * h[i]);
                near.group[k as usize] = near.ranges.len() as u32;
            }
            let first = near.leaves.len();
            tree.leaves_near(&lo, &hi, radius, &mut near.leaves);
            near.ranges.push(first..near.leaves.len());
        }
        near
    }

    /// The leaves near the k-th particle.
    fn of(&self, k: usize) -> &[u32] {
        &self.leaves[self.ranges[self.group[k] as usize].clone()]
    }
}

/// Compressed neighbour lists (see the module documentation).
#[derive(Debug, Default)]
pub struct NeighbourLists {
    /// The own lists of particles `c * CHUNK..(c + 1) * CHUNK`, in chunk c, so
    /// that they are built in parallel and never copied together.
    chunks: Vec<ChunkLists>,
    extra_start: Vec<u32>,
    extra: Vec<u32>,
    extra_pairs: Vec<(u32, u32)>,
    next_slot: Vec<u32>,
}

#[derive(Debug, Default)]
struct ChunkLists {
    /// `own[start[k]..start[k + 1]]` is the own list of the chunk's k-th particle.
    start: Vec<u32>,
    own: Vec<u32>,
    /// r_ij^2 of each entry of `own`.
    r2: Vec<f64>,
    /// Pairs (list, entry) for the extra lists: `entry` goes into `list`'s.
    pairs: Vec<(u32, u32)>,
}

impl ChunkLists {
    /// Lists particles `first..end`, re-querying those in `relist` (sorted) and
    /// copying the others' lists from `old`, or querying all when `old` is None.
    #[allow(clippy::too_many_arguments)]
    fn fill(
        &mut self,
        old: Option<&ChunkLists>,
        relist: &[usize],
        particles: std::ops::Range<usize>,
        grid: &NeighbourGrid,
        positions: &[Vector2<f64>],
        h: &[f64],
        support: f64,
    ) {
        self.start.clear();
        self.start.push(0);
        self.own.clear();
        self.r2.clear();
        let Some(old) = old else {
            grid.collect_cell_lists(particles, positions, h, support, &mut self.own, &mut self.r2, &mut self.start);
            return;
        };
        let mut relist = relist.iter().peekable();
        let first = particles.start;
        for i in particles {
            if relist.next_if_eq(&&i).is_some() {
                grid.collect_within(&positions[i], support * h[i], positions, &mut self.own, &mut self.r2);
            } else {
                let k = i - first;
                let entries = old.start[k] as usize..old.start[k + 1] as usize;
                self.own.extend_from_slice(&old.own[entries.clone()]);
                self.r2.extend_from_slice(&old.r2[entries]);
            }
            self.start.push(self.own.len() as u32);
        }
    }
}

impl NeighbourLists {
    /// Builds the lists for particles sorted by the last `grid.build`.
    pub fn build(&mut self, grid: &NeighbourGrid, positions: &[Vector2<f64>], h: &[f64], support: f64) {
        self.build_own(grid, positions, h, support);
        self.build_extra(h, support);
    }

    /// The own lists alone; [`Self::build_extra`] must follow before
    /// [`Self::extra`] or [`Self::all`] are used.
    pub fn build_own(&mut self, grid: &NeighbourGrid, positions: &[Vector2<f64>], h: &[f64], support: f64) {
        let n = positions.len();
        let nchunks = n.div_ceil(CHUNK);
        self.chunks.resize_with(nchunks, ChunkLists::default);
        self.chunks.truncate(nchunks);
        self.chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
            chunk.fill(None, &[], c * CHUNK..((c + 1) * CHUNK).min(n), grid, positions, h, support);
        });
    }

    /// Lists particles `changed` (sorted, distinct) again after their smoothing
    /// lengths changed, keeping every other own list: the same lists as
    /// [`Self::build_own`] with the new `h`, at the cost of the changed ones.
    pub fn relist_own(
        &mut self,
        changed: &[usize],
        grid: &NeighbourGrid,
        positions: &[Vector2<f64>],
        h: &[f64],
        support: f64,
    ) {
        let n = positions.len();
        self.chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
            let first = changed.partition_point(|&i| i < c * CHUNK);
            let end = changed.partition_point(|&i| i < (c + 1) * CHUNK);
            if first == end {
                return;
            }
            let mut old = std::mem::take(chunk);
            chunk.pairs = std::mem::take(&mut old.pairs);
            chunk.fill(
                Some(&old),
                &changed[first..end],
                c * CHUNK..((c + 1) * CHUNK).min(n),
                grid,
                positions,
                h,
                support,
            );
        });
    }

    /// The extra lists from the own lists: i goes into j's extra list for every
    /// j in i's own list with S h_j <= r_ij (i's list holds j, j's does not hold i).
    pub fn build_extra(&mut self, h: &[f64], support: f64) {
        let n = h.len();
        self.chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
            chunk.pairs.clear();
            for (k, entries) in chunk.start.windows(2).enumerate() {
                let i = (c * CHUNK + k) as u32;
                let entries = entries[0] as usize..entries[1] as usize;
                for (&j, &r2) in chunk.own[entries.clone()].iter().zip(&chunk.r2[entries]) {
                    let reach_j = support * h[j as usize];
                    if r2 >= reach_j * reach_j {
                        chunk.pairs.push((j, i));
                    }
                }
            }
        });

        self.assemble_extra(n);
    }

    /// Lists the `active` particles (sorted, distinct) alone, searching `tree`:
    /// own(i) holds the same particles as [`Self::build`] would give (in the
    /// tree's order), extra(i) the same in the same order; every other
    /// particle's lists are empty. `positions` and `h` must be those of the
    /// tree's last refit. The active particles of a chunk that share a leaf
    /// of the tree share one walk ([`NeighbourTree::leaves_near`]).
    pub fn build_active(
        &mut self,
        active: &[usize],
        tree: &NeighbourTree,
        positions: &[Vector2<f64>],
        h: &[f64],
        support: f64,
    ) {
        let n = positions.len();
        let nchunks = n.div_ceil(CHUNK);
        self.chunks.resize_with(nchunks, ChunkLists::default);
        self.chunks.truncate(nchunks);
        self.chunks.par_iter_mut().enumerate().for_each(|(c, chunk)| {
            let particles = c * CHUNK..((c + 1) * CHUNK).min(n);
            let first = active.partition_point(|&i| i < particles.start);
            let end = active.partition_point(|&i| i < particles.end);
            let members = &active[first..end];
            let near = LeavesNear::of_groups(members, tree, positions, h, support);
            let mut listed = members.iter().enumerate().peekable();
            let mut reaching = Vec::new();
            let ChunkLists { start, own, r2, pairs } = chunk;
            start.clear();
            start.push(0);
            own.clear();
            r2.clear();
            pairs.clear();
            for i in particles {
                if let Some((k, _)) = listed.next_if(|&(_, &j)| j == i) {
                    reaching.clear();
                    tree.collect_pairs(&positions[i], support * h[i], near.of(k), own, r2, &mut reaching);
                    reaching.sort_unstable();
                    pairs.extend(reaching.iter().map(|&j| (i as u32, j)));
                }
                start.push(own.len() as u32);
            }
        });
        self.assemble_extra_by_chunk(n);
    }

    /// The extra lists from the chunks' pairs (list, entry) when each chunk's
    /// pairs are the lists of its own particles, in order (as
    /// [`Self::build_active`] leaves them): each chunk copies its part in
    /// parallel, where [`Self::assemble_extra`] sorts all pairs by list.
    fn assemble_extra_by_chunk(&mut self, n: usize) {
        let mut offsets = Vec::with_capacity(self.chunks.len());
        let mut total = 0;
        for chunk in &self.chunks {
            offsets.push(total);
            total += chunk.pairs.len();
        }
        self.extra.clear();
        self.extra.resize(total, 0);
        self.extra_start.clear();
        self.extra_start.resize(n + 1, 0);
        self.extra_start[n] = total as u32;
        let mut parts = Vec::with_capacity(self.chunks.len());
        let mut rest = &mut self.extra[..];
        for chunk in &self.chunks {
            let (part, tail) = rest.split_at_mut(chunk.pairs.len());
            parts.push(part);
            rest = tail;
        }
        self.chunks
            .par_iter()
            .zip(parts)
            .zip(self.extra_start[..n].par_chunks_mut(CHUNK))
            .zip(offsets)
            .enumerate()
            .for_each(|(c, (((chunk, part), starts), offset))| {
                let mut pairs = chunk.pairs.iter().zip(part.iter_mut()).peekable();
                let mut entry = offset;
                for (k, start) in starts.iter_mut().enumerate() {
                    let i = (c * CHUNK + k) as u32;
                    *start = entry as u32;
                    while let Some(((_, j), slot)) = pairs.next_if(|((list, _), _)| *list == i) {
                        *slot = *j;
                        entry += 1;
                    }
                }
            });
    }

    /// The extra lists from the chunks' pairs (list, entry), in chunk order.
    fn assemble_extra(&mut self, n: usize) {
        self.extra_pairs.clear();
        for chunk in &self.chunks {
            self.extra_pairs.extend_from_slice(&chunk.pairs);
        }
        self.extra_start.clear();
        self.extra_start.resize(n + 1, 0);
        for &(i, _) in &self.extra_pairs {
            self.extra_start[i as usize + 1] += 1;
        }
        for i in 0..n {
            self.extra_start[i + 1] += self.extra_start[i];
        }
        self.extra.clear();
        self.extra.resize(self.extra_pairs.len(), 0);
        self.next_slot.clear();
        self.next_slot.extend_from_slice(&self.extra_start[..n]);
        for &(i, j) in &self.extra_pairs {
            let slot = &mut self.next_slot[i as usize];
            self.extra[*slot as usize] = j;
            *slot += 1;
        }
    }

    /// Particles j with r_ij < S h_i, self included, in grid order.
    #[inline]
    pub fn own(&self, i: usize) -> &[u32] {
        let chunk = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        &chunk.own[chunk.start[k] as usize..chunk.start[k + 1] as usize]
    }

    /// The own list of i with r_ij^2 of each entry, as the grid measured it.
    #[inline]
    pub fn own_with_r2(&self, i: usize) -> (&[u32], &[f64]) {
        let chunk = &self.chunks[i / CHUNK];
        let k = i % CHUNK;
        let entries = chunk.start[k] as usize..chunk.start[k + 1] as usize;
        (&chunk.own[entries.clone()], &chunk.r2[entries])
    }

    /// Particles j with S h_i <= r_ij < S h_j, in increasing index order.
    #[inline]
    pub fn extra(&self, i: usize) -> &[u32] {
        &self.extra[self.extra_start[i] as usize..self.extra_start[i + 1] as usize]
    }

    /// All neighbours j with r_ij < S max(h_i, h_j), self included.
    #[inline]
    pub fn all(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        self.own(i).iter().chain(self.extra(i)).map(|&j| j as usize)
    }

    /// Total number of stored (i, j) entries.
    pub fn total_pairs(&self) -> usize {
        self.chunks.iter().map(|chunk| chunk.own.len()).sum::<usize>() + self.extra.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn raw_cell_is_the_floor() {
        let axis = Axis { origin: -1.5, width: 0.25, cells: 12, periodic: false };
        for x in [-1e30, -3.0, -1.5 - 1e-17, -1.5, -1.25, -0.1, 0.0, 0.3, 1.5, 7.0, 1e30, f64::NAN] {
            assert_eq!(axis.raw_cell(x), ((x + 1.5) / 0.25).floor() as i64, "{x}");
        }
    }
}
