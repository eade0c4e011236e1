//! Particles and vortex centres against a region's solid cells (docs/method.md §4.3: solid before and
//! while burning). A point inside a solid cell is mirrored out through the nearest exposed
//! side of that cell (elastic, as with obstacles), and its velocity relative to the moving
//! region's material point is reflected. A point with no way out (a cell solid on all four
//! sides, reached in one step) goes back where it started the step, or is trapped.

use super::geometry::Pose;
use super::{FuelP, FuelState, NONE};
use crate::num::Real;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hit {
    Clear,
    /// It hit this node (and is now outside it).
    Cell(u32),
    /// Inside with no way out.
    Trapped,
}

/// Whether a world point is strictly inside a solid cell of the region in `pose`.
pub fn inside<N: Real>(p: &FuelP<N>, s: &FuelState<N>, pose: &Pose<N>, x: N, y: N) -> bool {
    let (gx, gy) = pose.to_grid(p.g_ref, x, y);
    s.solid(p, p.cell_at(gx, gy))
}

#[allow(clippy::too_many_arguments)]
pub fn collide<N: Real>(
    p: &FuelP<N>,
    s: &FuelState<N>,
    old: &Pose<N>,
    new: &Pose<N>,
    x: &mut N,
    y: &mut N,
    v: Option<(&mut N, &mut N)>,
    prev: (N, N),
    dt: N,
) -> Hit {
    let (gx, gy) = new.to_grid(p.g_ref, *x, *y);
    let i = p.cell_at(gx, gy);
    if !s.solid(p, i) {
        return Hit::Clear;
    }
    let (cx, cy) = p.corner(i as usize);
    let l = p.l;
    let depth = [gx.sub(cx), cx.add(l).sub(gx), gy.sub(cy), cy.add(l).sub(gy)];
    let mut best: Option<usize> = None;
    for d in 0..4 {
        if !s.solid(p, p.nbr[i as usize][d]) && best.is_none_or(|b| depth[d] < depth[b]) {
            best = Some(d);
        }
    }
    let Some(d) = best else {
        if !inside(p, s, new, prev.0, prev.1) {
            *x = prev.0;
            *y = prev.1;
            return Hit::Cell(i);
        }
        return Hit::Trapped;
    };
    // Mirror through side d; if that lands in another solid cell, stop just outside the side.
    let face = [cx, cx.add(l), cy, cy.add(l)][d];
    let out = [N::ONE.neg(), N::ONE, N::ONE.neg(), N::ONE][d];
    let eps = N::EPS.mul_ratio(4, 1).max(l.mul_ratio(1, 1 << 12));
    let mirrored = face.add(out.mul(depth[d].max(eps)));
    let (mut nx, mut ny) = if d < 2 {
        (mirrored, gy)
    } else {
        (gx, mirrored)
    };
    if s.solid(p, p.cell_at(nx, ny)) {
        let onto = face.add(out.mul(eps));
        if d < 2 {
            nx = onto
        } else {
            ny = onto
        }
    }
    let (wx, wy) = new.to_world(p.g_ref, nx, ny);
    *x = wx;
    *y = wy;
    if let Some((vx, vy)) = v {
        // The region's velocity at the material point g (zero for a region at rest).
        let (ux, uy) = if old == new {
            (N::ZERO, N::ZERO)
        } else {
            let (ax, ay) = old.to_world(p.g_ref, gx, gy);
            let (bx, by) = new.to_world(p.g_ref, gx, gy);
            (bx.sub(ax).div(dt), by.sub(ay).div(dt))
        };
        let (mut a, mut b) = new.unrotate(vx.sub(ux), vy.sub(uy));
        match d {
            0 if a > N::ZERO => a = a.neg(),
            1 if a < N::ZERO => a = a.neg(),
            2 if b > N::ZERO => b = b.neg(),
            3 if b < N::ZERO => b = b.neg(),
            _ => {}
        }
        let (rx, ry) = new.rotate(a, b);
        *vx = rx.add(ux);
        *vy = ry.add(uy);
    }
    let _ = NONE;
    Hit::Cell(i)
}
