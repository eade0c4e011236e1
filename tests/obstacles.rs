//! Collisions with obstacles (docs/method.md §2.7, §3.7, §7) tested directly on
//! `obstacle::collide`, case by case against the positions and velocities an elastic bounce
//! gives by hand: each face of a box, a circle, a point crossing a box within one step (no
//! tunnelling), a point left inside (mirrored through the nearest surface), a box sweeping
//! over a resting point (the bounce off a moving wall of infinite mass, v' = 2u - v),
//! overlapping obstacles and a point that cannot get out. Where the surface is: outside.

use kaen::num::{Real, I16F16, I32F32};
use kaen::obstacle::{collide, inside, shape_at, Shape};

fn q<N: Real>(x: f64) -> N {
    // Every value below is a multiple of 2^-10: exact in every format.
    N::ratio((x * 1024.0).round() as i64, 1024)
}

fn rect<N: Real>(x0: f64, y0: f64, x1: f64, y1: f64) -> Shape<N> {
    Shape::Box {
        x0: q(x0),
        y0: q(y0),
        x1: q(x1),
        y1: q(y1),
    }
}

fn circle<N: Real>(x: f64, y: f64, r: f64) -> Shape<N> {
    Shape::Circle {
        x: q(x),
        y: q(y),
        r: q(r),
        r2: q(r * r),
    }
}

/// What `collide` makes of a point that moved from `prev` to `p` with velocity `v`, with the
/// obstacles moving from `old` to `new` in a step of 1/64.
struct Outcome {
    free: bool,
    p: (f64, f64),
    v: (f64, f64),
}

fn run<N: Real>(
    old: &[Shape<N>],
    new: &[Shape<N>],
    prev: (f64, f64),
    p: (f64, f64),
    v: (f64, f64),
) -> Outcome {
    let (mut x, mut y) = (q::<N>(p.0), q::<N>(p.1));
    let (mut vx, mut vy) = (q::<N>(v.0), q::<N>(v.1));
    let dt = N::ratio(1, 64);
    let free = collide(
        old,
        new,
        &mut x,
        &mut y,
        Some((&mut vx, &mut vy)),
        (q(prev.0), q(prev.1)),
        dt,
    );
    Outcome {
        free,
        p: (x.to_f64(), y.to_f64()),
        v: (vx.to_f64(), vy.to_f64()),
    }
}

fn near(got: (f64, f64), want: (f64, f64), tol: f64, what: &str) {
    assert!(
        (got.0 - want.0).abs() <= tol && (got.1 - want.1).abs() <= tol,
        "{what}: {got:?}, want {want:?}"
    );
}

/// One tolerance per format: a few units in the last place of the roundings on the path.
fn tol<N: Real>() -> f64 {
    (16.0 * N::EPS.to_f64()).max(1e-12)
}

fn box_faces<N: Real>() {
    let b = [rect::<N>(1.0, 1.0, 2.0, 2.0)];
    let t = tol::<N>();
    // (prev, p, v) -> (p', v'): the path's part beyond the face mirrored, the normal
    // component of v reversed, the tangential kept.
    let cases = [
        (
            (0.5, 1.5),
            (1.25, 1.625),
            (1.0, 0.25),
            (0.75, 1.625),
            (-1.0, 0.25),
        ),
        (
            (2.5, 1.5),
            (1.75, 1.5),
            (-1.0, 0.5),
            (2.25, 1.5),
            (1.0, 0.5),
        ),
        (
            (1.5, 0.5),
            (1.5, 1.125),
            (0.5, 2.0),
            (1.5, 0.875),
            (0.5, -2.0),
        ),
        (
            (1.25, 2.5),
            (1.25, 1.5),
            (0.0, -3.0),
            (1.25, 2.5),
            (0.0, 3.0),
        ),
    ];
    for (prev, p, v, want_p, want_v) in cases {
        let o = run(&b, &b, prev, p, v);
        assert!(o.free);
        near(o.p, want_p, t, &format!("{} box from {prev:?}", N::NAME));
        near(
            o.v,
            want_v,
            t,
            &format!("{} box velocity from {prev:?}", N::NAME),
        );
    }
}

#[test]
fn a_point_bounces_off_each_face_of_a_box() {
    box_faces::<I16F16>();
    box_faces::<I32F32>();
    box_faces::<f64>();
}

