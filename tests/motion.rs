//! Motion tested directly against closed forms (docs/method.md §2.6, §3.2-3.5): particles'
//! heat exchange by eq. (8), the force of eq. (11) turned into a velocity with each kind's
//! own S, the velocity's relaxation on a motion clock of k substeps; vortex centres moving
//! with the field of the other vortices and the wind (not their own), feeling the
//! particles' buoyancy only when the scene asks, dying at the domain's edge (counted) and
//! bouncing off obstacles.

mod common;
use common::*;
use kaen::num::{Real, I16F16, I32F32};
use kaen::step::Engine;

/// The kernel of eqs. (9) and (12): (1 - d²/D²) exp(-4 d²/D²) inside D.
fn bell(d: f64, range: f64) -> f64 {
    let s = d * d / (range * range);
    if s >= 1.0 {
        0.0
    } else {
        (1.0 - s) * (-4.0 * s).exp()
    }
}

/// Two point sources of one particle each (then switched off), no field.
fn pair(particles: &str, kinds: (&str, &str), t0: (f64, f64), at: [(f64, f64); 2]) -> String {
    let mut s = format!("{}[particles]\n{particles}\n", header(10));
    for (i, (kind, t, (x, y))) in [(kinds.0, t0.0, at[0]), (kinds.1, t0.1, at[1])]
        .into_iter()
        .enumerate()
    {
        s += &format!(
            "[[source]]\nname = \"s{i}\"\nkind = \"{kind}\"\nshape = \"point\"\nx = {x}\ny = {y}\nrate = 1\nT0 = {t}\n"
        );
    }
    s
}

/// The state after the sources' one step: particles' (x, y, vx, vy, T) in id order.
fn born<N: Real>(e: &mut Engine<N>) -> Vec<[f64; 5]> {
    e.step();
    for s in &mut e.params.sources {
        s.rate = 0;
    }
    state(e)
}

fn state<N: Real>(e: &Engine<N>) -> Vec<[f64; 5]> {
    let ps = &e.world.particles;
    let mut v: Vec<(u64, [f64; 5])> = (0..ps.len())
        .map(|i| {
            let f = |x: N| x.to_f64();
            (
                ps.id[i],
                [
                    f(ps.x[i]),
                    f(ps.y[i]),
                    f(ps.vx[i]),
                    f(ps.vy[i]),
                    f(ps.temp[i]),
                ],
            )
        })
        .collect();
    v.sort_by_key(|p| p.0);
    v.into_iter().map(|p| p.1).collect()
}

fn tol<N: Real>() -> f64 {
    // I16F16's kernel and products: a few units of 2^-16; the wider formats far less.
    if N::EPS.to_f64() > 1e-6 {
        2e-4
    } else {
        1e-7
    }
}

/// Eq. (8) between two particles: T_i' = α T_i + β g(d) T_j, each reading the other's T(t).
fn heat_exchange<N: Real>() {
    let (d, range) = (0.03125, 0.125);
    let src = pair(
        "alpha = 0.875\nbeta = 0.0625\nD = 0.125",
        ("flame", "flame"),
        (1.0, 0.5),
        [(2.0, 2.0), (2.0 + d, 2.0)],
    );
    let mut e = engine::<N>(&src);
    let mut s = born(&mut e);
    let g = bell(d, range);
    for step in 0..5 {
        e.step();
        let n = state(&e);
        for (i, j) in [(0, 1), (1, 0)] {
            let want = 0.875 * s[i][4] + 0.0625 * g * s[j][4];
            assert!(
                (n[i][4] - want).abs() < tol::<N>(),
                "{} step {step}: T{i} {} vs {want}",
                N::NAME,
                n[i][4]
            );
        }
        s = n;
    }
}

#[test]
fn eq8_two_particles_exchange_heat() {
    heat_exchange::<I16F16>();
    heat_exchange::<I32F32>();
    heat_exchange::<f64>();
}

