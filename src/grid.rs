//! The neighbour grid: a counting sort of particles into square cells at least as large as
//! the longest interaction range, so every pair within range lies in adjacent cells.
//!
//! Queries visit the 3x3 block of cells around a point; the caller still tests the distance.
//! Within a cell the points are sorted by x (then index), so a run of cells of one row is
//! sorted by x too: the neighbour sums cut each run to the points within a cell's width in x.
//! Because the neighbour sums accumulate exactly (wide integers, see `num`), the order in
//! which the grid visits neighbours cannot change the result: it equals the brute-force sum
//! bit for bit (tested). Cell coordinates are clamped to the grid, which keeps adjacency
//! (clamping moves a coordinate by no more than it moves its neighbour's).

use crate::num::{sat, Real};
use rayon::prelude::*;

/// Points per parallel task.
const CHUNK: usize = 4096;

/// More cells than this and the cells are enlarged (still correct, just less selective).
const MAX_CELLS: i64 = 1 << 22;

#[derive(Clone, Debug, Default)]
pub struct Grid<N: Real> {
    inv_cell: Option<N>,
    /// The cells' side (configured).
    cell: N,
    /// Whether the last build clamped a point into an edge cell (a point off the grid).
    clamped: bool,
    nx: i64,
    ny: i64,
    /// start[c]..start[c+1] indexes `order` for cell c.
    start: Vec<u32>,
    order: Vec<u32>,
    cell_of: Vec<u32>,
    cursor: Vec<u32>,
    /// Scratch for the sort within cells: each point's x with its index.
    keyed: Vec<(N, u32)>,
}

impl<N: Real> Grid<N> {
    pub fn new() -> Self {
        Grid {
            inv_cell: None,
            cell: N::ZERO,
            clamped: false,
            nx: 0,
            ny: 0,
            start: Vec::new(),
            order: Vec::new(),
            cell_of: Vec::new(),
            cursor: Vec::new(),
            keyed: Vec::new(),
        }
    }

    /// Sizes the cells for interactions up to `range` over a width x height domain.
    pub fn configure(&mut self, range: N, width: N, height: N) {
        // A margin of 1/64 keeps rounding of x * (1/cell) from splitting a pair in range.
        let mut cell = range
            .add(range.mul_ratio(1, 64))
            .add(N::EPS.mul_ratio(8, 1));
        loop {
            let nx = width.div(cell).floor_i64() + 1;
            let ny = height.div(cell).floor_i64() + 1;
            if nx.saturating_mul(ny) <= MAX_CELLS {
                self.nx = nx.max(1);
                self.ny = ny.max(1);
                break;
            }
            cell = cell.mul(N::from_int(2));
        }
        self.inv_cell = Some(N::ONE.div(cell));
        self.cell = cell;
    }

    #[inline]
    fn coord(&self, v: N, n: i64) -> i64 {
        let inv = self.inv_cell.unwrap_or(N::ZERO);
        v.mul(inv).floor_i64().clamp(0, n - 1)
    }