fn tunnelling<N: Real>() {
    let b = [rect::<N>(1.0, 1.0, 2.0, 2.0)];
    // From left of the box to right of it in one step: reflected where it entered.
    let o = run(&b, &b, (0.5, 1.5), (2.5, 1.5), (1.0, 0.0));
    assert!(o.free);
    near(o.p, (-0.5, 1.5), tol::<N>(), "crossing");
    near(o.v, (-1.0, 0.0), tol::<N>(), "crossing velocity");
    // Grazing: entering the left face while creeping up through the bottom one's plane,
    // whose far side is a long way off (the slab's exit time is clamped at 2): reflected
    // at the left face where it entered, not pushed out through the bottom.
    let o = run(
        &b,
        &b,
        (0.5, 1.0 - 1.0 / 256.0),
        (1.5, 1.0 + 3.0 / 256.0),
        (1.0, 0.5),
    );
    near(o.p, (0.5, 1.0 + 3.0 / 256.0), tol::<N>(), "grazing");
    near(o.v, (-1.0, 0.5), tol::<N>(), "grazing velocity");
    // The same from above, creeping down through the top face's plane.
    let o = run(
        &b,
        &b,
        (0.5, 2.0 + 1.0 / 256.0),
        (1.5, 2.0 - 3.0 / 256.0),
        (1.0, -0.5),
    );
    near(o.p, (0.5, 2.0 - 3.0 / 256.0), tol::<N>(), "grazing down");
    near(o.v, (-1.0, -0.5), tol::<N>(), "grazing down: velocity");
    // Into the left face while drifting up inside the y range (the y slab's entry lies far
    // behind, its quotient clamped at -2), three quarters across: reflected at the left
    // face, not pushed out through the nearer right one.
    let o = run(
        &b,
        &b,
        (0.5, 1.5),
        (1.75, 1.5 + 1.0 / 64.0),
        (1.0, 0.015625),
    );
    near(o.p, (0.25, 1.5 + 1.0 / 64.0), tol::<N>(), "drifting");
    near(o.v, (-1.0, 0.015625), tol::<N>(), "drifting: velocity");
    // Past a corner: inside the box's x range only after leaving its y range.
    let o = run(&b, &b, (0.5, 1.75), (1.25, 2.5), (1.0, 1.0));
    near(o.p, (1.25, 2.5), 0.0, "past the corner");
    near(o.v, (1.0, 1.0), 0.0, "past the corner: velocity");
    // From a point on the left face into the box, three quarters across: reflected at
    // that face (where it entered), not pushed out through the nearer right face.
    let o = run(&b, &b, (1.0, 1.5), (1.75, 1.5), (1.0, 0.0));
    near(o.p, (0.25, 1.5), tol::<N>(), "from the face");
    near(o.v, (-1.0, 0.0), tol::<N>(), "from the face: velocity");
    // Straight at a face from each side, stopping short of it: left alone.
    for (prev, p) in [
        ((0.25, 1.5), (0.75, 1.5)),
        ((2.75, 1.5), (2.25, 1.5)),
        ((1.5, 0.25), (1.5, 0.75)),
        ((1.5, 2.75), (1.5, 2.25)),
    ] {
        let o = run(&b, &b, prev, p, (1.0, 1.0));
        near(
            o.p,
            p,
            0.0,
            &format!("{} short of the box, from {prev:?}", N::NAME),
        );
        near(o.v, (1.0, 1.0), 0.0, "short of the box: velocity");
    }
    // A path that passes beside the box is left alone.
    let o = run(&b, &b, (0.5, 2.5), (2.5, 2.25), (1.0, 0.0));
    near(o.p, (2.5, 2.25), 0.0, "passing");
    near(o.v, (1.0, 0.0), 0.0, "passing velocity");
}

#[test]
fn a_point_that_crosses_a_box_within_a_step_does_not_tunnel() {
    tunnelling::<I16F16>();
    tunnelling::<I32F32>();
    tunnelling::<f64>();
}