/// Eqs. (5), (11): v(t+dt) = u + S f dt with the kind's S: flames with S, smoke with
/// smoke_S (here of the other sign and twice the size: smoke pushed apart twice as fast).
fn force_velocity<N: Real>() {
    let (dx, dy, range) = (0.0625, 0.03125, 0.25);
    let d: f64 = (dx * dx + dy * dy).sqrt();
    let f = bell(d, range);
    for (kind, s) in [("flame", 2.0), ("smoke", -4.0)] {
        let src = pair(
            "alpha = 1.0\nS = 2.0\nsmoke_S = -4.0\nD1 = 0.25",
            (kind, kind),
            (1.0, 1.0),
            [(2.0, 2.0), (2.0 + dx, 2.0 + dy)],
        );
        let mut e = engine::<N>(&src);
        born(&mut e);
        e.step();
        let n = state(&e);
        // Particle 0 is pulled (S > 0) or pushed (S < 0) along the line to particle 1.
        let want = (s * f * dx / d * 0.02, s * f * dy / d * 0.02);
        assert!(
            (n[0][2] - want.0).abs() < tol::<N>() && (n[0][3] - want.1).abs() < tol::<N>(),
            "{} {kind}: v = ({}, {}), want {want:?}",
            N::NAME,
            n[0][2],
            n[0][3]
        );
        assert!(
            (n[1][2] + n[0][2]).abs() < 1e-12 && (n[1][3] + n[0][3]).abs() < 1e-12,
            "equal and opposite"
        );
    }
}

#[test]
fn eq11_the_force_moves_each_kind_by_its_own_s() {
    force_velocity::<I16F16>();
    force_velocity::<I32F32>();
    force_velocity::<f64>();
}

/// On k = 4 substeps a particle born at rest in a wind u relaxes to it as
/// v_m = u (1 - (3/4)^m) after m substeps, moving by v dt/4 with the velocity before each.
fn relaxation<N: Real>() {
    let src = format!(
        "substeps = 4\n{}[wind]\nvx = 1.0\nvy = 0.5\n[particles]\nalpha = 1.0\n[[source]]\nshape = \"point\"\nx = 1.0\ny = 1.0\nrate = 1\nT0 = 1.0\n",
        header(10)
    );
    let mut e = engine::<N>(&src);
    // Born at rest at (1, 1) in the first step, before that step's substeps.
    let (mut x, mut v) = ((1.0, 1.0), (0.0, 0.0));
    for step in 0..6 {
        if step == 0 {
            born(&mut e);
        } else {
            e.step();
        }
        for _ in 0..4 {
            x = (x.0 + v.0 * 0.005, x.1 + v.1 * 0.005);
            v = (v.0 + (1.0 - v.0) / 4.0, v.1 + (0.5 - v.1) / 4.0);
        }
        let n = state(&e)[0];
        let t = 4.0 * tol::<N>();
        assert!(
            (n[0] - x.0).abs() < t && (n[1] - x.1).abs() < t,
            "{} step {step}: x ({}, {}) vs {x:?}",
            N::NAME,
            n[0],
            n[1]
        );
        assert!(
            (n[2] - v.0).abs() < t && (n[3] - v.1).abs() < t,
            "{} step {step}: v ({}, {}) vs {v:?}",
            N::NAME,
            n[2],
            n[3]
        );
    }
    // And with one substep the particle takes the wind's velocity at once.
    let mut e = engine::<N>(&src.replace("substeps = 4", "substeps = 1"));
    born(&mut e);
    e.step();
    let n = state(&e)[0];
    assert_eq!((n[2], n[3]), (1.0, 0.5));
}

#[test]
fn substeps_relax_the_velocity_towards_the_field() {
    relaxation::<I16F16>();
    relaxation::<I32F32>();
    relaxation::<f64>();
}

/// Scripted vortices with a fixed speed, and `extra` (wind, particles, obstacles).
fn vortices(list: &[(f64, f64, f64, i8)], extra: &str) -> String {
    let mut s = format!("{}{extra}\n", header(40));
    for &(x, y, v_r, sign) in list {
        s += &format!(
            "[[vortices.scripted]]\nx = {x}\ny = {y}\nradius = 0.25\nsign = {sign}\nv_r = {v_r}\n"
        );
    }
    s
}

fn centres<N: Real>(e: &Engine<N>) -> Vec<(f64, f64)> {
    let v = &e.world.vortices;
    (0..v.len())
        .map(|i| (v.x[i].to_f64(), v.y[i].to_f64()))
        .collect()
}

