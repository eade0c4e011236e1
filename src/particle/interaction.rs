//! The neighbour sums of eqs. (8) and (11), over the grid.
//!
//! For particle i: `heat_i = Σ_{j≠i} g_r(d_ij) T_j` (eq. (8) without β) and
//! `force_i = Σ_{j≠i} f_0(d_ij) (x_j - x_i)/d_ij` (eq. (11) without S), read from the
//! positions and temperatures of the previous step. Pairs at distance 0 exert no force (the
//! direction is undefined). Sums are exact (wide accumulators), so the grid's visiting order
//! does not matter and the result equals [`brute_force`] bit for bit; chunks run in parallel
//! and are bit-identical at any thread count.

use crate::grid::{Grid, Ranks};
use crate::num::vector::Kernels;
use crate::num::{sat, Real};
use crate::particle::interaction_avx512 as avx512;
use crate::particle::interaction_tiles as tiles;
use crate::particle::kernels::scaled_dist2;
use crate::particle::ParticleP;
use crate::state::Particles;
use rayon::prelude::*;
use std::sync::atomic::Ordering::Relaxed;

/// Particles per parallel task.
pub const CHUNK: usize = 1024;

/// Which sums a scene needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Wanted {
    pub heat: bool,
    pub force: bool,
}

#[derive(Clone, Debug, Default)]
pub struct Sums<N: Real> {
    pub heat: Vec<N>,
    pub fx: Vec<N>,
    pub fy: Vec<N>,
}

impl<N: Real> Sums<N> {
    pub fn new() -> Self {
        Sums {
            heat: Vec::new(),
            fx: Vec::new(),
            fy: Vec::new(),
        }
    }
}

/// Something that lists the candidate neighbours of a point.
pub trait Neighbours<N: Real>: Sync {
    fn visit(&self, px: N, py: N, f: impl FnMut(usize));
}

impl<N: Real> Neighbours<N> for Grid<N> {
    #[inline]
    fn visit(&self, px: N, py: N, f: impl FnMut(usize)) {
        self.for_each_near(px, py, f)
    }
}

/// Every particle is a candidate: the O(N²) reference.
pub struct AllPairs(pub usize);

impl<N: Real> Neighbours<N> for AllPairs {
    fn visit(&self, _px: N, _py: N, f: impl FnMut(usize)) {
        (0..self.0).for_each(f)
    }
}

/// The kernels of a pair at offset (dx, dy): g(d²/D²) of eq. (9) and f_0(d)/d of eq. (11).
/// Out of range both are 0 and so are the terms (and a coincident pair's force: f * 0), so a
/// pair is added without a range branch, as the tables allow. Both depend on dx² + dy² only,
/// so the pair's two directions share them.
#[inline(always)]
fn kernels<N: Real>(k: &ParticleP<N>, want: Wanted, dx: N, dy: N) -> (N, N) {
    kernels_at(k, want, scaled_dist2(dx, dy, k.k.inv_d2), dx, dy)
}

/// As [`kernels`], given s = d²/D².
#[inline(always)]
fn kernels_at<N: Real>(k: &ParticleP<N>, want: Wanted, s: N, dx: N, dy: N) -> (N, N) {
    let g = if want.heat {
        k.k.tables.bell(s)
    } else {
        N::ZERO
    };
    let f = if want.force {
        let s1 = if k.k.same_range {
            s
        } else {
            scaled_dist2(dx, dy, k.k.inv_d1_2)
        };
        k.k.tables.force(s1)
    } else {
        N::ZERO
    };
    (g, f)
}

/// The running sums of one particle.
struct PairSums<N: Real> {
    h: N::Acc,
    fx: N::Acc,
    fy: N::Acc,
}

impl<N: Real> PairSums<N> {
    fn new() -> Self {
        PairSums {
            h: N::ACC_ZERO,
            fx: N::ACC_ZERO,
            fy: N::ACC_ZERO,
        }
    }