fn surface<N: Real>() {
    let b = rect::<N>(1.0, 1.0, 2.0, 2.0);
    let c = circle::<N>(2.0, 2.0, 0.5);
    let eps = N::EPS.to_f64().max(1.0 / 1024.0);
    for (x, y) in [(1.0, 1.5), (2.0, 1.5), (1.5, 1.0), (1.5, 2.0), (1.0, 1.0)] {
        assert!(!inside(&b, q(x), q(y)), "({x}, {y}) on the box is outside");
    }
    for (x, y) in [
        (1.0 + eps, 1.5),
        (2.0 - eps, 1.5),
        (1.5, 1.0 + eps),
        (1.5, 2.0 - eps),
    ] {
        assert!(inside(&b, q(x), q(y)), "({x}, {y}) just inside the box");
    }
    for (x, y) in [(2.5, 2.0), (1.5, 2.0), (2.0, 2.5), (2.0, 1.5)] {
        assert!(
            !inside(&c, q(x), q(y)),
            "({x}, {y}) on the circle is outside"
        );
    }
    for (x, y) in [(2.5 - eps, 2.0), (2.0, 1.5 + eps), (2.0, 2.0)] {
        assert!(inside(&c, q(x), q(y)), "({x}, {y}) just inside the circle");
    }
    // Sliding along a face, exactly in its plane: outside all the way.
    for (prev, p) in [((0.5, 2.0), (2.5, 2.0)), ((1.0, 0.5), (1.0, 2.5))] {
        let o = run(&[b], &[b], prev, p, (1.0, 1.0));
        near(o.p, p, 0.0, &format!("along a face to {p:?}"));
        near(o.v, (1.0, 1.0), 0.0, "along a face: velocity");
    }
    // A path that ends exactly on a face stays there.
    let o = run(&[b], &[b], (0.5, 1.5), (1.0, 1.5), (1.0, 0.0));
    near(o.p, (1.0, 1.5), 0.0, "ends on the face");
    near(o.v, (1.0, 0.0), 0.0, "ends on the face: velocity");
    // And one that ends exactly on a circle, radially in each quadrant, at a point of a
    // 3-4-5 triangle off the bounding square (the radius 5/8: t = 1 exactly in every
    // format): it has not entered, its velocity is its own.
    let c = circle::<N>(2.0, 2.0, 0.625);
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (1.0, -1.0), (-1.0, -1.0)] {
        let prev = (2.0 + 0.75 * sx, 2.0 + sy);
        let p = (2.0 + 0.375 * sx, 2.0 + 0.5 * sy);
        let v = (-0.375 * sx, -0.5 * sy);
        let o = run(&[c], &[c], prev, p, v);
        near(o.p, p, 0.0, &format!("ends on the circle at {p:?}"));
        near(
            o.v,
            v,
            0.0,
            &format!("ends on the circle at {p:?}: velocity"),
        );
    }
}

/// Points far from an obstacle (I16F16: squares beyond 181 units saturate) pass it by
/// without one saturation: the bounds check turns them away before any square.
#[test]
fn far_points_pass_an_obstacle_without_saturating() {
    use kaen::num::sat;
    let c = circle::<I16F16>(0.0, 0.0, 1.0);
    let b = rect::<I16F16>(-1.0, -1.0, 1.0, 1.0);
    for shape in [c, b] {
        for (prev, p) in [
            ((-200.0, 0.0), (-199.5, 0.0)),
            ((200.0, 0.0), (199.5, 0.0)),
            ((0.0, -200.0), (0.0, -199.5)),
            ((0.0, 200.0), (0.0, 199.5)),
        ] {
            let (o, count) = sat::isolate(|| run(&[shape], &[shape], prev, p, (-1.0, 1.0)));
            assert!(o.free);
            near(o.p, p, 0.0, &format!("{p:?} passes by"));
            assert_eq!(count, 0, "{p:?}: saturations");
        }
    }
}

#[test]
fn the_surface_of_an_obstacle_is_outside_it() {
    surface::<I16F16>();
    surface::<I32F32>();
    surface::<f64>();
}

