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
use std::sync::atomic::{AtomicU32, Ordering::Relaxed};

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
    /// The counting sort's parts (consecutive ranges of points, one per thread): per part,
    /// the end of each cell's run within the part's share of `fill_x` and `fill_i`.
    part_end: Vec<u32>,
    /// Scratch for the sort within cells: the points' x and indices, each part's share (the
    /// part's own range of indices) in cell order, each cell in index order (the counting
    /// sort's output).
    fill_x: Vec<N>,
    fill_i: Vec<u32>,
    /// Each point's place in `order` (its inverse).
    rank: Ranks,
}

/// Each point's place in the cell order, written in parallel: each entry once (the order
/// is a permutation), so relaxed atomic stores are enough, and the pass's join orders them
/// before the reads. (A serial loop of these scattered stores was a few percent of a step
/// that the second thread spent waiting.)
#[derive(Debug, Default)]
pub struct Ranks(Vec<AtomicU32>);

impl Clone for Ranks {
    fn clone(&self) -> Self {
        Ranks(
            self.0
                .iter()
                .map(|r| AtomicU32::new(r.load(Relaxed)))
                .collect(),
        )
    }
}

impl Ranks {
    /// The inverse of `order`: entry order[p] becomes p.
    fn invert(&mut self, order: &[u32]) {
        self.0.resize_with(order.len(), AtomicU32::default);
        let rank = &self.0;
        order.par_chunks(CHUNK).enumerate().for_each(|(c, o)| {
            for (k, &i) in o.iter().enumerate() {
                rank[i as usize].store((c * CHUNK + k) as u32, Relaxed);
            }
        });
    }

    /// Point i's place is `as_slice()[i].load(Relaxed)`.
    pub fn as_slice(&self) -> &[AtomicU32] {
        &self.0
    }
}

/// Points per part of the counting sort, at least (fewer points: one part).
const PART_MIN: usize = 8192;

/// Parts of the counting sort at most (their slices live in arrays: no allocation in the
/// step).
const MAX_PARTS: usize = 16;