    /// Sorts the points into cells (reusing the buffers). The cells of the points and the
    /// copies in and out of the sort run in parallel chunks; the counting sort itself is one
    /// pass.
    pub fn build(&mut self, xs: &[N], ys: &[N]) {
        let cells = (self.nx * self.ny) as usize;
        let inv = self.inv_cell.unwrap_or(N::ZERO);
        let (nx, ny) = (self.nx, self.ny);
        self.cell_of.resize(xs.len(), 0);
        let clamped = std::sync::atomic::AtomicBool::new(false);
        let chunks = self
            .cell_of
            .par_chunks_mut(CHUNK)
            .zip(xs.par_chunks(CHUNK).zip(ys.par_chunks(CHUNK)));
        sat::par_for_each(chunks, |(cs, (xs, ys))| {
            let mut off = false;
            for (c, (x, y)) in cs.iter_mut().zip(xs.iter().zip(ys)) {
                let (gx, gy) = (x.mul(inv).floor_i64(), y.mul(inv).floor_i64());
                off |= gx < 0 || gx >= nx || gy < 0 || gy >= ny;
                // As `coord` does, from the same single product (which counts its
                // saturation).
                *c = (gy.clamp(0, ny - 1) * nx + gx.clamp(0, nx - 1)) as u32;
            }
            // OR is order-free: the flag is the same at any thread count.
            clamped.fetch_or(off, std::sync::atomic::Ordering::Relaxed);
        });
        let clamped = clamped.into_inner();
        self.clamped = clamped;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        for &c in &self.cell_of {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        self.order.clear();
        self.order.resize(xs.len(), 0);
        // Fill with a running cursor per cell, in index order (a stable counting sort).
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start[..cells]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let k = &mut self.cursor[c as usize];
            self.order[*k as usize] = i as u32;
            *k += 1;
        }
        // Each cell by x, ties by index: a total order, so the result is deterministic (and
        // the same whichever thread sorts which cells).
        self.keyed.resize(xs.len(), (N::ZERO, 0));
        self.keyed
            .par_chunks_mut(CHUNK)
            .zip(self.order.par_chunks(CHUNK))
            .for_each(|(k, o)| {
                for (k, &i) in k.iter_mut().zip(o) {
                    *k = (xs[i as usize], i);
                }
            });
        sort_cells(&mut self.keyed, &self.start, 0, cells);
        self.order
            .par_chunks_mut(CHUNK)
            .zip(self.keyed.par_chunks(CHUNK))
            .for_each(|(o, k)| {
                for (o, &(_, i)) in o.iter_mut().zip(k) {
                    *o = i;
                }
            });
    }

    /// Whether every point of the last build lay on the grid (none clamped): then points of
    /// adjacent cells are less than two cells apart in x and in y.
    pub fn all_on_grid(&self) -> bool {
        !self.clamped
    }

    /// The cells' side: at least the interaction range (see `configure`).
    pub fn cell_size(&self) -> N {
        self.cell
    }

    /// The cell of the point at cell-order position `p`.
    #[inline]
    pub fn cell_at(&self, p: usize) -> usize {
        self.cell_of[self.order[p] as usize] as usize
    }