    /// Adds the pair's terms: neighbour at offset (dx, dy) with temperature tj.
    #[inline(always)]
    fn add(&mut self, k: &ParticleP<N>, want: Wanted, dx: N, dy: N, tj: N) {
        let (g, f) = kernels(k, want, dx, dy);
        self.terms(want, g, f, dx, dy, tj);
    }

    /// Adds the terms of a pair whose kernels are known: g T_j to the heat, f (dx, dy) to
    /// the force.
    #[inline(always)]
    fn terms(&mut self, want: Wanted, g: N, f: N, dx: N, dy: N, tj: N) {
        if want.heat {
            self.h = N::acc_add(self.h, g.mul(tj));
        }
        if want.force {
            self.fx = N::acc_add(self.fx, f.mul(dx));
            self.fy = N::acc_add(self.fy, f.mul(dy));
        }
    }

    fn finish(self) -> (N, N, N) {
        (
            N::acc_finish(self.h),
            N::acc_finish(self.fx),
            N::acc_finish(self.fy),
        )
    }
}

/// The sums for particle i over the candidates that `near` lists.
#[inline]
fn sums_for<N: Real>(
    ps: &Particles<N>,
    k: &ParticleP<N>,
    want: Wanted,
    i: usize,
    near: &impl Neighbours<N>,
) -> (N, N, N) {
    let (xi, yi) = (ps.x[i], ps.y[i]);
    let mut acc = PairSums::new();
    near.visit(xi, yi, |j| {
        if j != i {
            acc.add(k, want, ps.x[j].sub(xi), ps.y[j].sub(yi), ps.temp[j]);
        }
    });
    acc.finish()
}

/// Fills `out` with every particle's sums, in parallel chunks.
pub fn neighbour_sums<N: Real>(
    ps: &Particles<N>,
    near: &impl Neighbours<N>,
    k: &ParticleP<N>,
    want: Wanted,
    out: &mut Sums<N>,
) {
    let n = ps.len();
    out.heat.resize(n, N::ZERO);
    out.fx.resize(n, N::ZERO);
    out.fy.resize(n, N::ZERO);
    let chunks = out
        .heat
        .par_chunks_mut(CHUNK)
        .zip(out.fx.par_chunks_mut(CHUNK))
        .zip(out.fy.par_chunks_mut(CHUNK))
        .enumerate();
    sat::par_for_each(chunks, |(c, ((h, fx), fy))| {
        for o in 0..h.len() {
            let i = c * CHUNK + o;
            (h[o], fx[o], fy[o]) = sums_for(ps, k, want, i, near);
        }
    });
}

/// Positions and temperatures copied into the grid's cell order, so that a particle's
/// neighbours sit next to each other in memory, and the per-chunk sums (the sums are exact,
/// so neither the order of the terms nor the chunks can change a bit).
#[derive(Clone, Debug)]
pub struct Sorted<N: Real> {
    pub x: Vec<N>,
    pub y: Vec<N>,
    pub temp: Vec<N>,
    windows: Vec<Window<N>>,
    total: Vec<[N::Acc; 3]>,
    layout: Layout,
    cut: bool,
}

/// How the last `grid_sums` went over the pairs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Layout {
    /// Each pair once, from its earlier cell's half block, into both particles' sums.
    #[default]
    HalfBlocks,
    /// Tiles of a row's particles in the vector lanes, each pair from both ends
    /// (`interaction_tiles`): where vector kernels run, the cut applies and no term can
    /// saturate.
    Tiles,
}

impl<N: Real> Default for Sorted<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<N: Real> Sorted<N> {
    pub fn new() -> Self {
        Sorted {
            x: Vec::new(),
            y: Vec::new(),
            temp: Vec::new(),
            windows: Vec::new(),
            total: Vec::new(),
            layout: Layout::default(),
            cut: false,
        }
    }

