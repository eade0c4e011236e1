//! The bound on live particles and vortices (docs/scene-format.md, "Limits"): its closed
//! form on scenes where it is reached, that real runs stay under it, and the limit's edge.

mod common;

use common::{engine, experiment, header, scene};
use kaen::num::I16F16;
use kaen::scene::budget::Peak;

/// The most particles and vortices alive after any of `steps` steps.
fn peaks(src: &str, steps: u64) -> (usize, usize) {
    let mut e = engine::<I16F16>(src);
    let (mut p, mut v) = (0, 0);
    for _ in 0..steps {
        e.step();
        p = p.max(e.world.particles.len());
        v = v.max(e.world.vortices.len());
    }
    (p, v)
}

/// A source of 5 a step whose flames live 10 steps (0.2 s), nothing else: the bound is
/// 5 × (10 + 1) (a margin for the order of emission, ageing and death within a step), and
/// the run holds 5 × 9 after each step (nine cohorts once a step's deaths
/// are done).
#[test]
fn a_source_with_a_lifetime_stays_within_its_bound() {
    let src = header(100)
        + "[particles]\nalpha = 1.0\nflame_lifetime = 0.2\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 2.0\nrate = 5\nT0 = 1.0\n";
    let sc = scene(&src);
    let peak = Peak::of(&sc, &sc.rate_locs);
    assert_eq!(peak.particles, 55);
    assert_eq!(peak.vortices, 0);
    assert_eq!(peak.particle_cause.key, "source[0].rate");
    let (p, _) = peaks(&src, 100);
    assert_eq!(p, 45);
    // Without the lifetime, every step's births may live to the end: rate × steps.
    let sc = scene(&src.replace("flame_lifetime = 0.2\n", ""));
    assert_eq!(Peak::of(&sc, &sc.rate_locs).particles, 500);
    // Smoke, or flames that may turn to smoke, have no lifetime.
    let sc = scene(&src.replace(
        "flame_lifetime = 0.2\n",
        "flame_lifetime = 0.2\nsmoke_temp = 0.5\n",
    ));
    assert_eq!(Peak::of(&sc, &sc.rate_locs).particles, 500);
    let sc = scene(&src.replace("rate = 5\n", "rate = 5\nkind = \"smoke\"\n"));
    assert_eq!(Peak::of(&sc, &sc.rate_locs).particles, 500);
}

/// Scripted vortices count one each; random births at most floor(rate dt) + 1 a step.
#[test]
fn vortex_bound_closed_form() {
    let src = header(50)
        + "[vortices.random]\nrate = 100.0\nradius_min = 0.1\nradius_max = 0.2\nv_max_min = 0.5\nv_max_max = 1.0\ngrowth_time = 0.1\ndecay_speed = 1.0\ndeath_speed = 0.5\n\
           [[vortices.scripted]]\nx = 1.0\ny = 1.0\nradius = 0.2\nv_r = 0.5\n";
    let sc = scene(&src);
    // rate dt = 2 -> at most 3 a step; growth 5 steps; decay (1.0 × 0.2 / 0.5 - 0.1) /
    // (1.0 × 0.02) = 15 steps, 16 with each constant an ulp the longer way, + 3: each lives
    // at most 24 steps; + 1 scripted.
    let peak = Peak::of(&sc, &sc.rate_locs);
    assert_eq!(peak.vortices, 3 * 24 + 1);
    assert_eq!(peak.vortex_cause.key, "vortices.random.rate");
    let (_, v) = peaks(&src, 50);
    assert!(
        v as u128 <= peak.vortices,
        "{v} vortices above the bound {}",
        peak.vortices
    );
    // Births average 2 a step, and lives are shorter than the longest: the bound is within
    // a factor of 4 of what the run reaches.
    assert!(
        4 * v as u128 >= peak.vortices,
        "the bound is far off: {v} alive"
    );
}

/// A decay per step of 1.45 ulps in I16F16 rounds to 1: the vortices live half again as
/// long as the exact constants say, and the bound still holds (it takes each constant an
/// ulp the longer way).
#[test]
fn the_vortex_bound_holds_when_the_decay_rounds_down() {
    let src = "name = \"vort\"\nseed = 1\nsteps = 300\ndt = 0.01\n[domain]\nwidth = 100.0\nheight = 100.0\n\
               [vortices.random]\nrate = 500.0\nradius_min = 0.1\nradius_max = 0.1\nv_max_min = 1.0\nv_max_max = 1.0\n\
               growth_time = 0.01\ndecay_speed = 0.0022125\ndeath_speed = 0.978\n\
               region = { x_min = 45.0, y_min = 45.0, x_max = 55.0, y_max = 55.0 }\n";
    let sc = scene(src);
    let peak = Peak::of(&sc, &sc.rate_locs);
    let (_, v) = peaks(src, 300);
    assert!(v > 624, "the case no longer rounds its decay down: {v}");
    assert!(
        v as u128 <= peak.vortices,
        "{v} vortices above the bound {}",
        peak.vortices
    );
}

/// The shipped scenes stay under their bounds over a part of their run (a run of 150
/// steps has its own, smaller bound).
#[test]
fn shipped_scenes_stay_under_their_bounds() {
    for name in ["campfire", "board", "smoky", "pot_moving", "torch"] {
        let src = experiment(name);
        let mut sc = scene(&src);
        sc.steps = 150;
        let peak = Peak::of(&sc, &sc.rate_locs);
        let (p, v) = peaks(&src, 150);
        assert!(
            p as u128 <= peak.particles,
            "{name}: {p} > {}",
            peak.particles
        );
        assert!(
            v as u128 <= peak.vortices,
            "{name}: {v} > {}",
            peak.vortices
        );
        assert!(p > 0, "{name}: no particles");
    }
}

/// A bound equal to the limit passes; one above it is refused at the key of its largest
/// term, with the numbers.
#[test]
fn the_limit_is_inclusive_and_the_refusal_names_the_key() {
    let src = header(100)
        + "[particles]\nalpha = 1.0\nflame_lifetime = 0.2\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 2.0\nrate = 5\nT0 = 1.0\n";
    let sc = scene(&src);
    let peak = Peak::of(&sc, &sc.rate_locs);
    assert!(peak.check("s.toml", 55).is_ok());
    let e = peak.check("s.toml", 54).unwrap_err();
    assert_eq!(e.key, "source[0].rate");
    assert_eq!(
        e.line,
        src.lines().position(|l| l.starts_with("rate = 5")).unwrap() + 1
    );
    assert!(
        e.msg.contains("up to 55 live particles") && e.msg.contains("limit of 54"),
        "{e}"
    );
}
