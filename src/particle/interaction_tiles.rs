//! The neighbour sums by tiles, on AVX-512 (eight lanes) and AVX2 (four), where nothing can
//! saturate: a few particles of one row of cells side by side in the vector lanes, every candidate of the rows below, of and above
//! theirs within a cell's width of them in x broadcast to all the lanes, and each pair's
//! directed terms (those of the scalar rules, `neighbour_sums`) added into the lane of its
//! particle. Each pair is computed from both ends, twice the arithmetic of the half blocks
//! (`interaction::grid_sums`), but a lane's sums are its particle's whole sums: no term goes
//! to a second particle, so there are no windows to merge and no sums across lanes, and the
//! per-particle work of the half blocks (a kernel call per run, cursors per particle, the
//! lanes of partly used groups) becomes per-tile work. Measured on campfire_100k when they
//! came (one thread): 0.79 of the half blocks' time on AVX-512 and about 0.83 on AVX2;
//! cheaper since (benches/README.md has each change).
//!
//! Which candidates: a row of cells is sorted by x (`Grid::row_block`), so the candidates
//! of a tile within w (a cell's width) of its first and last particle in x are one run per
//! row, found by cursors that only move right along the row. A candidate beyond w of a
//! particle in x adds exact zeros (`interaction::trim_width`, whose condition the caller
//! checks), so a tile's window may hold such candidates for some of its lanes; its span is
//! kept within w, so every candidate lies within two cells of each particle in x and in y,
//! where s cannot saturate (`trim_width` again). The sums are exact integers: the order of
//! the terms changes no bit.

use super::interaction_avx512::{Consts, Tile};
use crate::grid::Grid;
use crate::num::Real;
use rayon::prelude::*;

/// Positions per parallel task (as the half blocks' chunks).
const CHUNK: usize = super::interaction::CHUNK;

/// The raw sums (heat, fx, fy) of every position in cell order into `total`, which must
/// hold one entry per position. `w` is the raw cell width of `trim_width`.
pub(super) fn tile_sums<N: Real>(v: &Consts, grid: &Grid<N>, w: i64, total: &mut [[N::Acc; 3]]) {
    let l = N::LANES.expect("vector kernels run only on formats with lanes");
    // A task per chunk, as in the field pass (`step::passes::field_in_cells`): a row's
    // density sets a chunk's cost.
    total
        .par_chunks_mut(CHUNK)
        .enumerate()
        .with_max_len(1)
        .for_each(|(c, out)| {
            let a = c * CHUNK;
            let mut p = a;
            while p < a + out.len() {
                // The tiles of one row, up to the chunk's end.
                let row = grid.row_block(grid.row_of(grid.cell_at(p)));
                let end = row[1].1.min(a + out.len());
                let mut cursors = Cursors::new(row);
                while p < end {
                    let t = next_tile(v, &mut cursors, p, end, w);
                    let sums = v.tile(&t);
                    for (k, o) in out[p - a..p - a + t.len].iter_mut().enumerate() {
                        *o = [0, 1, 2].map(|q| (l.acc_from_raw)(sums[q][k]));
                    }
                    p += t.len;
                }
            }
        });
}

/// The tile from position p (at most the kernel's width, up to `end`, spanning at most w in
/// x) and its candidates.
fn next_tile(v: &Consts, cursors: &mut Cursors, p: usize, end: usize, w: i64) -> Tile {
    let x = |j: usize| v.xs[j] as i64;
    let mut len = 1;
    while len < v.tile_width() && p + len < end && x(p + len) - x(p) <= w {
        len += 1;
    }
    let [below, own, above] = cursors.window(v.xs, x(p) - w, x(p + len - 1) + w);
    // The own row's window holds the tile: its pairs with the tile's own particles skip
    // the particle itself (the kernel's last run).
    Tile {
        t0: p,
        len,
        runs: [below, above, (own.0, p), (p + len, own.1)],
    }
}

/// Per row below, of and above the tiles': the window of positions whose x lies within
/// [lo, hi], for bounds that only grow along a row.
struct Cursors {
    ends: [usize; 3],
    lo: [usize; 3],
    hi: [usize; 3],
}

impl Cursors {
    fn new(rows: [(usize, usize); 3]) -> Self {
        let starts = rows.map(|r| r.0);
        Cursors {
            ends: rows.map(|r| r.1),
            lo: starts,
            hi: starts,
        }
    }

    fn window(&mut self, xs: &[i32], lo: i64, hi: i64) -> [(usize, usize); 3] {
        for r in 0..3 {
            let end = self.ends[r];
            self.lo[r] = skip_at_most(xs, self.lo[r], end, lo.saturating_sub(1));
            self.hi[r] = skip_at_most(xs, self.hi[r].max(self.lo[r]), end, hi);
        }
        [0, 1, 2].map(|r| (self.lo[r], self.hi[r]))
    }
}

/// The first position from `at` up to `end` whose x exceeds `bound` (the positions at..end
/// are sorted, so those at most `bound` are a prefix): eight positions a test, counted
/// without a branch (a cursor moves about seven positions a tile, and a branch per position
/// missed at each stop). The bound is brought into i32 first, so the eight tests are two
/// four-lane compares (SSE2) and a mask on the raw x (compared as i64, each x was widened on its own: about 50
/// instructions a test, by callgrind): a bound below every i32 holds for no x, one above
/// every i32 is `i32::MAX`, which every x is at most.
#[inline]
fn skip_at_most(xs: &[i32], mut at: usize, end: usize, bound: i64) -> usize {
    let Ok(b) = i32::try_from(bound.min(i32::MAX as i64)) else {
        return at;
    };
    while at + 8 <= end {
        let n = xs[at..at + 8].iter().filter(|&&x| x <= b).count();
        at += n;
        if n < 8 {
            return at;
        }
    }
    while at < end && xs[at] <= b {
        at += 1;
    }
    at
}

#[cfg(test)]
mod tests {
    use super::skip_at_most;
    use crate::rng::Stream;

    /// `skip_at_most` is the plain scan for the first x above the bound, from every start,
    /// for bounds inside, at and beyond the ends of i32 (where the bound is clamped).
    #[test]
    fn cursors_stop_at_the_first_x_above_the_bound() {
        let mut rng = Stream::new(7, 11);
        for len in [0usize, 1, 7, 8, 9, 16, 23, 40] {
            let mut xs: Vec<i32> = (0..len).map(|_| rng.below(64) as i32 - 32).collect();
            if len > 2 {
                (xs[0], xs[len - 1]) = (i32::MIN, i32::MAX);
            }
            xs.sort_unstable();
            let mut bounds: Vec<i64> = (-34..34).collect();
            let (min, max) = (i32::MIN as i64, i32::MAX as i64);
            bounds.extend([
                min - 1,
                min,
                min + 1,
                max - 1,
                max,
                max + 1,
                i64::MIN,
                i64::MAX,
            ]);
            for at in 0..=len {
                for &b in &bounds {
                    let want = (at..len).find(|&k| xs[k] as i64 > b).unwrap_or(len);
                    assert_eq!(skip_at_most(&xs, at, len, b), want, "{xs:?} from {at}, {b}");
                }
            }
        }
    }
}
