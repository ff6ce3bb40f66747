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
//! needs it when a neighbour's kernel is wider).
//!
//! Periodic axes wrap cell indices; open axes cover the particles' bounding box and
//! clamp cell coordinates to it. Clamping is monotone, so a query still visits every
//! cell that can hold a particle within its radius, and a few far-flung particles
//! share the edge cells instead of stretching the grid. When the bounding box would
//! need more than [`MAX_CELLS_PER_PARTICLE`] cells per particle, the grid covers the
//! central 98 % of particles per axis instead, so memory stays O(N).
//!
//! All loops are gathers over particles in fixed chunks, concatenated in chunk
//! order: the lists are identical for any number of threads.

use crate::domain::Domain;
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
    #[inline]
    fn raw_cell(&self, x: f64) -> i64 {
        ((x - self.origin) / self.width).floor() as i64
    }

    /// The cell of a particle. Periodic positions lie in [min, max) (the domain
    /// wraps them), but (x - min) / width can still round up to `cells` for x one
    /// ulp below max: that particle belongs to the top cell, not to cell 0 on the
    /// far side, so both kinds of axis clamp.
    #[inline]
    fn cell(&self, x: f64) -> usize {
        self.raw_cell(x).clamp(0, self.cells as i64 - 1) as usize
    }

    /// The cells within [x - radius, x + radius], each at most once, as up to two
    /// contiguous index ranges `(first, end, shift)`: a periodic range may wrap
    /// around, and `shift` is the periodic image offset to add to the positions
    /// of the particles in it (0 on open axes). `None` marks a range that covers
    /// the whole axis, where the minimum image must be taken per pair.
    #[inline]
    fn ranges(&self, x: f64, radius: f64) -> [(usize, usize, Option<f64>); 2] {
        let lo = self.raw_cell(x - radius);
        let hi = self.raw_cell(x + radius);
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

    /// Distance from x to the cell interval [origin + c w, origin + (c + 1) w) shifted
    /// by `shift` (0 when x is inside).
    #[inline]
    fn gap(&self, x: f64, cell: usize, shift: f64) -> f64 {
        let lo = self.origin + cell as f64 * self.width + shift;
        (lo - x).max(x - (lo + self.width)).max(0.0)
    }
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
    /// Median of `h` (1 for no particles), using the grid's scratch buffer.
    fn median(&mut self, h: &[f64]) -> f64 {
        if h.is_empty() {
            return 1.0;
        }
        self.scratch.clear();
        self.scratch.extend_from_slice(h);
        let k = h.len() / 2;
        *self.scratch.select_nth_unstable_by(k, f64::total_cmp).1
    }

    /// Bins `positions` for kernel support `support` (in units of h) and returns
    /// the order that sorts them by cell: new index k is old index `order[k]`.
    /// The caller must reorder its positions by it before querying.
    pub fn build(&mut self, positions: &[Vector2<f64>], h: &[f64], support: f64, domain: &Domain) -> &[u32] {
        let n = positions.len();
        let median_h = self.median(h);
        let target = (support * median_h).max(f64::MIN_POSITIVE);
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
        let [ax, ay] = self.axes;
        let r2max = radius * radius;
        for (ylo, yhi, y_shift) in ay.ranges(x.y, radius) {
            for cy in ylo..yhi {
                // Only the part of the row within the circle: x half-width sqrt(R^2 - dy^2).
                // Edge rows of an open axis also hold the clamped outliers: no pruning.
                let edge_row = !ay.periodic && (cy == 0 || cy + 1 == ay.cells);
                let dy = match y_shift {
                    Some(shift) if !edge_row => ay.gap(x.y, cy, shift),
                    _ => 0.0,
                };
                if dy >= radius {
                    continue;
                }
                let half_width = (r2max - dy * dy).sqrt();
                let row = cy * ax.cells;
                for (xlo, xhi, x_shift) in ax.ranges(x.x, half_width) {
                    if xlo == xhi {
                        continue;
                    }
                    let start = self.cell_start[row + xlo] as usize;
                    let end = self.cell_start[row + xhi] as usize;
                    let candidates = positions[start..end].iter().enumerate();
                    match (x_shift, y_shift) {
                        (Some(sx), Some(sy)) => {
                            let image = Vector2::new(x.x - sx, x.y - sy);
                            for (j, pj) in candidates {
                                let d = image - pj;
                                let r2 = d.norm_squared();
                                if r2 < r2max {
                                    visit(start + j, d, r2);
                                }
                            }
                        }
                        _ => {
                            for (j, pj) in candidates {
                                let d = domain.separation(x, pj);
                                let r2 = d.norm_squared();
                                if r2 < r2max {
                                    visit(start + j, d, r2);
                                }
                            }
                        }
                    }
                }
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

/// Compressed neighbour lists (see the module documentation).
#[derive(Debug, Default)]
pub struct NeighbourLists {
    own_start: Vec<u32>,
    own: Vec<u32>,
    extra_start: Vec<u32>,
    extra: Vec<u32>,
    chunks: Vec<ChunkBuffer>,
    extra_pairs: Vec<(u32, u32)>,
    next_slot: Vec<u32>,
}

#[derive(Debug, Default)]
struct ChunkBuffer {
    indices: Vec<u32>,
    counts: Vec<u32>,
    pairs: Vec<(u32, u32)>,
}

impl NeighbourLists {
    /// Builds the lists for particles sorted by the last `grid.build`.
    pub fn build(&mut self, grid: &NeighbourGrid, positions: &[Vector2<f64>], h: &[f64], support: f64) {
        let n = positions.len();
        let nchunks = n.div_ceil(CHUNK);
        self.chunks.resize_with(nchunks, ChunkBuffer::default);

        // Own lists, and the pairs (j, i) with S h_j <= r_ij < S h_i: i's own list
        // holds j but j's does not hold i, so i goes into j's extra list.
        self.chunks.par_iter_mut().enumerate().for_each(|(c, buf)| {
            buf.indices.clear();
            buf.counts.clear();
            buf.pairs.clear();
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                let before = buf.indices.len();
                grid.for_each_within(&positions[i], support * h[i], positions, |j, _, r2| {
                    buf.indices.push(j as u32);
                    let reach_j = support * h[j];
                    if r2 >= reach_j * reach_j {
                        buf.pairs.push((j as u32, i as u32));
                    }
                });
                buf.counts.push((buf.indices.len() - before) as u32);
            }
        });
        self.own_start.clear();
        self.own_start.push(0);
        self.own.clear();
        for buf in &self.chunks {
            for &count in &buf.counts {
                let last = *self.own_start.last().unwrap();
                self.own_start.push(last + count);
            }
            self.own.extend_from_slice(&buf.indices);
        }

        self.extra_pairs.clear();
        for buf in &self.chunks {
            self.extra_pairs.extend_from_slice(&buf.pairs);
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
        &self.own[self.own_start[i] as usize..self.own_start[i + 1] as usize]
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
        self.own.len() + self.extra.len()
    }
}