fn circle_bounce<N: Real>() {
    let c = [circle::<N>(2.0, 2.0, 0.5)];
    // Straight up into the bottom of the circle: enters at y = 1.5, mirrored below it.
    let o = run(&c, &c, (2.0, 1.0), (2.0, 1.75), (0.0, 1.0));
    // The entry point comes from a rect root: a few more units of the last place.
    let t = 64.0 * tol::<N>();
    near(o.p, (2.0, 1.25), t, &format!("{} circle", N::NAME));
    near(o.v, (0.0, -1.0), t, &format!("{} circle velocity", N::NAME));
    // Sideways into its left side at 45 degrees off the normal: the normal part reverses.
    let o = run(&c, &c, (1.0, 2.0), (1.75, 2.25), (1.0, 0.5));
    assert!(!inside(&c[0], q(o.p.0), q(o.p.1)));
    assert!(o.v.0 < 0.0, "{}: {:?}", N::NAME, o.v);
    // From the right and from above, along an axis: mirrored the same way.
    let o = run(&c, &c, (3.0, 2.0), (2.25, 2.0), (-1.0, 0.0));
    near(o.p, (2.75, 2.0), t, &format!("{} from the right", N::NAME));
    near(o.v, (1.0, 0.0), t, "from the right: velocity");
    let o = run(&c, &c, (2.0, 3.0), (2.0, 2.25), (0.0, -1.0));
    near(o.p, (2.0, 2.75), t, &format!("{} from above", N::NAME));
    near(o.v, (0.0, 1.0), t, "from above: velocity");
    // Along a diagonal, radially: enters at distance 0.5 along it, the rest of the path
    // and the velocity reversed.
    let o = run(&c, &c, (1.375, 1.375), (1.75, 1.75), (1.0, 1.0));
    let h = 0.5 / 2f64.sqrt();
    // Local entry at -h, end at -0.25: the h - 0.25 beyond the surface mirrored.
    let back = 2.0 - h - (h - 0.25);
    near(
        o.p,
        (back, back),
        t,
        &format!("{} along a diagonal", N::NAME),
    );
    near(
        o.v,
        (-1.0, -1.0),
        t,
        &format!("{} along a diagonal: velocity", N::NAME),
    );
    // Diagonally past it, inside its bounding square but clear of it: left alone.
    let o = run(&c, &c, (1.375, 2.25), (1.875, 2.75), (1.0, 1.0));
    near(
        o.p,
        (1.875, 2.75),
        0.0,
        &format!("{} past the circle", N::NAME),
    );
    // Diagonally towards it, stopping short: left alone.
    let o = run(&c, &c, (1.125, 1.125), (1.625, 1.625), (1.0, 1.0));
    near(
        o.p,
        (1.625, 1.625),
        0.0,
        &format!("{} short of the circle", N::NAME),
    );
    near(o.v, (1.0, 1.0), 0.0, "short of the circle: velocity");
    // From a point on its surface inwards: reflected there (normal (-1, 0)).
    let o = run(&c, &c, (1.5, 2.0), (1.75, 2.125), (1.0, 0.5));
    near(
        o.p,
        (1.25, 2.125),
        t,
        &format!("{} from the surface", N::NAME),
    );
    near(
        o.v,
        (-1.0, 0.5),
        t,
        &format!("{} from the surface: velocity", N::NAME),
    );
    // |v| is kept by an elastic bounce.
    let speed = |v: (f64, f64)| (v.0 * v.0 + v.1 * v.1).sqrt();
    assert!((speed(o.v) - speed((1.0, 0.5))).abs() < t, "{:?}", o.v);
}

/// The elastic bounce off a static circle (centre c, radius r) in f64: the path from
/// `prev` to `p` enters at the smaller root of |A + t D| = r, the rest of it and the
/// velocity are mirrored in the tangent there.
fn circle_ref(c: (f64, f64), r: f64, prev: (f64, f64), p: (f64, f64), v: (f64, f64)) -> [f64; 4] {
    let a = (prev.0 - c.0, prev.1 - c.1);
    let d = (p.0 - prev.0, p.1 - prev.1);
    let (qa, qb, qc) = (
        d.0 * d.0 + d.1 * d.1,
        a.0 * d.0 + a.1 * d.1,
        a.0 * a.0 + a.1 * a.1 - r * r,
    );
    let t = (-qb - (qb * qb - qa * qc).sqrt()) / qa;
    assert!((0.0..=1.0).contains(&t), "the path enters: t = {t}");
    let e = (a.0 + d.0 * t, a.1 + d.1 * t);
    let n = (e.0 / r, e.1 / r);
    let rest = (p.0 - c.0 - e.0, p.1 - c.1 - e.1);
    let rn = rest.0 * n.0 + rest.1 * n.1;
    let vn = v.0 * n.0 + v.1 * n.1;
    [
        c.0 + e.0 + rest.0 - 2.0 * rn * n.0,
        c.1 + e.1 + rest.1 - 2.0 * rn * n.1,
        v.0 - 2.0 * vn * n.0,
        v.1 - 2.0 * vn * n.1,
    ]
}

