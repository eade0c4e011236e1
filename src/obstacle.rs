//! Obstacles (boxes and circles, static or moving along paths) and the elastic collisions of
//! particles and vortex centres with them (docs/method.md §2.7, §3.7 and §7).
//!
//! Collisions are resolved in the obstacle's frame, where the obstacle stands still and the
//! point moves from `prev - c_old` to `p - c_new`:
//!
//! - a point that ends strictly inside is mirrored across the nearest surface (its
//!   penetration reflected, as in an elastic bounce);
//! - a point that crossed the obstacle within the step (a fast point, or a fast obstacle
//!   sweeping over it: no tunnelling) is reflected at the surface where it entered;
//! - in both cases the velocity relative to the obstacle's is reflected (an obstacle of
//!   infinite mass: the point takes the obstacle's velocity into account, the obstacle is
//!   not affected).
//!
//! If the result is still inside some obstacle (overlapping obstacles, or a unit of rounding
//! on a circle's normal), a few more rounds push it to the nearest surface; a point that
//! cannot get out goes back where it started the step, and if that is inside too it is
//! reported as trapped and its owner removes it.

use crate::input::{Check, Conv, Convert, Rect, SceneError, Tab, Val};
use crate::num::Real;
use crate::path;

/// An obstacle's body as the scene gives it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum Body<V> {
    Box(Rect<V>),
    Circle { x: V, y: V, radius: V },
}

impl Convert for Body<Val> {
    type In<N: Real> = Body<N>;
    fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<Body<N>, SceneError> {
        Ok(match self {
            Body::Box(r) => Body::Box(r.convert(cv)?),
            Body::Circle { x, y, radius } => Body::Circle {
                x: x.convert(cv)?,
                y: y.convert(cv)?,
                radius: radius.convert(cv)?,
            },
        })
    }
}

crate::section! {
    /// `[[obstacle]]`: a box or a circle, static or moving along a path (paper §5).
    pub struct Obstacle<V> {
        pub body: Body<V>,
        /// Keyframes (step, x, y) of its centre (empty: it does not move).
        pub path: Vec<(u64, V, V)>,
    }
}

impl Obstacle<Val> {
    pub fn load(t: &Tab, dt: &Val) -> Result<Self, SceneError> {
        let (shape, at) = t.str("shape")?;
        let body = match shape.as_str() {
            "box" => Body::Box(t.rect()?),
            "circle" => Body::Circle {
                x: t.num("x", Check::Any)?,
                y: t.num("y", Check::Any)?,
                radius: t.num("radius", Check::Positive)?,
            },
            other => {
                let msg = format!("unknown obstacle shape `{other}` (box or circle)");
                return Err(t.doc().err_at(at, &t.key("shape"), msg));
            }
        };
        Ok(Obstacle {
            body,
            path: t.keyframes("path", ("x", "y"), dt, Check::Any)?,
        })
    }
}

/// An obstacle's shape in the run's format, where it starts (with r² for a circle).
#[derive(Clone, Copy, Debug)]
pub enum Shape<N: Real> {
    Box { x0: N, y0: N, x1: N, y1: N },
    Circle { x: N, y: N, r: N, r2: N },
}

impl<N: Real> Shape<N> {
    /// The shape in the run's format; a circle's r² from its exact radius, rounded once.
    pub fn derive(e: &Body<Val>, cv: &Conv) -> Result<Shape<N>, SceneError> {
        Ok(match e {
            Body::Box(r) => {
                let r: Rect<N> = r.convert(cv)?;
                Shape::Box {
                    x0: r.x_min,
                    y0: r.y_min,
                    x1: r.x_max,
                    y1: r.y_max,
                }
            }
            Body::Circle { x, y, radius } => Shape::Circle {
                x: x.convert(cv)?,
                y: y.convert(cv)?,
                r: radius.convert(cv)?,
                r2: cv.derive(
                    "radius2",
                    "radius * radius",
                    &[radius],
                    radius.exact() * radius.exact(),
                )?,
            },
        })
    }
}

/// Strictly inside (the surface itself is outside).
#[inline]
pub fn inside<N: Real>(s: &Shape<N>, x: N, y: N) -> bool {
    match *s {
        Shape::Box { x0, y0, x1, y1 } => x > x0 && x < x1 && y > y0 && y < y1,
        Shape::Circle {
            x: cx,
            y: cy,
            r,
            r2,
        } => {
            let dx = x.sub(cx);
            let dy = y.sub(cy);
            // The bounding square first, as `entry` has it: far points never reach the
            // squares, which would saturate (I16F16: beyond 181 units).
            if dx.abs() >= r || dy.abs() >= r {
                return false;
            }
            dx.mul(dx).add(dy.mul(dy)) < r2
        }
    }
}

pub fn inside_any<N: Real>(shapes: &[Shape<N>], x: N, y: N) -> bool {
    shapes.iter().any(|s| inside(s, x, y))
}