fn vortex_motion<N: Real>() {
    // Alone, a vortex does not move: its own field does not act on it.
    let mut e = engine::<N>(&vortices(&[(2.0, 2.0, 0.5, 1)], ""));
    for _ in 0..10 {
        e.step();
    }
    assert_eq!(centres(&e), vec![(2.0, 2.0)], "{}", N::NAME);
    // In a wind it drifts by u dt a step.
    let mut e = engine::<N>(&vortices(
        &[(2.0, 2.0, 0.5, 1)],
        "[wind]\nvx = 0.5\nvy = -0.25",
    ));
    for _ in 0..10 {
        e.step();
    }
    let c = centres(&e)[0];
    assert!(
        (c.0 - 2.1).abs() < tol::<N>() && (c.1 - 1.95).abs() < tol::<N>(),
        "{} {c:?}",
        N::NAME
    );
    // Two vortices 1 apart move with each other's field: v_R R / d = 0.125 perpendicular to
    // the line between them (counter-clockwise about the other for sign +1).
    let mut e = engine::<N>(&vortices(&[(1.5, 2.0, 0.5, 1), (2.5, 2.0, 0.5, 1)], ""));
    e.step();
    let c = centres(&e);
    let step = 0.125 * 0.02;
    for (got, want) in c.iter().zip([(1.5, 2.0 - step), (2.5, 2.0 + step)]) {
        assert!(
            (got.0 - want.0).abs() < tol::<N>() && (got.1 - want.1).abs() < tol::<N>(),
            "{} pair: {got:?} vs {want:?}",
            N::NAME
        );
    }
    // Opposite signs: both drift the same way, along the normal of the line.
    let mut e = engine::<N>(&vortices(&[(1.5, 2.0, 0.5, 1), (2.5, 2.0, 0.5, -1)], ""));
    e.step();
    let c = centres(&e);
    assert!(c[0].1 > 2.0 && c[1].1 > 2.0, "{} {c:?}", N::NAME);
}

#[test]
fn vortex_centres_move_with_the_others_field_and_the_wind() {
    vortex_motion::<I16F16>();
    vortex_motion::<I32F32>();
    vortex_motion::<f64>();
}

/// A vortex carried by the wind through the right edge dies in the step it leaves, once;
/// one exactly on the edge lives.
#[test]
fn a_vortex_leaving_the_domain_dies_and_is_counted() {
    // Born at x = 3.875 in a wind of 5 (0.1 a step): it moves in its first step to 3.975
    // and leaves in the second.
    let mut e = engine::<I32F32>(&vortices(&[(3.875, 2.0, 0.5, 1)], "[wind]\nvx = 5.0"));
    let r = e.step();
    assert_eq!((r.vortex_births, r.vortex_deaths), (1, 0));
    let r = e.step();
    assert_eq!((r.vortex_deaths, e.world.vortices.len()), (1, 0));
    let r = e.step();
    assert_eq!(r.vortex_deaths, 0);
    // On the edges and corners, in still air: inside.
    let edges = [(4.0, 2.0), (0.0, 2.0), (2.0, 0.0), (4.0, 4.0)];
    // With v_R = 0 their fields are zero and they stay exactly where they are.
    let still: Vec<_> = edges.iter().map(|&(x, y)| (x, y, 0.0, 1)).collect();
    let mut e = engine::<I32F32>(&vortices(&still, ""));
    for _ in 0..3 {
        let r = e.step();
        assert_eq!(r.vortex_deaths, 0);
    }
    assert_eq!(e.world.vortices.len(), 4);
}

/// A centre carried into a box bounces off it and lives.
#[test]
fn a_vortex_bounces_off_an_obstacle() {
    let obstacle = "[wind]\nvx = 5.0\n[[obstacle]]\nshape = \"box\"\nx_min = 2.5\nx_max = 3.0\ny_min = 1.0\ny_max = 3.0";
    let mut e = engine::<I32F32>(&vortices(&[(2.0, 2.0, 0.5, 1)], obstacle));
    let mut max_x: f64 = 0.0;
    for _ in 0..20 {
        let r = e.step();
        assert_eq!(r.vortex_deaths, 0);
        let c = centres(&e)[0];
        assert!(c.0 <= 2.5, "{c:?} inside the box");
        max_x = max_x.max(c.0);
    }
    assert!(max_x > 2.4, "it reached the box ({max_x})");
}