    /// How the last pass went over the pairs (the same sums either way; for tests and
    /// benchmarks).
    pub fn layout(&self) -> Layout {
        self.layout
    }

    /// Whether the last pass cut its runs to the candidates within a cell's width in x
    /// (`trim_width`; the same sums either way; for tests).
    pub fn cut(&self) -> bool {
        self.cut
    }
}

/// What one chunk of positions adds: sums for cell-order positions `from..from + h.len()`
/// (its own particles and the later neighbours its half blocks reach), one column per sum.
#[derive(Clone, Debug)]
struct Window<N: Real> {
    from: usize,
    h: Vec<N::Acc>,
    fx: Vec<N::Acc>,
    fy: Vec<N::Acc>,
    /// The chunk's own particles' sums over their half blocks, apart from the columns
    /// (which the vector kernel reads and writes in whole blocks of eight).
    own: Vec<[N::Acc; 3]>,
}

impl<N: Real> Default for Window<N> {
    fn default() -> Self {
        Window {
            from: 0,
            h: Vec::new(),
            fx: Vec::new(),
            fy: Vec::new(),
            own: Vec::new(),
        }
    }
}

impl<N: Real> Window<N> {
    /// Clears the window for positions from..from + len and `own` particles; the columns
    /// are padded to whole blocks of eight.
    fn reset(&mut self, from: usize, len: usize, own: usize) {
        self.from = from;
        for c in [&mut self.h, &mut self.fx, &mut self.fy] {
            c.clear();
            c.resize(len.next_multiple_of(8), N::ACC_ZERO);
        }
        self.own.clear();
        self.own.resize(own, [N::ACC_ZERO; 3]);
    }

    fn add(&mut self, o: usize, sums: &PairSums<N>) {
        self.h[o] = N::acc_merge(self.h[o], sums.h);
        self.fx[o] = N::acc_merge(self.fx[o], sums.fx);
        self.fy[o] = N::acc_merge(self.fy[o], sums.fy);
    }
}

/// The terms of the pair (i, j) for both: into i's running sums and j's window entry.
#[inline(always)]
fn both_ways<N: Real>(
    k: &ParticleP<N>,
    want: Wanted,
    (xi, yi, ti): (N, N, N),
    (xj, yj, tj): (N, N, N),
    me: &mut PairSums<N>,
    o: &mut PairSums<N>,
) {
    let (dx, dy) = (xj.sub(xi), yj.sub(yi));
    let (rx, ry) = (xi.sub(xj), yi.sub(yj));
    let exact_mirror = rx == dx.neg() && ry == dy.neg();
    let s = scaled_dist2(dx, dy, k.k.inv_d2);
    // Most candidates lie beyond D. With D1 <= D they lie beyond D1 too (s1 >= s: 1/D1² >=
    // 1/D² and rounding is monotonic), every term is an exact zero, and skipping them
    // changes no bit.
    if exact_mirror && s >= N::ONE && (!want.force || k.k.d1_within_d) {
        return;
    }
    let mut other = PairSums::<N>::new();
    if exact_mirror {
        let (g, f) = kernels_at(k, want, s, dx, dy);
        me.terms(want, g, f, dx, dy, tj);
        other.terms(want, g, f, rx, ry, ti);
    } else {
        me.add(k, want, dx, dy, tj);
        other.add(k, want, rx, ry, ti);
    }
    o.h = N::acc_merge(o.h, other.h);
    o.fx = N::acc_merge(o.fx, other.fx);
    o.fy = N::acc_merge(o.fy, other.fy);
}

