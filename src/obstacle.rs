//! Obstacles (boxes and circles) and the elastic collisions of particles and vortex centres
//! with them (SPEC 2.6 and 3.4).
//!
//! A point that ends a step strictly inside an obstacle is mirrored across the nearest
//! surface (its penetration reflected, as in an elastic bounce), and the normal component of
//! its velocity, if it has one, is reversed when it points inwards. If the mirrored point is
//! still inside some obstacle (overlapping obstacles, or a penetration deeper than the
//! obstacle is thick), it is put on the nearest surface instead, and after a few rounds, back
//! where it was at the start of the step; a point that started inside (a source inside an
//! obstacle) and cannot get out is reported as trapped, and its owner removes it.

use crate::num::Real;
use crate::scene::params::Shape;

/// Strictly inside (the surface itself is outside).
#[inline]
pub fn inside<N: Real>(s: &Shape<N>, x: N, y: N) -> bool {
    match *s {
        Shape::Box { x0, y0, x1, y1 } => x > x0 && x < x1 && y > y0 && y < y1,
        Shape::Circle {
            x: cx, y: cy, r2, ..
        } => {
            let dx = x.sub(cx);
            let dy = y.sub(cy);
            dx.mul(dx).add(dy.mul(dy)) < r2
        }
    }
}

pub fn inside_any<N: Real>(shapes: &[Shape<N>], x: N, y: N) -> bool {
    shapes.iter().any(|s| inside(s, x, y))
}

/// The outward normal (unit, axis-aligned for boxes) and the penetration depth at a point
/// inside `s`.
fn normal_depth<N: Real>(s: &Shape<N>, x: N, y: N) -> (N, N, N) {
    let one = N::ONE;
    let z = N::ZERO;
    match *s {
        Shape::Box { x0, y0, x1, y1 } => {
            let cands = [
                (x.sub(x0), one.neg(), z),
                (x1.sub(x), one, z),
                (y.sub(y0), z, one.neg()),
                (y1.sub(y), z, one),
            ];
            let mut best = cands[0];
            for c in &cands[1..] {
                if c.0 < best.0 {
                    best = *c;
                }
            }
            (best.1, best.2, best.0)
        }
        Shape::Circle {
            x: cx, y: cy, r, ..
        } => {
            let dx = x.sub(cx);
            let dy = y.sub(cy);
            let d = dx.mul(dx).add(dy.mul(dy)).sqrt();
            if d.is_zero() {
                (z, one, r) // at the centre: out through the top
            } else {
                (dx.div(d), dy.div(d), r.sub(d))
            }
        }
    }
}

/// Moves the point to the surface of `s` along the normal, plus `extra` beyond it.
fn push_out<N: Real>(s: &Shape<N>, x: &mut N, y: &mut N, extra: N) -> (N, N) {
    let (nx, ny, depth) = normal_depth(s, *x, *y);
    let dist = depth.add(extra);
    match *s {
        Shape::Box { x0, y0, x1, y1 } => {
            // Exactly on the face, then `extra` further: no rounding can leave it inside.
            if nx < N::ZERO {
                *x = x0.sub(extra);
            } else if nx > N::ZERO {
                *x = x1.add(extra);
            } else if ny < N::ZERO {
                *y = y0.sub(extra);
            } else {
                *y = y1.add(extra);
            }
        }
        Shape::Circle { .. } => {
            *x = x.add(nx.mul(dist));
            *y = y.add(ny.mul(dist));
            // Rounding of the normal can leave it a unit inside: step outwards by units.
            let unit = |n: N| {
                if n > N::ZERO {
                    N::EPS
                } else if n < N::ZERO {
                    N::EPS.neg()
                } else {
                    N::ZERO
                }
            };
            let (ux, uy) = (unit(nx), unit(ny));
            let mut k = 0;
            while inside(s, *x, *y) && k < 64 {
                *x = x.add(ux);
                *y = y.add(uy);
                k += 1;
            }
        }
    }
    (nx, ny)
}

/// Resolves a point against all obstacles. `prev` is where it was at the start of the step.
/// Returns false if the point is trapped inside.
pub fn collide<N: Real>(
    shapes: &[Shape<N>],
    x: &mut N,
    y: &mut N,
    mut v: Option<(&mut N, &mut N)>,
    prev: (N, N),
) -> bool {
    for round in 0..4 {
        let Some(s) = shapes.iter().find(|s| inside(s, *x, *y)) else {
            return true;
        };
        // Mirror: the penetration depth again beyond the surface (elastic); later rounds only
        // reach the surface.
        let depth = normal_depth(s, *x, *y).2;
        let extra = if round == 0 { depth } else { N::EPS };
        let (nx, ny) = push_out(s, x, y, extra);
        if let Some((vx, vy)) = v.as_mut() {
            let vn = vx.mul(nx).add(vy.mul(ny));
            if vn < N::ZERO {
                let two = vn.mul_ratio(2, 1);
                **vx = vx.sub(two.mul(nx));
                **vy = vy.sub(two.mul(ny));
            }
        }
    }
    if !inside_any(shapes, *x, *y) {
        return true;
    }
    if !inside_any(shapes, prev.0, prev.1) {
        *x = prev.0;
        *y = prev.1;
        if let Some((vx, vy)) = v.as_mut() {
            **vx = N::ZERO;
            **vy = N::ZERO;
        }
        return true;
    }
    false
}
