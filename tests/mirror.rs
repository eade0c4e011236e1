//! Left and right are alike: every rule is symmetric under the mirror x -> W - x (with the
//! vortices' senses and the wind's x reversed), so a scene and its mirror image run as
//! mirror images of each other, bit for bit. A rule that rounds towards one side (a floor
//! where a rounding to nearest belongs, a tie broken one way) would make every flame drift
//! that way; this finds it without waiting for the drift to show.

mod common;
use common::*;
use kaen::num::vector::{Kernels, Path};
use kaen::num::{Real, I16F16, I32F32};
use kaen::step::Engine;

const WIDTH: i64 = 4;

/// A scene of every rule that draws no random number a mirror would change (point sources
/// without jitter, scripted vortices, no random births, no fuel), or its mirror image. The
/// coordinates are dyadic, so both are exact in every format.
fn scene(mirrored: bool) -> String {
    let x = |v: f64| if mirrored { WIDTH as f64 - v } else { v };
    let sign = |s: i32| if mirrored { -s } else { s };
    let vx = if mirrored { -0.25 } else { 0.25 };
    let (bx0, bx1) = if mirrored {
        (x(1.25), x(0.75))
    } else {
        (0.75, 1.25)
    };
    let mut s = format!(
        "steps = 400\ndt = 0.02\nseed = 3\n[domain]\nwidth = {WIDTH}.0\nheight = 4.0\n\
         [wind]\nvx = {vx}\nvy = 0.5\n[vortices]\nself_buoyancy = true\n\
         [[vortices.scripted]]\nx = {}\ny = 1.5\nradius = 0.375\nv_r = 0.5\nsign = {}\n\
         [[vortices.scripted]]\nx = {}\ny = 2.0\nradius = 0.25\nv_max = 0.75\n\
         growth_time = 0.25\ndecay_speed = 0.25\ndeath_speed = 0.125\nsign = {}\n\
         start_time = 0.5\n\
         [particles]\nalpha = 0.96\nbeta = 0.0009765625\nD = 0.125\nH = 20.0\nS = 0.5\n\
         smoke_S = -1.5\nD1 = 0.09375\nsmoke_temp = 0.35\nflame_lifetime = 3.0\n\
         [[obstacle]]\nshape = \"circle\"\nx = {}\ny = 2.75\nradius = 0.25\n\
         [[obstacle]]\nshape = \"box\"\nx_min = {bx0}\nx_max = {bx1}\ny_min = 2.5\ny_max = 2.75\n",
        x(1.25),
        sign(1),
        x(2.5),
        sign(-1),
        x(2.5),
    );
    for (sx, sy, rate) in [
        (1.5, 0.5, 2),
        (1.75, 0.625, 1),
        (2.25, 0.5, 3),
        (2.0, 0.75, 1),
    ] {
        s += &format!(
            "[[source]]\nshape = \"point\"\nx = {}\ny = {sy}\njitter = 0.0\nrate = {rate}\nT0 = 1.0\n",
            x(sx)
        );
    }
    s
}

/// Runs both scenes on every kernel path this CPU has (the vector paths compute the
/// scalar rules' bits, so each must mirror too; the paths it lacks are named as skipped).
fn mirror_images<N: Real>(steps: u64) {
    let here = Kernels::available();
    let skipped: Vec<_> = Path::ALL
        .into_iter()
        .filter(|p| !here.iter().any(|k| k.path() == *p))
        .map(Path::name)
        .collect();
    if !skipped.is_empty() {
        println!(
            "{}: skipped kernel paths this CPU lacks: {}",
            N::NAME,
            skipped.join(", ")
        );
    }
    for kernels in here {
        mirror_images_on::<N>(steps, kernels);
    }
}

/// Runs both scenes on one kernel path and checks after every step that each particle and
/// vortex of one is the mirror image of the other's (the same index: both emit and die
/// alike).
fn mirror_images_on<N: Real>(steps: u64, kernels: Kernels) {
    let make = |m: bool| engine::<N>(&scene(m)).with_kernels(kernels);
    let (mut a, mut b) = (make(false), make(true));
    let w = N::from_int(WIDTH);
    let mut seen = (0, 0, 0);
    for step in 1..=steps {
        a.step();
        b.step();
        let at = |what: &str| format!("{} {} step {step}: {what}", N::NAME, kernels.name());
        same_particles(&a, &b, w, &at);
        same_vortices(&a, &b, w, &at);
        let p = &a.world.particles;
        seen.0 = seen.0.max(p.len());
        seen.1 = seen.1.max(a.world.vortices.len());
        seen.2 += p
            .kind
            .iter()
            .filter(|k| **k == kaen::state::Kind::Smoke)
            .count();
    }
    // The scene did what it is for: many particles, both vortices, smoke.
    assert!(
        seen.0 > 500 && seen.1 == 2 && seen.2 > 0,
        "{}: {seen:?}",
        kernels.name()
    );
    println!(
        "{} {}: mirror images for {steps} steps",
        N::NAME,
        kernels.name()
    );
}

fn same_particles<N: Real>(a: &Engine<N>, b: &Engine<N>, w: N, at: &dyn Fn(&str) -> String) {
    let (p, q) = (&a.world.particles, &b.world.particles);
    assert_eq!(p.len(), q.len(), "{}", at("particle counts"));
    for i in 0..p.len() {
        let (pa, pb) = (
            (p.x[i], p.y[i], p.vx[i], p.vy[i]),
            (q.x[i], q.y[i], q.vx[i], q.vy[i]),
        );
        assert!(
            q.id[i] == p.id[i] && q.kind[i] == p.kind[i] && q.age[i] == p.age[i],
            "{}",
            at(&format!("particle {i}: ids, kinds or ages differ"))
        );
        assert_eq!(
            (pb.0, pb.1, pb.2, pb.3, q.temp[i]),
            (w.sub(pa.0), pa.1, pa.2.neg(), pa.3, p.temp[i]),
            "{}",
            at(&format!("particle {i} (id {}): (x, y, vx, vy, T)", p.id[i]))
        );
    }
}

fn same_vortices<N: Real>(a: &Engine<N>, b: &Engine<N>, w: N, at: &dyn Fn(&str) -> String) {
    let (u, v) = (&a.world.vortices, &b.world.vortices);
    assert_eq!(u.len(), v.len(), "{}", at("vortex counts"));
    for i in 0..u.len() {
        assert_eq!(
            (
                v.x[i],
                v.y[i],
                v.radius[i],
                v.v_r[i],
                v.gamma[i],
                v.sign[i],
                v.age[i]
            ),
            (
                w.sub(u.x[i]),
                u.y[i],
                u.radius[i],
                u.v_r[i],
                u.gamma[i],
                -u.sign[i],
                u.age[i]
            ),
            "{}",
            at(&format!("vortex {i}: (x, y, R, v_R, gamma, sign, age)"))
        );
        assert!(
            v.id[i] == u.id[i]
                && v.phase[i] == u.phase[i]
                && v.v_max[i] == u.v_max[i]
                && v.growth_steps[i] == u.growth_steps[i]
                && v.decay_step[i] == u.decay_step[i]
                && v.death_speed[i] == u.death_speed[i],
            "{}",
            at(&format!(
                "vortex {i}: id, phase or life-cycle constants differ"
            ))
        );
    }
}

#[test]
fn a_mirrored_scene_runs_as_the_mirror_image_i16f16() {
    mirror_images::<I16F16>(300);
}

#[test]
fn a_mirrored_scene_runs_as_the_mirror_image_i32f32() {
    mirror_images::<I32F32>(300);
}
