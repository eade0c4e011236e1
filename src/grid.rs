//! The neighbour grid: a counting sort of particles into square cells at least as large as
//! the longest interaction range, so every pair within range lies in adjacent cells.
//!
//! Queries visit the 3x3 block of cells around a point; the caller still tests the distance.
//! Because the neighbour sums accumulate exactly (wide integers, see `num`), the order in
//! which the grid visits neighbours cannot change the result: it equals the brute-force sum
//! bit for bit (tested). Cell coordinates are clamped to the grid, which keeps adjacency
//! (clamping moves a coordinate by no more than it moves its neighbour's).

use crate::num::Real;

/// More cells than this and the cells are enlarged (still correct, just less selective).
const MAX_CELLS: i64 = 1 << 22;

#[derive(Clone, Debug, Default)]
pub struct Grid<N: Real> {
    inv_cell: Option<N>,
    nx: i64,
    ny: i64,
    /// start[c]..start[c+1] indexes `order` for cell c.
    start: Vec<u32>,
    order: Vec<u32>,
    cell_of: Vec<u32>,
    cursor: Vec<u32>,
}

impl<N: Real> Grid<N> {
    pub fn new() -> Self {
        Grid {
            inv_cell: None,
            nx: 0,
            ny: 0,
            start: Vec::new(),
            order: Vec::new(),
            cell_of: Vec::new(),
            cursor: Vec::new(),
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
    }

    #[inline]
    fn coord(&self, v: N, n: i64) -> i64 {
        let inv = self.inv_cell.unwrap_or(N::ZERO);
        v.mul(inv).floor_i64().clamp(0, n - 1)
    }

    /// Sorts the points into cells (reusing the buffers).
    pub fn build(&mut self, xs: &[N], ys: &[N]) {
        let cells = (self.nx * self.ny) as usize;
        self.start.clear();
        self.start.resize(cells + 1, 0);
        self.cell_of.clear();
        for i in 0..xs.len() {
            let c = self.coord(ys[i], self.ny) * self.nx + self.coord(xs[i], self.nx);
            self.cell_of.push(c as u32);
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
    }

    /// The cell of the point at cell-order position `p`.
    #[inline]
    pub fn cell_at(&self, p: usize) -> usize {
        self.cell_of[self.order[p] as usize] as usize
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