/// The sums of every particle over the grid, equal bit for bit to [`neighbour_sums`] over the
/// grid. Each pair is visited once, from its earlier cell's half block (`Grid::half_block`),
/// and adds its terms to both particles: the kernels depend on d² only, and the offsets are
/// exact negatives of each other (checked; a saturated offset, which would break that, takes
/// the two directions separately), so the terms are those of the two directed pairs. Chunks
/// of positions run in parallel into their own windows; each chunk of the totals then adds
/// the windows that reach it, also in parallel: with exact (integer) sums neither order can
/// change a bit, at any thread count. The positions are copied into the grid's cell order
/// and the results read back in particle order, in parallel chunks too. Runs are cut to the
/// candidates within a cell's width in x where `trim_width` shows it changes nothing, and
/// the 32-bit formats run the pair loop as a vector kernel (`interaction_avx512`, or
/// `interaction_lanes` for AVX2 and NEON), which hands any group with a saturating lane back
/// to `both_ways`. Where the cut applies, no term can saturate and the kernels are AVX-512
/// or AVX2, the pass runs by tiles instead (`interaction_tiles`: each pair from both ends,
/// no windows); `Sorted::layout` says which ran.
pub fn grid_sums<N: Real>(
    ps: &Particles<N>,
    grid: &Grid<N>,
    k: &ParticleP<N>,
    want: Wanted,
    kernels: Kernels,
    sorted: &mut Sorted<N>,
    out: &mut Sums<N>,
) {
    sorted.copy_in(ps, grid.order());
    let n = sorted.x.len();
    let chunks = n.div_ceil(CHUNK);
    if sorted.windows.len() < chunks {
        sorted.windows.resize_with(chunks, Window::default);
    }
    let (xs, ys, ts) = (&sorted.x[..], &sorted.y[..], &sorted.temp[..]);
    let pass = PairPass {
        grid,
        k,
        want,
        xs,
        ys,
        ts,
        vector: vector_consts(kernels, k, want, xs, ys, ts),
        trim: trim_width(grid, k, want, xs, ys),
    };
    sorted.cut = pass.trim.is_some();
    let tiles = pass.vector.as_ref().filter(|v| v.tiles_apply());
    sorted.layout = match (tiles, pass.trim) {
        (Some(v), Some(w)) => {
            sorted.total.resize(n, [N::ACC_ZERO; 3]);
            let w = N::LANES.map_or(0, |l| l.one(&w)) as i64;
            tiles::tile_sums(v, grid, w, &mut sorted.total);
            Layout::Tiles
        }
        _ => {
            let windows = sorted.windows[..chunks].par_iter_mut().enumerate();
            sat::par_for_each(windows, |(c, w)| pass.chunk(c, w));
            sorted.merge_windows(chunks);
            Layout::HalfBlocks
        }
    };
    sorted.write_back(grid.order(), grid.rank(), out);
}

/// What every chunk of the half-block pair loop reads.
struct PairPass<'a, N: Real> {
    grid: &'a Grid<N>,
    k: &'a ParticleP<N>,
    want: Wanted,
    xs: &'a [N],
    ys: &'a [N],
    ts: &'a [N],
    vector: Option<avx512::Consts<'a>>,
    trim: Option<N>,
}