/// Paths into a circle from every side, none of them through its centre, against
/// `circle_ref`.
fn circle_paths<N: Real>() {
    let c = [circle::<N>(2.0, 2.0, 0.5)];
    let tol = if N::EPS.to_f64() > 1e-6 { 4e-3 } else { 1e-6 };
    for (prev, p, v) in [
        ((3.0, 2.125), (2.25, 2.0), (-1.0, -0.125)),
        ((2.125, 3.0), (2.0, 2.25), (-0.25, -1.0)),
        ((1.0, 1.75), (1.75, 2.0), (1.0, 0.25)),
        ((1.875, 1.0), (2.125, 1.75), (0.25, 1.0)),
        ((1.375, 1.5), (1.75, 1.875), (1.0, 1.0)),
        ((2.75, 2.75), (2.25, 2.125), (-0.5, -0.625)),
    ] {
        let want = circle_ref((2.0, 2.0), 0.5, prev, p, v);
        let o = run(&c, &c, prev, p, v);
        assert!(o.free);
        near(
            o.p,
            (want[0], want[1]),
            tol,
            &format!("{} from {prev:?}", N::NAME),
        );
        near(
            o.v,
            (want[2], want[3]),
            tol,
            &format!("{} from {prev:?}: velocity", N::NAME),
        );
    }
}

#[test]
fn paths_into_a_circle_bounce_as_the_closed_form() {
    circle_paths::<I16F16>();
    circle_paths::<I32F32>();
    circle_paths::<f64>();
}

#[test]
fn a_point_bounces_off_a_circle() {
    circle_bounce::<I16F16>();
    circle_bounce::<I32F32>();
    circle_bounce::<f64>();
}

fn left_inside<N: Real>() {
    let t = tol::<N>();
    // A point that starts and ends inside (the obstacle appeared around it) is mirrored
    // through the nearest surface: here the left face, 1/8 in.
    let b = [rect::<N>(1.0, 1.0, 2.0, 2.0)];
    let o = run(&b, &b, (1.125, 1.5), (1.125, 1.5), (0.5, 0.0));
    near(o.p, (0.875, 1.5), t, "box, nearest face");
    near(o.v, (-0.5, 0.0), t, "box, velocity into the face reversed");
    // The right and bottom faces likewise.
    let o = run(&b, &b, (1.875, 1.5), (1.875, 1.5), (0.0, 0.0));
    near(o.p, (2.125, 1.5), t, "box, right face");
    let o = run(&b, &b, (1.5, 1.0625), (1.5, 1.0625), (0.25, 0.75));
    near(o.p, (1.5, 0.9375), t, "box, bottom face");
    near(o.v, (0.25, -0.75), t, "box, bottom face: velocity");
    // Equally near all four (the centre): the first face in the order left, right,
    // bottom, top.
    let o = run(&b, &b, (1.5, 1.5), (1.5, 1.5), (0.0, 0.0));
    near(o.p, (0.5, 1.5), t, "box, from its centre");
    // Moving away from the nearest face already: the velocity is kept.
    let o = run(&b, &b, (1.5, 1.875), (1.5, 1.875), (0.0, 0.5));
    near(o.p, (1.5, 2.125), t, "box, top face");
    near(o.v, (0.0, 0.5), t, "box, velocity out of the face kept");
    // A circle: along the radius, the depth again beyond the surface.
    let c = [circle::<N>(2.0, 2.0, 0.5)];
    let o = run(&c, &c, (2.25, 2.0), (2.25, 2.0), (0.0, 0.0));
    near(o.p, (2.75, 2.0), 64.0 * t, "circle, along the radius");
    // At the centre exactly: out through the top.
    let o = run(&c, &c, (2.0, 2.0), (2.0, 2.0), (0.0, 0.0));
    near(o.p, (2.0, 3.0), 64.0 * t, "circle, from the centre");
}