/// A cell's runs in the parts of the counting sort: part k's points of cell c are
/// `x[k][a..b]` and `i[k][a..b]` for (a, b) = `run(k, c)`; parts cover consecutive ranges of
/// indices, so the runs in part order are the cell's points in index order.
struct Filled<'a, N> {
    parts: usize,
    x: [&'a [N]; MAX_PARTS],
    i: [&'a [u32]; MAX_PARTS],
    /// Part k's cell ends: `ends[k * cells + c]`.
    ends: &'a [u32],
    cells: usize,
}

impl<N> Filled<'_, N> {
    fn run(&self, k: usize, c: usize) -> (usize, usize) {
        let e = &self.ends[k * self.cells..(k + 1) * self.cells];
        (if c == 0 { 0 } else { e[c - 1] as usize }, e[c] as usize)
    }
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
            part_end: Vec::new(),
            fill_x: Vec::new(),
            fill_i: Vec::new(),
            rank: Ranks::default(),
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
    /// chunks, a stable counting sort of the points with their x (one part per thread), then
    /// the sort within each cell into `order`, cells in parallel.
    pub fn build(&mut self, xs: &[N], ys: &[N]) {
        let parts = rayon::current_num_threads()
            .min(xs.len() / PART_MIN)
            .clamp(1, MAX_PARTS);
        self.build_in_parts(xs, ys, parts);
    }

    /// `build` with the counting sort in `parts` parts: the same order for any number (a
    /// stable sort's output is unique), which only the time depends on.
    fn build_in_parts(&mut self, xs: &[N], ys: &[N], parts: usize) {
        assert!((1..=MAX_PARTS).contains(&parts));
        self.clamped = self.find_cells(xs, ys);
        let cells = (self.nx * self.ny) as usize;
        let mut bounds = [xs.len(); MAX_PARTS + 1];
        for (k, b) in bounds[..=parts].iter_mut().enumerate() {
            *b = k * xs.len() / parts;
        }
        let bounds = &bounds[..=parts];
        self.fill_parts(xs, bounds, cells);
        self.sum_parts(parts, cells);
        self.order.resize(xs.len(), 0);
        let range = |k: usize| bounds[k.min(parts)]..bounds[(k + 1).min(parts)];
        let filled = Filled {
            parts,
            x: std::array::from_fn(|k| &self.fill_x[range(k)]),
            i: std::array::from_fn(|k| &self.fill_i[range(k)]),
            ends: &self.part_end,
            cells,
        };
        sort_cells(xs, &filled, &mut self.order, &self.start, (0, cells));
        self.rank.invert(&self.order);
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

    /// Each part's stable counting sort of its points (the range `bounds[k]..bounds[k + 1]`)
    /// with their x into its own share of `fill_x` and `fill_i`, parts in parallel; leaves
    /// each part's cell ends in `part_end`.
    fn fill_parts(&mut self, xs: &[N], bounds: &[usize], cells: usize) {
        let n = xs.len();
        self.fill_x.resize(n, N::ZERO);
        self.fill_i.resize(n, 0);
        self.part_end.clear();
        self.part_end.resize((bounds.len() - 1) * cells, 0);
        let shares = (
            &mut self.fill_x[..],
            &mut self.fill_i[..],
            &mut self.part_end[..],
        );
        fill_shares(xs, &self.cell_of, bounds, shares, cells);
    }

    /// `start` from the parts' cell ends: each cell's count summed over the parts, then their
    /// running sum (one serial pass over the cells).
    fn sum_parts(&mut self, parts: usize, cells: usize) {
        self.start.clear();
        self.start.resize(cells + 1, 0);
        for c in 0..cells {
            let count: u32 = (0..parts)
                .map(|k| {
                    let e = &self.part_end[k * cells..(k + 1) * cells];
                    e[c] - if c == 0 { 0 } else { e[c - 1] }
                })
                .sum();
            self.start[c + 1] = self.start[c] + count;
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

    /// The inverse of [`Self::order`]: each point's place in it.
    pub fn rank(&self) -> &Ranks {
        &self.rank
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
    filled: &Filled<N>,
    order: &mut [u32],
    start: &[u32],
    (c0, c1): (usize, usize),
) {
    if c1 - c0 > 1 && order.len() > 8192 {
        let mid = (c0 + c1) / 2;
        let split = (start[mid] - start[c0]) as usize;
        let (olo, ohi) = order.split_at_mut(split);
        rayon::join(
            || sort_cells(xs, filled, olo, start, (c0, mid)),
            || sort_cells(xs, filled, ohi, start, (mid, c1)),
        );
        return;
    }
    let base = start[c0] as usize;
    let (mut cx, mut is) = ([N::ZERO; RANK_MAX], [0u32; RANK_MAX]);
    for c in c0..c1 {
        let (a, b) = (start[c] as usize - base, start[c + 1] as usize - base);
        let out = &mut order[a..b];
        if out.is_empty() {
            continue;
        }
        if filled.parts == 1 {
            // One part: the cell's points lie together.
            let (a, b) = filled.run(0, c);
            sort_cell(xs, &filled.x[0][a..b], &filled.i[0][a..b], out);
            continue;
        }
        // The cell's runs of every part, in part order (so in index order).
        let mut k = 0;
        for part in 0..filled.parts {
            let (a, b) = filled.run(part, c);
            let m = b - a;
            if out.len() <= RANK_MAX {
                cx[k..k + m].copy_from_slice(&filled.x[part][a..b]);
                is[k..k + m].copy_from_slice(&filled.i[part][a..b]);
            } else {
                out[k..k + m].copy_from_slice(&filled.i[part][a..b]);
            }
            k += m;
        }
        if out.len() <= RANK_MAX {
            sort_by_rank(&cx[..k], &is[..k], out);
        } else {
            sort_by_key_of(xs, out);
        }
    }
}

/// One cell's points (x `cx` and indices `is`, in index order) into `out`, sorted.
fn sort_cell<N: Real>(xs: &[N], cx: &[N], is: &[u32], out: &mut [u32]) {
    if cx.len() <= RANK_MAX {
        sort_by_rank(cx, is, out);
    } else {
        out.copy_from_slice(is);
        sort_by_key_of(xs, out);
    }
}

/// `Grid::fill_parts` for the parts between `bounds` (their shares of the scratch and of
/// the cell ends given), halves of the parts to rayon's two sides.
fn fill_shares<N: Real>(
    xs: &[N],
    cell_of: &[u32],
    bounds: &[usize],
    (x, i, ends): (&mut [N], &mut [u32], &mut [u32]),
    cells: usize,
) {
    let parts = bounds.len() - 1;
    if parts > 1 {
        let mid = parts / 2;
        let split = bounds[mid] - bounds[0];
        let ((xl, xr), (il, ir)) = (x.split_at_mut(split), i.split_at_mut(split));
        let (el, er) = ends.split_at_mut(mid * cells);
        rayon::join(
            || fill_shares(xs, cell_of, &bounds[..=mid], (xl, il, el), cells),
            || fill_shares(xs, cell_of, &bounds[mid..], (xr, ir, er), cells),
        );
        return;
    }
    let from = bounds[0];
    let part = &cell_of[from..bounds[1]];
    // Counts one cell on (cursor[c] becomes the start of c + 1), the running sum, then each
    // point at its cell's cursor, which ends at the cell's end.
    let cursor = ends;
    for &c in part {
        if (c as usize + 1) < cells {
            cursor[c as usize + 1] += 1;
        }
    }
    for c in 1..cells {
        cursor[c] += cursor[c - 1];
    }
    for (k, &c) in part.iter().enumerate() {
        let at = &mut cursor[c as usize];
        x[*at as usize] = xs[from + k];
        i[*at as usize] = (from + k) as u32;
        *at += 1;
    }
}

/// Up to this many points a cell is sorted by rank; a larger cell (a crowded one, or cells
/// enlarged by `MAX_CELLS`) by the library's sort, since ranking costs the square.
const RANK_MAX: usize = 32;

/// Writes one cell's indices `is` (ascending, as the counting sort leaves them) to `out`
/// sorted by their x `xs`, ties by index. Each point goes to its rank, the number of points
/// before it in (x, place) order. For the dozen points of a cell these comparisons, without
/// branches (and vectorised), cost less than a sort's, about every other of which a branch
/// predictor misses on points in no order. The order is total, so the result is
/// deterministic and the same whichever thread sorts which cells; x is never NaN (f64
/// saturates it to 0).
fn sort_by_rank<N: Real>(xs: &[N], is: &[u32], out: &mut [u32]) {
    if let Some(l) = N::LANES {
        if rank_by_keys((l.raw)(xs), is, out) {
            return;
        }
    }
    // Lanes in fours (a vector of 32-bit x): the work grows with the square of the lanes.
    match xs.len().div_ceil(4) {
        0 | 1 => rank_in::<N, 4>(xs, is, out),
        2 => rank_in::<N, 8>(xs, is, out),
        3 => rank_in::<N, 12>(xs, is, out),
        4 => rank_in::<N, 16>(xs, is, out),
        5 => rank_in::<N, 20>(xs, is, out),
        6 => rank_in::<N, 24>(xs, is, out),
        _ => rank_in::<N, RANK_MAX>(xs, is, out),
    }
}

/// `sort_by_rank` for W lanes: each point adds its comparison with every lane to the
/// lanes' ranks (a loop of constant length over lanes, which the compiler vectorises whole,
/// with no sum across lanes). The lanes past the cell's points hold N::MAX; their ranks are
/// never read.
#[inline]
fn rank_in<N: Real, const W: usize>(xs: &[N], is: &[u32], out: &mut [u32]) {
    let mut pad = [N::MAX; W];
    pad[..xs.len()].copy_from_slice(xs);
    let mut rank = [0u32; W];
    // Lane numbers as u32, not usize: 32-bit compares vectorise on every x86-64.
    let lane: [u32; W] = std::array::from_fn(|k| k as u32);
    for (j, &y) in (0u32..).zip(xs) {
        for ((r, &x), &k) in rank.iter_mut().zip(&pad).zip(&lane) {
            *r += ((y < x) | ((y == x) & (j < k))) as u32;
        }
    }
    for (&r, &i) in rank.iter().zip(is) {
        out[r as usize] = i;
    }
}

/// Bits of a cell's place in its key (the cells ranked have at most `RANK_MAX` points).
const PLACE_BITS: u32 = RANK_MAX.trailing_zeros();
const _: () = assert!(RANK_MAX.is_power_of_two(), "places need PLACE_BITS bits");

/// `sort_by_rank` on raw 32-bit x, where the cell's x span less than 2^(31 - PLACE_BITS):
/// each point's key ((x - min x) 2^PLACE_BITS + place) is below 2^31 and orders the points
/// as (x, place) does, so a rank is one compare per lane rather than three and two logic
/// operations. `false` (nothing written) where the span is wider (points clamped to the
/// grid's edge cells).
fn rank_by_keys(xs: &[i32], is: &[u32], out: &mut [u32]) -> bool {
    let (lo, hi) = xs
        .iter()
        .fold((i32::MAX, i32::MIN), |(l, h), &x| (l.min(x), h.max(x)));
    if xs.is_empty() || hi as i64 - lo as i64 >= 1 << (31 - PLACE_BITS) {
        return xs.is_empty();
    }
    match xs.len().div_ceil(4) {
        1 => keys_in::<1>(xs, lo, is, out),
        2 => keys_in::<2>(xs, lo, is, out),
        3 => keys_in::<3>(xs, lo, is, out),
        4 => keys_in::<4>(xs, lo, is, out),
        5 => keys_in::<5>(xs, lo, is, out),
        6 => keys_in::<6>(xs, lo, is, out),
        _ => keys_in::<{ RANK_MAX / 4 }>(xs, lo, is, out),
    }
    true
}

/// `rank_by_keys` in V vectors of four lanes (the lanes past the points hold keys whose
/// ranks are never read).
#[inline]
fn keys_in<const V: usize>(xs: &[i32], lo: i32, is: &[u32], out: &mut [u32]) {
    let mut key = [0i32; RANK_MAX];
    for (k, (&x, p)) in key.iter_mut().zip(xs.iter().zip(0i32..)) {
        *k = (x.wrapping_sub(lo) << PLACE_BITS) | p;
    }
    // SAFETY (x86-64): SSE2 is part of the x86-64 baseline, which every build targets.
    #[allow(unused_unsafe)]
    let rank = unsafe { ranks_of::<V>(&key, xs.len()) };
    for (&r, &i) in rank.iter().zip(is) {
        out[r as usize] = i;
    }
}

/// Each of the first 4V lanes' number of keys among the first n below its own, by SSE2
/// (every x86-64 has it): each key broadcast, compared with every lane and the mask (-1)
/// subtracted from the ranks. Left to itself the compiler spilled the ranks and summed
/// across lanes.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "sse2")]
fn ranks_of<const V: usize>(key: &[i32; RANK_MAX], n: usize) -> [i32; RANK_MAX] {
    use std::arch::x86_64::*;
    let lanes: [__m128i; V] = std::array::from_fn(|v| {
        let k = &key[4 * v..4 * v + 4];
        _mm_set_epi32(k[3], k[2], k[1], k[0])
    });
    let mut rank = [_mm_setzero_si128(); V];
    for &y in &key[..n] {
        let y = _mm_set1_epi32(y);
        for (r, &k) in rank.iter_mut().zip(&lanes) {
            *r = _mm_sub_epi32(*r, _mm_cmpgt_epi32(k, y));
        }
    }
    let mut out = [0i32; RANK_MAX];
    for (o, r) in out.chunks_exact_mut(4).zip(rank) {
        // SAFETY: __m128i and [i32; 4] are both 16 plain bytes.
        o.copy_from_slice(&unsafe { std::mem::transmute::<__m128i, [i32; 4]>(r) });
    }
    out
}

/// `ranks_of` in portable code (the compiler vectorises it on aarch64).
#[cfg(not(target_arch = "x86_64"))]
#[inline]
fn ranks_of<const V: usize>(key: &[i32; RANK_MAX], n: usize) -> [i32; RANK_MAX] {
    let mut rank = [0i32; RANK_MAX];
    for &y in &key[..n] {
        for (r, &k) in rank[..4 * V].iter_mut().zip(key) {
            *r += (k > y) as i32;
        }
    }
    rank
}

/// For a large cell, in place of `sort_by_rank`: the library's sort of its indices `out`
/// in place, each keyed by its x read by index from `xs` (no scratch, so no allocation in
/// the step; such cells are rare, so the reads by index cost little).
fn sort_by_key_of<N: Real>(xs: &[N], out: &mut [u32]) {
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
    use crate::num::{I16F16, I32F32};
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

    /// The counting sort in any number of parts gives the order of one part, cells of a few
    /// points and crowded ones (past `RANK_MAX`) alike, and `build` picks parts by itself
    /// above `PART_MIN` points.
    #[test]
    fn parts_give_one_order() {
        type N = I16F16;
        let mut rng = Stream::new(8, 2);
        let four = N::from_int(4);
        let n = 3 * PART_MIN;
        let mut xs: Vec<N> = (0..n).map(|_| rng.range(N::ZERO, four)).collect();
        let ys: Vec<N> = (0..n).map(|_| rng.range(N::ZERO, four)).collect();
        // A crowded cell, and ties in x.
        for i in (0..n).step_by(97) {
            xs[i] = N::ratio(1, 100).add(N::ratio((i % 5) as i64, 1000));
        }
        for range in [N::ratio(1, 10), N::ratio(1, 2)] {
            let mut one = Grid::<N>::new();
            one.configure(range, four, four);
            one.build_in_parts(&xs, &ys, 1);
            assert_rows_sorted(&one, &xs);
            for parts in [2, 3, 7] {
                let mut g = Grid::<N>::new();
                g.configure(range, four, four);
                g.build_in_parts(&xs, &ys, parts);
                assert_eq!(g.order, one.order, "{parts} parts");
                assert_eq!(g.start, one.start, "{parts} parts");
            }
            let mut g = Grid::<N>::new();
            g.configure(range, four, four);
            g.build(&xs, &ys);
            assert_eq!(g.order, one.order);
        }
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

    /// Every cell size the ranks take (0 to `RANK_MAX` points), against the library's
    /// stable sort by x: x spans of a few raw units (many ties, broken by place), of a cell,
    /// and wider than the packed keys hold (points clamped from far off the grid), in a
    /// 32-bit format (keys), a 64-bit one and f64 (lanes).
    #[test]
    fn ranks_are_the_stable_sort_of_every_small_cell() {
        fn check<N: Real>(rng: &mut Stream, span: N) {
            for n in 0..=RANK_MAX {
                for _ in 0..20 {
                    let xs: Vec<N> = (0..n).map(|_| rng.range(span.neg(), span)).collect();
                    let is: Vec<u32> = (0..n as u32).map(|k| 3 * k + 1).collect();
                    let mut want: Vec<(N, u32)> = xs.iter().copied().zip(is.clone()).collect();
                    want.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
                    let mut got = vec![u32::MAX; n];
                    sort_by_rank(&xs, &is, &mut got);
                    let want: Vec<u32> = want.iter().map(|w| w.1).collect();
                    assert_eq!(got, want, "{} n={n} span={}", N::NAME, span.to_f64());
                }
            }
        }
        let mut rng = Stream::new(11, 4);
        for span in [
            N16::EPS.mul_ratio(3, 1),
            N16::ratio(1, 25),
            N16::from_int(2000),
        ] {
            check::<N16>(&mut rng, span);
        }
        // Spans of exactly 2^(31 - PLACE_BITS) raw units (too wide for the keys: the
        // fallback) and one less (the widest the keys hold), the ends in every place.
        let limit = 1i32 << (31 - PLACE_BITS);
        for span in [limit, limit - 1] {
            for n in 2..=RANK_MAX {
                for end in 0..n {
                    let lo = N16::from_bits(-(limit / 2));
                    let mut xs: Vec<N16> = (0..n)
                        .map(|k| lo.add(N16::from_bits((k as i32 * 7919) % span)))
                        .collect();
                    (xs[end], xs[(end + 1) % n]) = (lo.add(N16::from_bits(span)), lo);
                    let is: Vec<u32> = (0..n as u32).collect();
                    let mut want: Vec<u32> = is.clone();
                    want.sort_by(|&a, &b| xs[a as usize].partial_cmp(&xs[b as usize]).unwrap());
                    let mut got = vec![u32::MAX; n];
                    sort_by_rank(&xs, &is, &mut got);
                    assert_eq!(got, want, "span {span} n={n} end={end}");
                }
            }
        }
        check::<I32F32>(&mut rng, I32F32::from_int(3));
        check::<f64>(&mut rng, 3.0);
    }
    type N16 = I16F16;
}