    /// The cell of cell-order position `p`, walking on from `c`, a cell at or before it:
    /// positions in cell order go through the cells in order, so a pass over consecutive
    /// positions reads `start` in sequence rather than each point's cell by its index
    /// (a cache miss per point, at 10^5 points).
    #[inline]
    pub fn cell_from(&self, mut c: usize, p: usize) -> usize {
        while self.start[c + 1] as usize <= p {
            c += 1;
        }
        c
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// The half of the 3x3 block around cell `c` that comes after it: the end of the run made
    /// of c and its right neighbour (so, from a position in c, the rest of c and the right
    /// cell), and the run of the (up to) three cells of the row above. Adjacency is symmetric
    /// and every pair of adjacent cells has exactly one as the other's right or upper
    /// neighbour, so walking these halves visits each pair of points of the 3x3 blocks once.
    #[inline]
    pub fn half_block(&self, c: usize) -> (usize, (usize, usize)) {
        let c = c as i64;
        let (cx, cy) = (c % self.nx, c / self.nx);
        let right = if cx + 1 < self.nx { c + 1 } else { c };
        let own_end = self.start[right as usize + 1] as usize;
        let above = if cy + 1 < self.ny {
            let row = (cy + 1) * self.nx;
            let c0 = (row + (cx - 1).max(0)) as usize;
            let c1 = (row + (cx + 1).min(self.nx - 1)) as usize;
            (self.start[c0] as usize, self.start[c1 + 1] as usize)
        } else {
            (0, 0)
        };
        (own_end, above)
    }

    /// A bound on the positions the half blocks of cells up to `c` reach (see `half_block`).
    #[inline]
    pub fn half_reach(&self, c: usize) -> usize {
        let end = (c + self.nx as usize + 2).min(self.cells());
        self.start[end] as usize
    }

    /// The points in cell order: `order()[k]` is the index of the k-th point.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// Calls `f(j)` for every point in the 3x3 cells around (px, py), the point's own index
    /// included if it is one of them.
    #[inline]
    pub fn for_each_near(&self, px: N, py: N, mut f: impl FnMut(usize)) {
        self.rows_near(px, py, |a, b| {
            self.order[a..b].iter().for_each(|&j| f(j as usize))
        });
    }

    /// The ranges of cell-order positions of the (up to) three rows of the 3x3 block around
    /// (px, py): the cells of one row are contiguous in `order`.
    #[inline]
    fn rows_near(&self, px: N, py: N, mut f: impl FnMut(usize, usize)) {
        let cx = self.coord(px, self.nx);
        let cy = self.coord(py, self.ny);
        for gy in (cy - 1).max(0)..=(cy + 1).min(self.ny - 1) {
            let row = gy * self.nx;
            let c0 = (row + (cx - 1).max(0)) as usize;
            let c1 = (row + (cx + 1).min(self.nx - 1)) as usize;
            f(self.start[c0] as usize, self.start[c1 + 1] as usize);
        }
    }
}

/// Sorts the points of cells c0..c1 (`keyed` holds exactly their positions, each with its
/// x) by x, ties by index; halves of many points go to rayon's two sides.
fn sort_cells<N: Real>(keyed: &mut [(N, u32)], start: &[u32], c0: usize, c1: usize) {
    if c1 - c0 > 1 && keyed.len() > 8192 {
        let mid = (c0 + c1) / 2;
        let (lo, hi) = keyed.split_at_mut((start[mid] - start[c0]) as usize);
        rayon::join(
            || sort_cells(lo, start, c0, mid),
            || sort_cells(hi, start, mid, c1),
        );
        return;
    }
    let base = start[c0] as usize;
    for c in c0..c1 {
        let run = &mut keyed[start[c] as usize - base..start[c + 1] as usize - base];
        if run.len() > 1 {
            run.sort_unstable_by(|a, b| {
                a.0.partial_cmp(&b.0)
                    .unwrap_or(std::cmp::Ordering::Equal)
                    .then(a.1.cmp(&b.1))
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::I16F16;
    use crate::rng::Stream;

    /// Every run of cells of a row is sorted by x (ties by index): what the neighbour sums'
    /// cut of the runs relies on. Points off the grid are clamped and flagged.
    #[test]
    fn rows_are_sorted_by_x() {
        type N = I16F16;
        let mut rng = Stream::new(3, 9);
        let four = N::from_int(4);
        let mut xs: Vec<N> = (0..3000).map(|_| rng.range(N::ZERO, four)).collect();
        let ys: Vec<N> = (0..3000).map(|_| rng.range(N::ZERO, four)).collect();
        // Some equal x, to exercise the tie-break.
        for i in (0..3000).step_by(50) {
            xs[i] = xs[0];
        }
        let mut g = Grid::<N>::new();
        g.configure(N::ratio(3, 10), four, four);
        g.build(&xs, &ys);
        assert!(g.all_on_grid());
        let order = g.order();
        for row in 0..g.ny as usize {
            let (a, b) = (
                g.start[row * g.nx as usize] as usize,
                g.start[(row + 1) * g.nx as usize] as usize,
            );
            for w in order[a..b].windows(2) {
                let (p, q) = (w[0] as usize, w[1] as usize);
                assert!(xs[p] < xs[q] || (xs[p] == xs[q] && p < q), "row {row}");
            }
        }
        xs[7] = N::from_int(-1);
        g.build(&xs, &ys);
        assert!(!g.all_on_grid());
    }
}