/// Points one to six units of the last place inside circles of many sizes and places, all
/// round them: the push along the rounded normal can leave such a point inside by a unit,
/// and the last units are stepped out, so every one ends outside, free, at the surface.
fn just_inside_a_circle<N: Real>() {
    let mut s: u64 = 88172645463325252;
    let mut next = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let eps = N::EPS.to_f64();
    let mut pushed = 0;
    for _ in 0..4000 {
        // From 0.1 up: smaller circles hold r² in too few units of I16F16's last place for
        // the surface to be placed within a few of them.
        let r = 0.1 + (next() % 1000) as f64 / 1000.0;
        let (cx, cy) = (
            1.0 + (next() % 1000) as f64 / 500.0,
            1.0 + (next() % 1000) as f64 / 500.0,
        );
        let c = [Shape::Circle {
            x: q_exact(cx),
            y: q_exact(cy),
            r: q_exact(r),
            r2: q_exact(r * r),
        }];
        let a = (next() % 100_000) as f64 / 100_000.0 * std::f64::consts::TAU;
        let d = r - (1 + next() % 6) as f64 * eps;
        let (x0, y0) = (
            q_exact::<N>(cx + d * a.cos()),
            q_exact::<N>(cy + d * a.sin()),
        );
        if !inside(&c[0], x0, y0) {
            continue;
        }
        pushed += 1;
        let (mut x, mut y) = (x0, y0);
        let free = collide(&c, &c, &mut x, &mut y, None, (x0, y0), N::ratio(1, 64));
        let p = (x0.to_f64(), y0.to_f64());
        assert!(free, "{}: {p:?} trapped", N::NAME);
        assert!(!inside(&c[0], x, y), "{}: {p:?} left inside", N::NAME);
        let dist = ((x.to_f64() - cx).powi(2) + (y.to_f64() - cy).powi(2)).sqrt();
        // At the surface within 32 units (13.5 measured: the rounded r² and normal).
        assert!(
            (dist - r).abs() < 32.0 * eps,
            "{}: {p:?} to {dist}, r {r} centre ({cx}, {cy})",
            N::NAME
        );
    }
    assert!(pushed > 3000, "{pushed}");
}

/// A value of the format exactly (no rounding to 2^-10).
fn q_exact<N: Real>(v: f64) -> N {
    let units = (1.0 / N::EPS.to_f64()).round();
    N::ratio((v * units).round() as i64, units as i64)
}

#[test]
fn points_just_inside_a_circle_get_out() {
    just_inside_a_circle::<I16F16>();
    just_inside_a_circle::<I32F32>();
}

#[test]
fn a_point_left_inside_is_mirrored_through_the_nearest_surface() {
    left_inside::<I16F16>();
    left_inside::<I32F32>();
    left_inside::<f64>();
}

fn moving_wall<N: Real>() {
    // The box moves left by 1/2 in a step of 1/64: u = -32. A resting point in its way is
    // hit by its left face half-way through the step and flies off at 2u - v = -64.
    let old = [rect::<N>(1.0, 1.0, 2.0, 2.0)];
    let new = [rect::<N>(0.5, 1.0, 1.5, 2.0)];
    let o = run(&old, &new, (0.75, 1.5), (0.75, 1.5), (0.0, 0.0));
    assert!(o.free);
    near(
        o.p,
        (0.25, 1.5),
        tol::<N>(),
        &format!("{} swept point", N::NAME),
    );
    near(
        o.v,
        (-64.0, 0.0),
        tol::<N>(),
        &format!("{} swept velocity", N::NAME),
    );
    // Coming down by 1/2 a step onto a point sliding sideways: thrown down at 2u, the
    // sideways speed kept.
    let old = [rect::<N>(1.0, 2.5, 2.0, 3.5)];
    let new = [rect::<N>(1.0, 2.0, 2.0, 3.0)];
    let o = run(&old, &new, (1.5, 2.25), (1.5, 2.25), (0.5, 0.0));
    near(
        o.p,
        (1.5, 1.75),
        tol::<N>(),
        &format!("{} under a falling box", N::NAME),
    );
    near(
        o.v,
        (0.5, -64.0),
        tol::<N>(),
        &format!("{} under a falling box: velocity", N::NAME),
    );
    // Moving the other way (away from the point) it leaves the point alone.
    let o = run(&new, &old, (0.25, 1.5), (0.25, 1.5), (0.0, 0.0));
    near(o.p, (0.25, 1.5), 0.0, "wall moving away");
    near(o.v, (0.0, 0.0), 0.0, "wall moving away: velocity");
}