/// With `self_buoyancy` a vortex over hot particles rises (v = H T_c dt with
/// T_c = β Σ g T); without it, it stays.
fn buoyancy(on: bool) -> f64 {
    let extra = format!(
        "[vortices]\nself_buoyancy = {on}\n[particles]\nalpha = 1.0\nbeta = 0.5\nD = 0.25\nH = 2.0\n\
         [[obstacle]]\nshape = \"box\"\nx_min = 0.0\nx_max = 4.0\ny_min = 0.0\ny_max = 0.5\n"
    );
    let src = vortices(&[(2.0, 1.0, 0.0, 1)], &extra)
        + "[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\nrate = 1\nT0 = 1.0\n";
    let mut e = engine::<I32F32>(&src);
    e.step();
    e.params.sources[0].rate = 0;
    // The particle rises too (H T dt); the vortex follows it a step later.
    e.step();
    centres(&e)[0].1 - 1.0
}

#[test]
fn vortices_feel_the_particles_buoyancy_only_when_asked() {
    assert_eq!(buoyancy(false), 0.0);
    let rise = buoyancy(true);
    // T_c = β g(0) T = 0.5 for the particle on the centre: v = H T_c dt = 0.02, moved for
    // two steps of 0.02 (the sources emit before the vortices move, and the particle is
    // still on the centre at the start of the second step: it moves by its velocity at t,
    // which was 0).
    assert!(
        (rise - 2.0 * 0.5 * 2.0 * 0.02 * 0.02).abs() < 1e-6,
        "rise {rise}"
    );
}

/// The field's per-vortex constants: R², ω = ±v_R/R and Γ = ±v_R R, signed by the rotation,
/// one entry per vortex (none for none).
#[test]
fn the_field_view_holds_each_vortex_s_constants() {
    use kaen::field::FieldView;
    let mut view = FieldView::<I32F32>::new();
    assert!(view.is_empty());
    assert_eq!(view.len(), 0);
    let mut e = engine::<I32F32>(&vortices(&[(1.0, 1.0, 0.5, 1), (3.0, 3.0, 0.75, -1)], ""));
    e.step();
    view.build(&e.world.vortices);
    assert!(!view.is_empty() && view.len() == 2);
    for (i, (v_r, s)) in [(0.5, 1.0), (0.75, -1.0)].into_iter().enumerate() {
        let r = 0.25;
        assert_eq!(view.r2[i].to_f64(), r * r);
        assert!((view.omega[i].to_f64() - s * v_r / r).abs() < 1e-8, "{i}");
        assert!((view.gamma[i].to_f64() - s * v_r * r).abs() < 1e-8, "{i}");
    }
}

/// `tail_cutoff = c` leaves each vortex's field out beyond c R: eq. (1) up to c R (the
/// cut-off circle itself included), zero beyond; on every kernel path alike.
#[test]
fn the_tail_cutoff_drops_the_field_beyond_c_r() {
    use kaen::field::FieldView;
    use kaen::num::vector::Kernels;
    let mut e = engine::<I16F16>(&vortices(&[(2.0, 2.0, 0.5, 1)], ""));
    e.step();
    let v = &e.world.vortices;
    for kernels in Kernels::available() {
        let mut view = FieldView::<I16F16>::new();
        view.build_with(v, Some(4), kernels);
        // R = 0.25, c R = 1: v = v_R R / r = 0.125 / r along the tangent.
        for (r, want) in [
            (0.5, 0.25),
            (1.0, 0.125),
            (1.0 + 1.0 / 1024.0, 0.0),
            (1.5, 0.0),
        ] {
            let (vx, vy) = view.velocity_at(
                I16F16::ratio((2048.0 * (2.0 + r)) as i64, 2048),
                I16F16::from_int(2),
                None,
            );
            assert!(
                vx.to_f64().abs() < 1e-4 && (vy.to_f64() - want).abs() < 1e-4,
                "{kernels:?} r = {r}: ({}, {})",
                vx.to_f64(),
                vy.to_f64()
            );
        }
        // Off the axes (3-4-5 offsets): the distance is |d|, not a sum of its parts.
        for (dx, dy, inside) in [(0.375, 0.5, true), (0.6, 0.8, true), (0.625, 0.8125, false)] {
            let at = |v: f64| I16F16::ratio((v * 65536.0) as i64, 65536);
            let (vx, vy) = view.velocity_at(at(2.0 + dx), at(2.0 + dy), None);
            let r: f64 = (dx * dx + dy * dy).sqrt();
            let speed = (vx.to_f64().powi(2) + vy.to_f64().powi(2)).sqrt();
            let want = if inside { 0.125 / r } else { 0.0 };
            assert!(
                (speed - want).abs() < 1e-3,
                "{kernels:?} ({dx}, {dy}): {speed} vs {want}"
            );
        }
        // Without the cut-off the tail goes on.
        view.build_with(v, None, kernels);
        let (_, vy) = view.velocity_at(I16F16::ratio(7, 2), I16F16::from_int(2), None);
        assert!((vy.to_f64() - 0.125 / 1.5).abs() < 1e-4);
    }
}

