//! Where a region's cells are: the pose that maps grid coordinates to the world, and the
//! cell under a point.
//!
//! Grid coordinates g have cell (ix, iy) on [ix L, (ix+1) L] x [iy L, (iy+1) L]. The world
//! point is `P + R(θ) (g - G)` with G the grid's centre and P its world position.

use super::{FuelP, NONE};
use crate::num::Real;
use crate::path;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose<N: Real> {
    pub x: N,
    pub y: N,
    pub cos: N,
    pub sin: N,
}

pub fn pose_on_path<N: Real>(keys: &[(u64, N, N, N)], step: u64) -> Pose<N> {
    let (x, y, a) = path::at3(keys, step).unwrap_or((N::ZERO, N::ZERO, N::ZERO));
    let (sin, cos) = a.sin_cos();
    Pose { x, y, cos, sin }
}

impl<N: Real> Pose<N> {
    /// A direction in grid axes, in the world.
    #[inline]
    pub fn rotate(&self, dx: N, dy: N) -> (N, N) {
        (
            self.cos.mul(dx).sub(self.sin.mul(dy)),
            self.sin.mul(dx).add(self.cos.mul(dy)),
        )
    }

    /// A world direction, in grid axes.
    #[inline]
    pub fn unrotate(&self, dx: N, dy: N) -> (N, N) {
        (
            self.cos.mul(dx).add(self.sin.mul(dy)),
            self.cos.mul(dy).sub(self.sin.mul(dx)),
        )
    }

    #[inline]
    pub fn to_world(&self, g_ref: (N, N), gx: N, gy: N) -> (N, N) {
        let (dx, dy) = self.rotate(gx.sub(g_ref.0), gy.sub(g_ref.1));
        (self.x.add(dx), self.y.add(dy))
    }

    #[inline]
    pub fn to_grid(&self, g_ref: (N, N), px: N, py: N) -> (N, N) {
        let (dx, dy) = self.unrotate(px.sub(self.x), py.sub(self.y));
        (g_ref.0.add(dx), g_ref.1.add(dy))
    }
}

/// The column (or row) k with k L <= g < (k+1) L, exactly.
#[inline]
fn index<N: Real>(g: N, l: N) -> i64 {
    let mut k = g.div(l).floor_i64();
    if g < l.mul_ratio(k, 1) {
        k -= 1;
    } else if g >= l.mul_ratio(k + 1, 1) {
        k += 1;
    }
    k
}

impl<N: Real> FuelP<N> {
    /// The node whose square holds grid point g strictly inside (a point on a grid line is on
    /// a surface, not inside), or NONE.
    pub fn cell_at(&self, gx: N, gy: N) -> u32 {
        let (ix, iy) = (index(gx, self.l), index(gy, self.l));
        if ix < 0 || iy < 0 || ix >= self.nx || iy >= self.ny {
            return NONE;
        }
        if gx == self.l.mul_ratio(ix, 1) || gy == self.l.mul_ratio(iy, 1) {
            return NONE;
        }
        self.lookup[(iy * self.nx + ix) as usize]
    }

    /// The grid coordinates of a node's lower-left corner.
    pub fn corner(&self, i: usize) -> (N, N) {
        let (x, y) = self.cells[i];
        (self.l.mul_ratio(x as i64, 1), self.l.mul_ratio(y as i64, 1))
    }

    /// The world position of a node's centre.
    pub fn centre_world(&self, pose: &Pose<N>, i: usize) -> (N, N) {
        let (x, y) = self.corner(i);
        let h = self.l.mul_ratio(1, 2);
        pose.to_world(self.g_ref, x.add(h), y.add(h))
    }
}

#[cfg(test)]
mod tests {
    use super::index;
    use crate::num::{Real, I16F16, I24F8, I32F32};

    /// A value just above g: g + EPS in the fixed formats; in f64 the first of g + EPS 2^k above
    /// g (a few ulps up, or 2^-52 at 0).
    fn above<N: Real>(g: N) -> N {
        let mut e = N::EPS;
        while g.add(e) == g {
            e = e.add(e);
        }
        g.add(e)
    }

    fn below<N: Real>(g: N) -> N {
        above(g.neg()).neg()
    }

    /// `index` is k with k L <= g < (k+1) L for g on every grid line k L, and just below and
    /// above it, whichever way g / L rounds; returns how often the rounded quotient's floor
    /// was one too high and one too low (the two corrections).
    fn edges<N: Real>(l: N) -> (usize, usize) {
        let (mut high, mut low) = (0, 0);
        for k in -200..200 {
            let line = l.mul_ratio(k, 1);
            for (g, want) in [(line, k), (above(line), k), (below(line), k - 1)] {
                assert_eq!(index(g, l), want, "{}: g = {g:?}, L = {l:?}", N::NAME);
                let floor = g.div(l).floor_i64();
                high += (floor > want) as usize;
                low += (floor < want) as usize;
            }
        }
        (high, low)
    }

    #[test]
    fn cells_are_found_exactly_at_their_edges() {
        let mut fixes = (0, 0);
        let mut add = |(h, l): (usize, usize)| fixes = (fixes.0 + h, fixes.1 + l);
        for (p, q) in [(1, 10), (1, 8), (3, 10), (5, 2), (33, 10), (7, 1)] {
            add(edges(I16F16::ratio(p, q)));
            add(edges(I24F8::ratio(p, q)));
            add(edges(I32F32::ratio(p, q)));
            add(edges(f64::ratio(p, q)));
        }
        // Both corrections were needed somewhere (a quotient rounded up to the next line for
        // cells above 2 in I16F16; f64's quotients either way), so both were tested.
        assert!(fixes.0 > 0 && fixes.1 > 0, "{fixes:?}");
    }
}