#[test]
fn a_moving_wall_throws_a_resting_point_at_twice_its_speed() {
    moving_wall::<I16F16>();
    moving_wall::<I32F32>();
    moving_wall::<f64>();
}

fn overlapping<N: Real>() {
    // Two boxes side by side with a sliver of overlap: a point pushed out of one lands in
    // the other, and the later rounds take it out of both.
    let s = [
        rect::<N>(0.0, 1.0, 2.0, 2.0),
        rect::<N>(1.875, 1.0, 4.0, 2.0),
    ];
    let o = run(&s, &s, (1.5, 0.5), (1.5, 1.125), (0.0, 1.0));
    assert!(o.free);
    assert!(
        !s.iter().any(|b| inside(b, q(o.p.0), q(o.p.1))),
        "{:?}",
        o.p
    );
    // Deep in the overlap of boxes that cover each other's exits, having started there
    // too: trapped.
    let t = [
        rect::<N>(0.0, 0.0, 2.0, 4.0),
        rect::<N>(1.75, 0.0, 4.0, 4.0),
    ];
    let o = run(&t, &t, (1.875, 2.0), (1.875, 2.0), (0.0, 0.0));
    assert!(!o.free, "{}: {:?} is trapped", N::NAME, o.p);
    // The same end point reached from outside both: bounced off the face it entered by.
    let o = run(&t, &t, (-0.5, 2.0), (1.875, 2.0), (3.0, 0.0));
    assert!(o.free);
    near(o.p, (-1.875, 2.0), tol::<N>(), "entered from outside");
    near(
        o.v,
        (-3.0, 0.0),
        tol::<N>(),
        "entered from outside: velocity",
    );
}

/// A fast point whose path crosses two boxes bounces off the one it meets first along the
/// path, whatever their order in the scene.
fn first_met<N: Real>() {
    let far = rect::<N>(2.5, 1.0, 3.0, 2.0);
    let near_box = rect::<N>(1.0, 1.0, 1.5, 2.0);
    for boxes in [[far, near_box], [near_box, far]] {
        let o = run(&boxes, &boxes, (0.5, 1.5), (3.5, 1.5), (3.0, 0.0));
        near(
            o.p,
            (-1.5, 1.5),
            tol::<N>(),
            &format!("{} first met", N::NAME),
        );
        near(o.v, (-3.0, 0.0), tol::<N>(), "first met: velocity");
    }
}

#[test]
fn a_fast_point_bounces_off_the_first_obstacle_on_its_path() {
    first_met::<I16F16>();
    first_met::<I32F32>();
    first_met::<f64>();
}

#[test]
fn overlapping_obstacles_and_a_trapped_point() {
    overlapping::<I16F16>();
    overlapping::<I32F32>();
    overlapping::<f64>();
}

fn moved<N: Real>() {
    let keys = [(0u64, q::<N>(1.0), q::<N>(1.0)), (10, q(3.0), q(2.0))];
    let b = rect::<N>(0.5, 0.75, 1.5, 1.25);
    match shape_at(&b, &keys, 5) {
        Shape::Box { x0, y0, x1, y1 } => {
            let got = [x0, y0, x1, y1].map(|v| v.to_f64());
            assert_eq!(got, [1.5, 1.25, 2.5, 1.75], "{}", N::NAME);
        }
        _ => panic!("a box stays a box"),
    }
    match shape_at(&circle::<N>(1.0, 1.0, 0.5), &keys, 10) {
        Shape::Circle { x, y, r, r2 } => {
            let got = [x, y, r, r2].map(|v| v.to_f64());
            assert_eq!(got, [3.0, 2.0, 0.5, 0.25], "{}", N::NAME);
        }
        _ => panic!("a circle stays a circle"),
    }
    // Without a path the shape stays where it is.
    match shape_at(&b, &[], 5) {
        Shape::Box { x0, .. } => assert_eq!(x0.to_f64(), 0.5),
        _ => panic!(),
    }
}

#[test]
fn a_shape_on_a_path_is_centred_on_it() {
    moved::<I16F16>();
    moved::<I32F32>();
    moved::<f64>();
}