/// Motion runs in parallel chunks of particles: each particle reads its own field value,
/// whichever chunk it falls in (10^4 particles: three chunks).
#[test]
fn every_particle_reads_its_own_field_value_in_any_chunk() {
    use kaen::particle::motion::{advance, Inputs};
    let e = engine::<I32F32>(&format!("{}[particles]\nalpha = 1.0\n", header(1)));
    let n = 10_000;
    let mut ps = kaen::state::Particles::<I32F32>::new();
    for i in 0..n {
        ps.push(
            i as u64,
            kaen::scene::Kind::Flame,
            I32F32::ONE,
            I32F32::ONE,
            I32F32::ONE,
        );
    }
    let fx: Vec<I32F32> = (0..n).map(|i| I32F32::ratio(i as i64, n as i64)).collect();
    let fy: Vec<I32F32> = fx.iter().map(|v| v.neg()).collect();
    let inp = Inputs {
        field: Some((&fx[..], &fy[..])),
        sums: None,
        heat: false,
        force: false,
    };
    advance(
        &mut ps,
        &e.params.p,
        &e.params.motion,
        &inp,
        true,
        kaen::num::vector::Kernels::best(),
    );
    for i in 0..n {
        assert_eq!((ps.vx[i], ps.vy[i]), (fx[i], fy[i]), "particle {i}");
        assert_eq!(ps.age[i], 1);
    }
}

/// On every vector path this CPU has, motion in the 32-bit formats runs in blocks of eight
/// in raw lanes (`particle::motion_lanes`) and must give the scalar rules' bits and
/// saturation counts: particles with values of every size (a quarter of the blocks hold
/// raw values anywhere in 32 bits, so some saturate and fall back to the scalar code),
/// flames and smoke, with and without a field, heat, force and ageing, 5099 particles (two
/// chunks and a tail), and among small values particles that saturate in one product or
/// sum alone (which only that one's range test can see), under three sets of constants.
#[test]
fn blocks_of_eight_are_the_scalar_rules_on_every_path() {
    check_blocks::<I16F16>(I16F16::from_bits, "0.02", "D = 0.04\nD1 = 0.03");
    check_blocks::<kaen::num::I24F8>(kaen::num::I24F8::from_bits, "0.5", "D = 1.0\nD1 = 0.75");
}

/// A crafted particle: its index, T, heat sum, force sums (as fractions of N::ONE) and field
/// velocity in x, raw.
type Crafted = (usize, i32, i32, (i64, i64), i32);

/// Constants (alpha, beta, H) and the particles each makes saturate in one place alone
/// (MAX = i32::MAX raw; S = 0.5 for a flame, force_dt = dt): with the first, u = field +
/// S f dt just above MAX (40) and alpha T + beta heat = 1.25 MAX (49); with the second,
/// H T = 1.2 MAX brought back by S f_y = -0.5 MAX (40) and beta heat = 1.2 MAX brought back
/// by alpha T < 0 (49), each in its own block; with the third, alpha T = 1.2 MAX brought
/// back by beta heat < 0.
const CASES: [(&str, &[Crafted]); 3] = [
    (
        "alpha = 0.96\nbeta = 0.75\nH = 0.5",
        &[
            (40, 0, 0, (1, 0), i32::MAX - 1),
            (49, 1288490188, 1932735283, (0, 0), 0),
        ],
    ),
    (
        "alpha = 0.96\nbeta = 4.0\nH = 2.0",
        &[
            (40, 1288490188, 0, (0, -1), 0),
            (49, -644245094, 644245094, (0, 0), 0),
        ],
    ),
    (
        "alpha = 2.0\nbeta = 0.75\nH = 0.5",
        &[(40, 1288490188, -1073741823, (0, 0), 0)],
    ),
];

