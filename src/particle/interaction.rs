//! The neighbour sums of eqs. (8) and (11), over the grid.
//!
//! For particle i: `heat_i = Σ_{j≠i} g_r(d_ij) T_j` (eq. (8) without β) and
//! `force_i = Σ_{j≠i} f_0(d_ij) (x_j - x_i)/d_ij` (eq. (11) without S), read from the
//! positions and temperatures of the previous step. Pairs at distance 0 exert no force (the
//! direction is undefined). Sums are exact (wide accumulators), so the grid's visiting order
//! does not matter and the result equals [`brute_force`] bit for bit; chunks run in parallel
//! and are bit-identical at any thread count.

use crate::grid::Grid;
use crate::num::{sat, Real};
use crate::particle::kernels::scaled_dist2;
use crate::scene::params::ParticleP;
use crate::state::Particles;
use rayon::prelude::*;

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

    /// Adds the pair's terms: neighbour at offset (dx, dy) with temperature tj. Out of range
    /// the kernels are 0 and so are the terms (and a coincident pair's force: f * 0), so the
    /// pair is added without a range branch, as the tables allow.
    #[inline(always)]
    fn add(&mut self, k: &ParticleP<N>, want: Wanted, dx: N, dy: N, tj: N) {
        let s = scaled_dist2(dx, dy, k.inv_d2);
        if want.heat {
            self.h = N::acc_add(self.h, k.tables.bell(s).mul(tj));
        }
        if want.force {
            let s1 = if k.same_range {
                s
            } else {
                scaled_dist2(dx, dy, k.inv_d1_2)
            };
            let f = k.tables.force(s1);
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

/// The same sums for the particle at cell-order position `i` of the sorted copies: the
/// neighbours are the grid's three contiguous runs, walked as plain slices.
#[inline]
fn sorted_sums_for<N: Real>(
    (xs, ys, ts): (&[N], &[N], &[N]),
    grid: &Grid<N>,
    k: &ParticleP<N>,
    want: Wanted,
    i: usize,
) -> (N, N, N) {
    let (xi, yi) = (xs[i], ys[i]);
    let mut acc = PairSums::new();
    grid.rows_near(xi, yi, |a, b| {
        for j in a..b {
            if j != i {
                acc.add(k, want, xs[j].sub(xi), ys[j].sub(yi), ts[j]);
            }
        }
    });
    acc.finish()
}

/// Fills `out` with every particle's sums, in parallel chunks; returns the saturations.
pub fn neighbour_sums<N: Real>(
    ps: &Particles<N>,
    near: &impl Neighbours<N>,
    k: &ParticleP<N>,
    want: Wanted,
    out: &mut Sums<N>,
) -> u64 {
    let n = ps.len();
    out.heat.resize(n, N::ZERO);
    out.fx.resize(n, N::ZERO);
    out.fy.resize(n, N::ZERO);
    out.heat
        .par_chunks_mut(CHUNK)
        .zip(out.fx.par_chunks_mut(CHUNK))
        .zip(out.fy.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((h, fx), fy))| {
            sat::measure(|| {
                for o in 0..h.len() {
                    let i = c * CHUNK + o;
                    let r = sums_for(ps, k, want, i, near);
                    h[o] = r.0;
                    fx[o] = r.1;
                    fy[o] = r.2;
                }
            })
            .1
        })
        .sum()
}

/// Positions and temperatures copied into the grid's cell order, so that a particle's
/// neighbours sit next to each other in memory (the sums are exact, so the order of the
/// terms cannot change a bit).
#[derive(Clone, Debug, Default)]
pub struct Sorted<N: Real> {
    pub x: Vec<N>,
    pub y: Vec<N>,
    pub temp: Vec<N>,
    pub out: Sums<N>,
}

impl<N: Real> Sorted<N> {
    pub fn new() -> Self {
        Sorted {
            x: Vec::new(),
            y: Vec::new(),
            temp: Vec::new(),
            out: Sums::new(),
        }
    }
}

/// The sums of every particle over the grid, computed in cell order and written back in
/// particle order; equal bit for bit to [`neighbour_sums`] over the grid.
pub fn grid_sums<N: Real>(
    ps: &Particles<N>,
    grid: &Grid<N>,
    k: &ParticleP<N>,
    want: Wanted,
    sorted: &mut Sorted<N>,
    out: &mut Sums<N>,
) -> u64 {
    let order = grid.order();
    let n = order.len();
    sorted.x.clear();
    sorted.y.clear();
    sorted.temp.clear();
    for &i in order {
        sorted.x.push(ps.x[i as usize]);
        sorted.y.push(ps.y[i as usize]);
        sorted.temp.push(ps.temp[i as usize]);
    }
    let cols = (&sorted.x[..], &sorted.y[..], &sorted.temp[..]);
    let s = &mut sorted.out;
    s.heat.resize(n, N::ZERO);
    s.fx.resize(n, N::ZERO);
    s.fy.resize(n, N::ZERO);
    let sats: u64 = s
        .heat
        .par_chunks_mut(CHUNK)
        .zip(s.fx.par_chunks_mut(CHUNK))
        .zip(s.fy.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, ((h, fx), fy))| {
            sat::measure(|| {
                for o in 0..h.len() {
                    let kpos = c * CHUNK + o;
                    let r = sorted_sums_for(cols, grid, k, want, kpos);
                    h[o] = r.0;
                    fx[o] = r.1;
                    fy[o] = r.2;
                }
            })
            .1
        })
        .sum();
    out.heat.resize(n, N::ZERO);
    out.fx.resize(n, N::ZERO);
    out.fy.resize(n, N::ZERO);
    for (kpos, &i) in order.iter().enumerate() {
        out.heat[i as usize] = s.heat[kpos];
        out.fx[i as usize] = s.fx[kpos];
        out.fy[i as usize] = s.fy[kpos];
    }
    sats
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
        let s = scaled_dist2(ps.x[j].sub(px), ps.y[j].sub(py), k.inv_d2);
        if s < N::ONE {
            h = N::acc_add(h, k.tables.bell(s).mul(ps.temp[j]));
        }
    });
    N::acc_finish(h)
}
