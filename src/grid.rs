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
    /// Scratch for the sort within cells: the points' x and indices in cell order, each cell
    /// in index order (the counting sort's output).
    fill_x: Vec<N>,
    fill_i: Vec<u32>,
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
            fill_x: Vec::new(),
            fill_i: Vec::new(),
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

    /// Sorts the points into cells (reusing the buffers): the cells of the points in parallel
    /// chunks, a stable counting sort of the points with their x (one serial pass), then the
    /// sort within each cell into `order`, cells in parallel.
    pub fn build(&mut self, xs: &[N], ys: &[N]) {
        self.clamped = self.find_cells(xs, ys);
        self.count_cells();
        self.fill(xs);
        let cells = self.cells();
        self.order.resize(xs.len(), 0);
        let filled = (&self.fill_x[..], &self.fill_i[..]);
        sort_cells(xs, filled, &mut self.order, &self.start, (0, cells));
    }

    /// Sets each point's cell in `cell_of`; returns whether a point lay off the grid.
    fn find_cells(&mut self, xs: &[N], ys: &[N]) -> bool {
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
        clamped.into_inner()
    }

    /// `start` from the cells of the points: each cell's count, then their running sum.
    fn count_cells(&mut self) {
        let cells = (self.nx * self.ny) as usize;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        for &c in &self.cell_of {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
    }

    /// Puts each point's x and index at the next free place of its cell in `fill_x` and
    /// `fill_i`, in index order (a stable counting sort). Reading x here, in index order,
    /// spares the sort a gather of x by index.
    fn fill(&mut self, xs: &[N]) {
        self.fill_x.resize(xs.len(), N::ZERO);
        self.fill_i.resize(xs.len(), 0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start[..self.cells()]);
        for (i, (&c, &x)) in self.cell_of.iter().zip(xs).enumerate() {
            let k = &mut self.cursor[c as usize];
            self.fill_x[*k as usize] = x;
            self.fill_i[*k as usize] = i as u32;
            *k += 1;
        }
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

    /// The row of cell `c`.
    #[inline]
    pub fn row_of(&self, c: usize) -> usize {
        c / self.nx.max(1) as usize
    }

    /// The positions of the rows below, of and above `row` (empty where there is none). A
    /// row's cells follow each other in x and each is sorted by x, so a whole row is sorted
    /// by x: the tiles of the neighbour sums cut each row to a window in x.
    pub fn row_block(&self, row: usize) -> [(usize, usize); 3] {
        let run = |y: i64| {
            if y < 0 || y >= self.ny {
                return (0, 0);
            }
            let at = |y: i64| self.start[(y * self.nx) as usize] as usize;
            (at(y), at(y + 1))
        };
        let r = row as i64;
        [run(r - 1), run(r), run(r + 1)]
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

/// Writes the indices of the points of cells c0..c1 to `order` sorted by x, ties by index
/// (`filled`, their x and indices as `fill` left them, and `order` span exactly their
/// positions; `xs` is every point's x by its index); halves of many points go to rayon's
/// two sides.
fn sort_cells<N: Real>(
    xs: &[N],
    filled: (&[N], &[u32]),
    order: &mut [u32],
    start: &[u32],
    (c0, c1): (usize, usize),
) {
    if c1 - c0 > 1 && order.len() > 8192 {
        let mid = (c0 + c1) / 2;
        let split = (start[mid] - start[c0]) as usize;
        let ((xlo, xhi), (ilo, ihi)) = (filled.0.split_at(split), filled.1.split_at(split));
        let (olo, ohi) = order.split_at_mut(split);
        rayon::join(
            || sort_cells(xs, (xlo, ilo), olo, start, (c0, mid)),
            || sort_cells(xs, (xhi, ihi), ohi, start, (mid, c1)),
        );
        return;
    }
    let base = start[c0] as usize;
    for c in c0..c1 {
        let (a, b) = (start[c] as usize - base, start[c + 1] as usize - base);
        let (cx, is, out) = (&filled.0[a..b], &filled.1[a..b], &mut order[a..b]);
        if cx.len() <= RANK_MAX {
            sort_by_rank(cx, is, out);
        } else {
            sort_big(xs, is, out);
        }
    }
}

/// Up to this many points a cell is sorted by rank; a larger cell (a crowded one, or cells
/// enlarged by `MAX_CELLS`) by the library's sort, since ranking costs the square.
const RANK_MAX: usize = 32;

/// Writes one cell's indices `is` (ascending, as the counting sort leaves them) to `out`
/// sorted by their x `xs`, ties by index. Each point goes to its rank, the number of points
/// before it: those earlier in `is` with x no greater, and those later with x less. For the
/// dozen points of a cell these comparisons, without branches (and vectorised), cost less
/// than a sort's, about every other of which a branch predictor misses on points in no
/// order. The order is total, so the result is deterministic and the same whichever thread
/// sorts which cells; x is never NaN (f64 saturates it to 0).
fn sort_by_rank<N: Real>(xs: &[N], is: &[u32], out: &mut [u32]) {
    for (k, (&x, &i)) in xs.iter().zip(is).enumerate() {
        let earlier = xs[..k].iter().filter(|&&y| y <= x).count();
        let later = xs[k + 1..].iter().filter(|&&y| y < x).count();
        out[earlier + later] = i;
    }
}

/// `sort_by_rank` for a large cell: the library's sort of the indices in place, each keyed
/// by its x read by index from `xs` (no scratch, so no allocation in the step; such cells
/// are rare, so the reads by index cost little).
fn sort_big<N: Real>(xs: &[N], is: &[u32], out: &mut [u32]) {
    out.copy_from_slice(is);
    out.sort_unstable_by(|&a, &b| {
        xs[a as usize]
            .partial_cmp(&xs[b as usize])
            .unwrap_or(std::cmp::Ordering::Equal)
            .then(a.cmp(&b))
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::I16F16;
    use crate::rng::Stream;

    /// Asserts that every run of cells of a row of `g` is sorted by x, ties by index.
    fn assert_rows_sorted(g: &Grid<I16F16>, xs: &[I16F16]) {
        let order = g.order();
        let mut seen = vec![false; xs.len()];
        order.iter().for_each(|&i| seen[i as usize] = true);
        assert!(seen.iter().all(|&s| s), "order is a permutation");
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
    }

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
        assert_rows_sorted(&g, &xs);
        xs[7] = N::from_int(-1);
        g.build(&xs, &ys);
        assert!(!g.all_on_grid());
    }

    /// Cells of a few points and cells of hundreds (past `RANK_MAX`: the library's sort) give
    /// the same order, with many ties in x.
    #[test]
    fn small_and_large_cells_are_sorted_alike() {
        type N = I16F16;
        let mut rng = Stream::new(5, 1);
        let four = N::from_int(4);
        // x on a lattice of 1/8: ties within every cell.
        let xs: Vec<N> = (0..3000)
            .map(|_| rng.range(N::ZERO, four).mul_ratio(8, 1).floor_i64())
            .map(|k| N::ratio(k, 8))
            .collect();
        let ys: Vec<N> = (0..3000).map(|_| rng.range(N::ZERO, four)).collect();
        for range in [N::ratio(1, 10), N::from_int(2)] {
            let mut g = Grid::<N>::new();
            g.configure(range, four, four);
            g.build(&xs, &ys);
            assert_rows_sorted(&g, &xs);
        }
    }
}