impl<N: Real> PairPass<'_, N> {
    /// Chunk `c`'s particles against their half blocks, into window `w`.
    fn chunk(&self, c: usize, w: &mut Window<N>) {
        let (grid, n) = (self.grid, self.xs.len());
        let a = c * CHUNK;
        let b = (a + CHUNK).min(n);
        let hi = grid.half_reach(grid.cell_at(b - 1)).max(b);
        w.reset(a, hi - a, b - a);
        let mut cuts = Cuts::new();
        let mut cell = grid.cell_at(a);
        let (mut own_end, mut above) = grid.half_block(cell);
        for i in a..b {
            let pi = (self.xs[i], self.ys[i], self.ts[i]);
            let mut me = PairSums::<N>::new();
            let next = grid.cell_from(cell, i);
            if next != cell {
                cell = next;
                (own_end, above) = grid.half_block(cell);
            }
            let runs = match self.trim {
                None => [(i + 1, own_end), above],
                Some(wd) => cuts.runs(self.xs, pi.0, wd, cell, (i + 1, own_end), above),
            };
            for run in runs {
                self.run(w, i, pi, run, &mut me);
            }
            w.own[i - a] = [me.h, me.fx, me.fy];
        }
    }

    /// Particle i against the candidates lo..hi: the vector kernel as far as it goes; a
    /// group it hands back (a saturating lane), and everything without it, is scalar.
    fn run(
        &self,
        w: &mut Window<N>,
        i: usize,
        pi: (N, N, N),
        (lo, hi): (usize, usize),
        me: &mut PairSums<N>,
    ) {
        let mut j = lo;
        while j < hi {
            let vector = self
                .vector
                .as_ref()
                .and_then(|v| vector_pairs(v, w, i, j, hi));
            let end = match vector {
                Some((sums, stop)) => {
                    me.h = N::acc_merge(me.h, sums[0]);
                    me.fx = N::acc_merge(me.fx, sums[1]);
                    me.fy = N::acc_merge(me.fy, sums[2]);
                    match stop {
                        None => break,
                        // The group of eight from s (from j on).
                        Some(s) => {
                            j = j.max(s);
                            (s + 8).min(hi)
                        }
                    }
                }
                None => hi,
            };
            self.scalar_run(w, pi, (j, end), me);
            j = end;
        }
    }

    /// Particle i against the candidates lo..hi by the scalar rules. Not inlined: the pair
    /// loop is the scalar path's bulk, and inlined into `chunk` its code moved with every
    /// change around it (2.9% more instructions from a change to the vector dispatch).
    #[inline(never)]
    fn scalar_run(
        &self,
        w: &mut Window<N>,
        pi: (N, N, N),
        (lo, hi): (usize, usize),
        me: &mut PairSums<N>,
    ) {
        for j in lo..hi {
            let mut o = PairSums::new();
            let pj = (self.xs[j], self.ys[j], self.ts[j]);
            both_ways(self.k, self.want, pi, pj, me, &mut o);
            w.add(j - w.from, &o);
        }
    }
}

impl<N: Real> Sorted<N> {
    /// Positions and temperatures into the grid's cell order, in parallel chunks.
    fn copy_in(&mut self, ps: &Particles<N>, order: &[u32]) {
        let n = order.len();
        for c in [&mut self.x, &mut self.y, &mut self.temp] {
            c.resize(n, N::ZERO);
        }
        self.x
            .par_chunks_mut(CHUNK)
            .zip(self.y.par_chunks_mut(CHUNK))
            .zip(self.temp.par_chunks_mut(CHUNK))
            .zip(order.par_chunks(CHUNK))
            .for_each(|(((x, y), t), o)| {
                for (k, &i) in o.iter().enumerate() {
                    let i = i as usize;
                    (x[k], y[k], t[k]) = (ps.x[i], ps.y[i], ps.temp[i]);
                }
            });
    }

    /// Each chunk of positions adds the windows that reach it (its own and its
    /// predecessors', in any order: the sums are exact), in parallel.
    fn merge_windows(&mut self, chunks: usize) {
        self.total.resize(self.x.len(), [N::ACC_ZERO; 3]);
        let windows = &self.windows[..chunks];
        self.total
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, total)| {
                let (a, b) = (c * CHUNK, c * CHUNK + total.len());
                total.fill([N::ACC_ZERO; 3]);
                for w in windows {
                    let (lo, hi) = (w.from.max(a), (w.from + w.h.len()).min(b));
                    for p in lo..hi {
                        let (t, o) = (&mut total[p - a], p - w.from);
                        t[0] = N::acc_merge(t[0], w.h[o]);
                        t[1] = N::acc_merge(t[1], w.fx[o]);
                        t[2] = N::acc_merge(t[2], w.fy[o]);
                    }
                }
                for (t, o) in total.iter_mut().zip(&windows[c].own) {
                    for q in 0..3 {
                        t[q] = N::acc_merge(t[q], o[q]);
                    }
                }
            });
    }

    /// The totals back in particle order, by each particle's place in the cell order,
    /// rounded and saturated once (counted, on whichever thread does it).
    fn write_back(&mut self, order: &[u32], rank: &Ranks, out: &mut Sums<N>) {
        let n = order.len();
        out.heat.resize(n, N::ZERO);
        out.fx.resize(n, N::ZERO);
        out.fy.resize(n, N::ZERO);
        let (total, rank) = (&self.total, rank.as_slice());
        let chunks = out
            .heat
            .par_chunks_mut(CHUNK)
            .zip(out.fx.par_chunks_mut(CHUNK))
            .zip(out.fy.par_chunks_mut(CHUNK))
            .zip(rank.par_chunks(CHUNK));
        sat::par_for_each(chunks, |(((h, fx), fy), r)| {
            for (k, p) in r.iter().enumerate() {
                let t = &total[p.load(Relaxed) as usize];
                h[k] = N::acc_finish(t[0]);
                fx[k] = N::acc_finish(t[1]);
                fy[k] = N::acc_finish(t[2]);
            }
        });
    }
}