/// `blocks_of_eight_are_the_scalar_rules_on_every_path` in one format, with a dt and the
/// ranges it resolves.
fn check_blocks<N: Real>(from_raw: fn(i32) -> N, dt: &str, ranges: &str) {
    use kaen::num::vector::Kernels;
    use kaen::particle::interaction::Sums;
    use kaen::particle::motion::{advance, Inputs};
    for (constants, crafted) in CASES {
        let e = engine::<N>(&format!(
            "steps = 1\ndt = {dt}\nseed = 1\n[domain]\nwidth = 4.0\nheight = 4.0\n\
             [particles]\n{constants}\nS = 0.5\nsmoke_S = -1.5\n{ranges}\n"
        ));
        let mut rng = kaen::rng::Stream::new(7, 3);
        let n = 5099;
        let mut value = |i: usize| -> N {
            let r = rng.bits();
            let wide = (i / 8) % 4 == 3;
            from_raw(if wide { r as i32 } else { (r as i32) >> 11 })
        };
        let mut ps = kaen::state::Particles::<N>::new();
        for i in 0..n {
            let kind = if i % 3 == 0 {
                kaen::scene::Kind::Smoke
            } else {
                kaen::scene::Kind::Flame
            };
            let (x, y, t) = (value(i), value(i), value(i));
            ps.push(i as u64, kind, x, y, t);
            (ps.vx[i], ps.vy[i]) = (value(i), value(i));
            ps.age[i] = if i % 50 == 0 { u32::MAX } else { i as u32 };
        }
        let col =
            |value: &mut dyn FnMut(usize) -> N| -> Vec<N> { (0..n).map(&mut *value).collect() };
        let (mut fx, mut fy) = (col(&mut value), col(&mut value));
        let mut sums = Sums {
            heat: col(&mut value),
            fx: col(&mut value),
            fy: col(&mut value),
        };
        for &(i, t, heat, (f, g), u) in crafted {
            (ps.x[i], ps.y[i], ps.vx[i], ps.vy[i]) = (N::ZERO, N::ZERO, N::ZERO, N::ZERO);
            (ps.temp[i], ps.kind[i]) = (from_raw(t), kaen::scene::Kind::Flame);
            (fx[i], fy[i], sums.heat[i]) = (from_raw(u), N::ZERO, from_raw(heat));
            let one = |k: i64| {
                if k < 0 {
                    N::MAX.neg()
                } else {
                    N::ONE.mul_ratio(k, 1)
                }
            };
            (sums.fx[i], sums.fy[i]) = (one(f), one(g));
        }
        let mut blocks_saturated = false;
        for case in 0..16 {
            let inp = Inputs {
                field: (case & 1 != 0).then_some((&fx[..], &fy[..])),
                sums: Some(&sums),
                heat: case & 2 != 0,
                force: case & 4 != 0,
            };
            let age = case & 8 != 0;
            let run = |k: Kernels| {
                let mut q = ps.clone();
                let ((), count) = kaen::num::sat::measure(|| {
                    advance(&mut q, &e.params.p, &e.params.motion, &inp, age, k)
                });
                (q, count)
            };
            let (want, count) = run(Kernels::scalar());
            blocks_saturated |= count > 0;
            for k in Kernels::available() {
                let (got, got_count) = run(k);
                let at = format!("{} {k:?} {constants:?} case {case}", N::NAME);
                assert_eq!(got_count, count, "{at}: saturations");
                for (name, a, b) in [
                    ("x", &got.x, &want.x),
                    ("y", &got.y, &want.y),
                    ("vx", &got.vx, &want.vx),
                    ("vy", &got.vy, &want.vy),
                    ("temp", &got.temp, &want.temp),
                ] {
                    assert_eq!(a, b, "{at}: {name}");
                }
                assert_eq!(got.age, want.age, "{at}: age");
            }
        }
        assert!(
            blocks_saturated,
            "no block saturated: the fallback went untested"
        );
    }
    if !Kernels::available().iter().any(|k| k.vector()) {
        println!("SKIPPED (this CPU has no vector kernels): only the scalar motion ran");
    }
}