/// The centre of a shape.
pub fn centre<N: Real>(s: &Shape<N>) -> (N, N) {
    match *s {
        Shape::Box { x0, y0, x1, y1 } => (x0.add(x1).mul_ratio(1, 2), y0.add(y1).mul_ratio(1, 2)),
        Shape::Circle { x, y, .. } => (x, y),
    }
}

/// The shape with its centre moved to the path's position at `step` (itself without a path).
pub fn shape_at<N: Real>(s: &Shape<N>, keys: &[(u64, N, N)], step: u64) -> Shape<N> {
    let Some((x, y)) = path::at(keys, step) else {
        return *s;
    };
    let (cx, cy) = centre(s);
    let (dx, dy) = (x.sub(cx), y.sub(cy));
    match *s {
        Shape::Box { x0, y0, x1, y1 } => Shape::Box {
            x0: x0.add(dx),
            y0: y0.add(dy),
            x1: x1.add(dx),
            y1: y1.add(dy),
        },
        Shape::Circle { r, r2, .. } => Shape::Circle { x, y, r, r2 },
    }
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

/// Moves the point along the outward normal to `dist` beyond the surface.
fn push_out<N: Real>(s: &Shape<N>, x: &mut N, y: &mut N, extra: N) -> (N, N) {
    let (nx, ny, depth) = normal_depth(s, *x, *y);
    match *s {
        Shape::Box { x0, y0, x1, y1 } => {
            // Exactly on the face, then `extra` further: no rounding can leave it inside.
            if nx < N::ZERO {
                *x = x0.sub(extra);
            } else if nx > N::ZERO {
                *x = x1.add(extra);
            } else if ny == N::ONE.neg() {
                *y = y0.sub(extra);
            } else {
                *y = y1.add(extra);
            }
        }
        Shape::Circle { .. } => {
            // Rounding of the normal can leave the point a unit inside: `collide`'s next
            // round pushes it again, by the depth left and a unit more.
            let dist = depth.add(extra);
            *x = x.add(nx.mul(dist));
            *y = y.add(ny.mul(dist));
        }
    }
    (nx, ny)
}

/// num / den where the quotient lies in [-2, 2], else ±2 (a value outside [0, 1] that costs
/// no division and cannot saturate).
fn ratio<N: Real>(num: N, den: N) -> N {
    let two = N::from_int(2);
    if num.abs() <= den.abs().mul(two) {
        num.div(den)
    } else if num.is_negative() != den.is_negative() {
        two.neg()
    } else {
        two
    }
}

/// Where the segment a -> b (in the frame of `s`, centred on the origin) first enters the
/// shape, for a start strictly outside: (t, normal), with t in [0, 1).
fn entry<N: Real>(s: &Shape<N>, a: (N, N), b: (N, N)) -> Option<(N, N, N)> {
    let (dx, dy) = (b.0.sub(a.0), b.1.sub(a.1));
    match *s {
        Shape::Box { x0, y0, x1, y1 } => {
            let (hx, hy) = (x1.sub(x0).mul_ratio(1, 2), y1.sub(y0).mul_ratio(1, 2));
            // Bounding boxes first: most stop here, and none that enters after t = 1 passes;
            // nor does a path in the plane of a face, or beyond it, that does not cross it.
            if a.0.max(b.0) <= hx.neg()
                || a.0.min(b.0) >= hx
                || a.1.max(b.1) <= hy.neg()
                || a.1.min(b.1) >= hy
            {
                return None;
            }
            let slab = |p: N, d: N, h: N| -> (N, N) {
                if d.is_zero() {
                    // Strictly inside the slab all the way: the bounds check saw to that.
                    return (N::from_int(-2), N::from_int(2));
                }
                let t1 = ratio(h.neg().sub(p), d);
                let t2 = ratio(h.sub(p), d);
                (t1.min(t2), t1.max(t2))
            };
            let (ex, xx) = slab(a.0, dx, hx);
            let (ey, xy) = slab(a.1, dy, hy);
            let (t_in, t_out) = (ex.max(ey), xx.min(xy));
            if t_in >= t_out || t_in < N::ZERO {
                return None;
            }
            // The face entered opposes the motion across it, which is not 0: a slab with
            // d = 0 gives -2, and t_in < 0 was turned away.
            let against = |d: N| {
                if d.is_negative() {
                    N::ONE
                } else {
                    N::ONE.neg()
                }
            };
            Some(if ex >= ey {
                (t_in, against(dx), N::ZERO)
            } else {
                (t_in, N::ZERO, against(dy))
            })
        }
        Shape::Circle { r, r2, .. } => {
            // Bounding boxes first: besides being quick, they keep far points from the squares
            // below, which would saturate (I16F16: beyond 181 units).
            if a.0.max(b.0) <= r.neg()
                || a.0.min(b.0) >= r
                || a.1.max(b.1) <= r.neg()
                || a.1.min(b.1) >= r
            {
                return None;
            }
            let aa = dx.mul(dx).add(dy.mul(dy));
            if aa.is_zero() {
                return None;
            }
            let half_b = a.0.mul(dx).add(a.1.mul(dy));
            let c = a.0.mul(a.0).add(a.1.mul(a.1)).sub(r2);
            let disc = half_b.mul(half_b).sub(aa.mul(c));
            if disc <= N::ZERO || half_b >= N::ZERO {
                return None; // misses, or moving away
            }
            let t = ratio(half_b.neg().sub(disc.sqrt()), aa);
            // A path that ends on the circle has not entered it: its surface is outside.
            if t < N::ZERO || t >= N::ONE {
                return None;
            }
            let (ex, ey) = (a.0.add(dx.mul(t)), a.1.add(dy.mul(t)));
            let d = ex.mul(ex).add(ey.mul(ey)).sqrt();
            if d.is_zero() {
                return None;
            }
            Some((t, ex.div(d), ey.div(d)))
        }
    }
}

/// The first obstacle the point's path enters within the step, in each obstacle's frame
/// (from `prev - c_old` to `p - c_new`), for a point that started outside it:
/// (t, obstacle, normal).
fn first_entry<N: Real>(
    old: &[Shape<N>],
    new: &[Shape<N>],
    p: (N, N),
    prev: (N, N),
) -> Option<(N, usize, N, N)> {
    let mut first: Option<(N, usize, N, N)> = None;
    for k in 0..new.len() {
        if inside(&old[k], prev.0, prev.1) {
            continue;
        }
        let (co, cn) = (centre(&old[k]), centre(&new[k]));
        let a = (prev.0.sub(co.0), prev.1.sub(co.1));
        let b = (p.0.sub(cn.0), p.1.sub(cn.1));
        // The shape centred on the origin: the obstacle's own frame.
        let local = shape_at(&new[k], &[(0, N::ZERO, N::ZERO)], 0);
        if let Some((t, nx, ny)) = entry(&local, a, b) {
            if first.is_none_or(|f| t < f.0) {
                first = Some((t, k, nx, ny));
            }
        }
    }
    first
}

/// Reflects the velocity's component along n when it points into the obstacle, relative to
/// the obstacle's velocity u.
fn reflect<N: Real>(v: &mut Option<(&mut N, &mut N)>, nx: N, ny: N, u: (N, N)) {
    if let Some((vx, vy)) = v.as_mut() {
        let (rx, ry) = (vx.sub(u.0), vy.sub(u.1));
        let vn = rx.mul(nx).add(ry.mul(ny));
        if vn < N::ZERO {
            let two = vn.mul_ratio(2, 1);
            **vx = rx.sub(two.mul(nx)).add(u.0);
            **vy = ry.sub(two.mul(ny)).add(u.1);
        }
    }
}

/// Resolves a point against all obstacles, which moved from `old` to `new` this step (the
/// same slice for static ones). `prev` is where the point was at the start of the step.
/// Returns false if the point is trapped inside.
#[allow(clippy::too_many_arguments)]
pub fn collide<N: Real>(
    old: &[Shape<N>],
    new: &[Shape<N>],
    x: &mut N,
    y: &mut N,
    mut v: Option<(&mut N, &mut N)>,
    prev: (N, N),
    dt: N,
) -> bool {
    let velocity = |k: usize| -> (N, N) {
        let (a, b) = (centre(&old[k]), centre(&new[k]));
        if a == b {
            (N::ZERO, N::ZERO)
        } else {
            (b.0.sub(a.0).div(dt), b.1.sub(a.1).div(dt))
        }
    };
    for round in 0..4 {
        // First the path in each obstacle's frame: where did the point enter it? This decides
        // the side for a point that ends inside a moving obstacle, and catches one that
        // crossed it within the step.
        if round == 0 {
            if let Some((t, k, nx, ny)) = first_entry(old, new, (*x, *y), prev) {
                let (co, cn) = (centre(&old[k]), centre(&new[k]));
                let a = (prev.0.sub(co.0), prev.1.sub(co.1));
                let b = (x.sub(cn.0), y.sub(cn.1));
                let e = (a.0.add(b.0.sub(a.0).mul(t)), a.1.add(b.1.sub(a.1).mul(t)));
                // Reflect what is left of the path at the entry point.
                let r = (b.0.sub(e.0), b.1.sub(e.1));
                let rn = r.0.mul(nx).add(r.1.mul(ny)).mul_ratio(2, 1);
                *x = cn.0.add(e.0).add(r.0.sub(rn.mul(nx)));
                *y = cn.1.add(e.1).add(r.1.sub(rn.mul(ny)));
                reflect(&mut v, nx, ny, velocity(k));
                continue;
            }
        }
        let Some(k) = new.iter().position(|s| inside(s, *x, *y)) else {
            return true;
        };
        // Mirror through the nearest surface: the penetration depth again beyond it; later
        // rounds only reach the surface.
        let s = &new[k];
        let depth = normal_depth(s, *x, *y).2;
        let extra = if round == 0 { depth } else { N::EPS };
        let (nx, ny) = push_out(s, x, y, extra);
        reflect(&mut v, nx, ny, velocity(k));
    }
    if !inside_any(new, *x, *y) {
        return true;
    }
    if !inside_any(new, prev.0, prev.1) {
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