/// The width in x beyond which a candidate may be left out of a run, where that changes
/// nothing: every such pair adds exact zeros (s and s1 >= 1 from a cell's width on, checked
/// with a margin of 1/128 for the f64 reference's rounded offsets: within the grid's own
/// margin of 1/64 of the range, so a grid sized for the range passes in every format, where
/// 1/64 here failed but for small ranges in I16F16; the kernels depend on d², monotonic in
/// |dx|) and the scalar rules would count no saturation for it (no point is
/// off the grid, so points of adjacent cells lie within two cells in x and y, where s and s1
/// do not saturate, checked at three cells; the offsets cannot saturate either). `None`
/// where that cannot be shown: then every candidate is visited.
fn trim_width<N: Real>(
    grid: &Grid<N>,
    k: &ParticleP<N>,
    want: Wanted,
    xs: &[N],
    ys: &[N],
) -> Option<N> {
    let w = grid.cell_size();
    let lim = N::MAX.mul_ratio(1, 4);
    let on = |c: &N| *c >= N::ZERO && *c <= lim;
    if w <= N::ZERO || !grid.all_on_grid() || !xs.par_iter().chain(ys).all(on) {
        return None;
    }
    // These probes are not rules of the simulation: their saturations are not counted.
    let (ok, _) = sat::isolate(|| {
        let probe = w.sub(w.mul_ratio(1, 128));
        let three = w.mul_ratio(3, 1);
        let fine = |inv: N| {
            scaled_dist2(probe, N::ZERO, inv) >= N::ONE && scaled_dist2(three, three, inv) < N::MAX
        };
        fine(k.k.inv_d2) && (!want.force || fine(k.k.inv_d1_2))
    });
    ok.then_some(w)
}

/// The runs of a half block cut to the candidates within `w` of x in x: the own run (the
/// rest of the cell and the right cell, sorted by x from x on) up to x + w, the row above
/// (three cells, sorted by x) from x - w to x + w. The points of a cell come in increasing
/// x, so from one to the next every bound only moves right: the cursors carry over.
struct Cuts {
    cell: usize,
    own: usize,
    a0: usize,
    a1: usize,
}

impl Cuts {
    fn new() -> Self {
        Cuts {
            cell: usize::MAX,
            own: 0,
            a0: 0,
            a1: 0,
        }
    }

    fn runs<N: Real>(
        &mut self,
        xs: &[N],
        x: N,
        w: N,
        cell: usize,
        (lo, own_end): (usize, usize),
        (a_lo, a_hi): (usize, usize),
    ) -> [(usize, usize); 2] {
        if cell != self.cell {
            *self = Cuts {
                cell,
                own: lo,
                a0: a_lo,
                a1: a_lo,
            };
        }
        self.own = self.own.max(lo);
        while self.own < own_end && !x.gap_exceeds(xs[self.own], w) {
            self.own += 1;
        }
        while self.a0 < a_hi && xs[self.a0].gap_exceeds(x, w) {
            self.a0 += 1;
        }
        self.a1 = self.a1.max(self.a0);
        while self.a1 < a_hi && !x.gap_exceeds(xs[self.a1], w) {
            self.a1 += 1;
        }
        [(lo, self.own), (self.a0, self.a1)]
    }
}

/// The vector kernel's constants for this pass, where it applies (a 32-bit format with
/// kernel tables, vector kernels, positions in their bounds).
fn vector_consts<'a, N: Real>(
    kernels: Kernels,
    k: &'a ParticleP<N>,
    want: Wanted,
    xs: &'a [N],
    ys: &'a [N],
    ts: &'a [N],
) -> Option<avx512::Consts<'a>> {
    let (bits, bell, force) = k.k.tables.columns()?;
    let l = N::LANES?;
    avx512::Consts::new(avx512::Raw {
        kernels,
        frac: N::FRAC_BITS,
        inv_d2: l.one(&k.k.inv_d2),
        inv_d1_2: l.one(&k.k.inv_d1_2),
        same_range: k.k.same_range,
        heat: want.heat,
        force: want.force,
        table_bits: bits,
        bell_peak: l.one(&k.k.tables.peaks().0),
        force_bound: {
            let k1 = if k.k.same_range {
                k.k.inv_d2
            } else {
                k.k.inv_d1_2
            };
            let k1 = l.one(&k1) as i64;
            let force = (l.raw)(force);
            let shift = N::FRAC_BITS.checked_sub(bits)?;
            k.k.tables
                .vector_bound(k1, |k1| avx512::force_bound(N::FRAC_BITS, shift, k1, force))
        },
        nonnegative: k.k.tables.nonnegative(),
        bell: (l.raw)(bell),
        force_t: (l.raw)(force),
        xs: (l.raw)(xs),
        ys: (l.raw)(ys),
        ts: (l.raw)(ts),
    })
}

/// The vector kernel on the pairs of i with j in lo..hi, into the window: i's raw sums and
/// where it stopped (`None` for a format without lanes: only the 32-bit formats have them).
fn vector_pairs<N: Real>(
    v: &avx512::Consts,
    w: &mut Window<N>,
    i: usize,
    lo: usize,
    hi: usize,
) -> Option<([N::Acc; 3], Option<usize>)> {
    let (from, l) = (w.from, N::LANES?);
    let mut win = avx512::Win {
        from,
        h: (l.acc_raw_mut)(&mut w.h),
        fx: (l.acc_raw_mut)(&mut w.fx),
        fy: (l.acc_raw_mut)(&mut w.fy),
    };
    let (sums, stop) = v.pairs(i, lo, hi, &mut win);
    Some((sums.map(l.acc_from_raw), stop))
}

/// The same sums over all pairs, O(N²): the reference the grid must match.
pub fn brute_force<N: Real>(ps: &Particles<N>, k: &ParticleP<N>, want: Wanted) -> Sums<N> {
    let mut out = Sums::new();
    neighbour_sums(ps, &AllPairs(ps.len()), k, want, &mut out);
    out
}

/// Σ_j g_r(|p - x_j|) T_j at a point (no particle excluded): what a particle standing there
/// would receive through eq. (8), used for the buoyancy on vortex centres.
pub fn heat_at<N: Real>(
    ps: &Particles<N>,
    near: &impl Neighbours<N>,
    k: &ParticleP<N>,
    px: N,
    py: N,
) -> N {
    let mut h = N::ACC_ZERO;
    near.visit(px, py, |j| {
        let s = scaled_dist2(ps.x[j].sub(px), ps.y[j].sub(py), k.k.inv_d2);
        if s < N::ONE {
            h = N::acc_add(h, k.k.tables.bell(s).mul(ps.temp[j]));
        }
    });
    N::acc_finish(h)
}
