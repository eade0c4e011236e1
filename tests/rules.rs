//! Each birth, death and removal rule tested directly, with its counts in the step report:
//! the domain's edges (points exactly on them stay), flame death by temperature (at the
//! threshold exactly) and by lifetime, smoke exempt from both, vortex births and deaths of
//! scripted vortices and their ids, and the particle count balance of every step.

mod common;
use common::*;
use kaen::num::{Real, I16F16, I32F32};
use kaen::scene::Kind;
use kaen::step::Engine;

/// A still world: no wind, no vortices, no buoyancy: a particle stays where it is born.
fn still(particles: &str, sources: &[(&str, &str, &str)]) -> String {
    let mut s = format!("{}[particles]\nalpha = 1.0\n{particles}\n", header(40));
    for (kind, x, y) in sources {
        s += &format!("[[source]]\nshape = \"point\"\nkind = \"{kind}\"\nx = {x}\ny = {y}\nrate = 1\nT0 = 1.0\n");
    }
    s
}

/// The particle count balance of a step: after = before + births - deaths, and the deaths
/// are the sum of their causes.
fn step_balanced<N: Real>(e: &mut Engine<N>) -> kaen::step::StepReport {
    let before = e.world.particles.len() as i64;
    let r = e.step();
    let after = e.world.particles.len() as i64;
    assert_eq!(
        after,
        before + r.particle_births as i64 - r.particle_deaths as i64
    );
    assert_eq!(r.particle_deaths, r.deaths.total() + r.trapped);
    r
}

fn edges<N: Real>() {
    // 2^-10 is exact in every format: just outside each edge of the 4 x 4 domain.
    let out = "0.0009765625";
    let far = "4.0009765625";
    let src = still(
        "",
        &[
            ("flame", "0.0", "2.0"),
            ("flame", "4.0", "2.0"),
            ("flame", "2.0", "0.0"),
            ("flame", "2.0", "4.0"),
            ("smoke", "0.0", "0.0"),
            ("smoke", "4.0", "4.0"),
            ("flame", &format!("-{out}"), "2.0"),
            ("flame", far, "2.0"),
            ("flame", "2.0", &format!("-{out}")),
            ("flame", "2.0", far),
            ("smoke", "2.0", far),
        ],
    );
    let mut e = engine::<N>(&src);
    for step in 1..=10u32 {
        let r = step_balanced(&mut e);
        assert_eq!(r.particle_births, 11, "{}", N::NAME);
        // Three leave by a side or the bottom, one flame and one smoke through the top.
        assert_eq!(
            (r.deaths.edge, r.deaths.top_flame, r.deaths.top_smoke),
            (3, 1, 1),
            "{}",
            N::NAME
        );
        assert_eq!(r.particle_deaths, 5);
        // The six born exactly on an edge or a corner stay.
        assert_eq!(e.world.particles.len() as u32, 6 * step, "{}", N::NAME);
    }
}

#[test]
fn points_on_an_edge_stay_and_beyond_it_leave_by_cause_i16f16() {
    edges::<I16F16>();
}

#[test]
fn points_on_an_edge_stay_and_beyond_it_leave_by_cause_i32f32() {
    edges::<I32F32>();
}

/// alpha = 1/2 and a death temperature of 1/2: a flame is seen at 1/2 exactly (it dies only
/// strictly below) and dies in the step it reaches 1/4; smoke with the same constants lives.
#[test]
fn flames_die_strictly_below_their_death_temperature_and_smoke_does_not() {
    let src = still(
        "flame_death_temp = 0.5",
        &[("flame", "1.0", "1.0"), ("smoke", "3.0", "3.0")],
    )
    .replace("alpha = 1.0", "alpha = 0.5");
    let mut e = engine::<I16F16>(&src);
    let mut seen_at_half = false;
    for step in 1..=12u32 {
        let r = step_balanced(&mut e);
        let ps = &e.world.particles;
        for i in 0..ps.len() {
            if ps.kind[i] == Kind::Flame {
                assert!(
                    ps.temp[i].to_f64() >= 0.5,
                    "a flame at {} lives",
                    ps.temp[i].to_f64()
                );
                seen_at_half |= ps.temp[i].to_f64() == 0.5;
            }
        }
        let smoke = (0..ps.len()).filter(|&i| ps.kind[i] == Kind::Smoke).count() as u32;
        assert_eq!(
            smoke, step,
            "smoke is not culled by the flame's death temperature"
        );
        assert_eq!(r.deaths.cold, r.particle_deaths);
        if step > 3 {
            assert_eq!(
                r.deaths.cold, 1,
                "step {step}: one flame a step reaches 1/4"
            );
        }
    }
    assert!(seen_at_half);
}

/// A lifetime of 5 steps: a flame ages one step in every step it lives (its birth step
/// included), so it is removed at the end of its fifth step: no flame is seen at age 5 or
/// more, one is seen at age 4, and from step 5 on one dies of age each step; smoke has no
/// lifetime.
#[test]
fn flames_die_at_their_lifetime_and_smoke_does_not() {
    let src = still(
        "flame_lifetime = 0.1",
        &[("flame", "1.0", "1.0"), ("smoke", "3.0", "3.0")],
    );
    let mut e = engine::<I16F16>(&src);
    let p = e.params.p.c.flame_lifetime_steps;
    assert_eq!(p, Some(5));
    let mut oldest = 0;
    for step in 1..=15u32 {
        let r = step_balanced(&mut e);
        let ps = &e.world.particles;
        for i in 0..ps.len() {
            if ps.kind[i] == Kind::Flame {
                assert!(ps.age[i] < 5, "a flame of age {} lives", ps.age[i]);
                oldest = oldest.max(ps.age[i]);
            }
        }
        let smoke = (0..ps.len()).filter(|&i| ps.kind[i] == Kind::Smoke).count() as u32;
        assert_eq!(smoke, step);
        assert_eq!(r.deaths.old, r.particle_deaths);
        assert_eq!(r.deaths.old, u32::from(step >= 5), "step {step}");
    }
    assert_eq!(oldest, 4);
}

/// Two scripted vortices with a life cycle: each is born in its start step (one birth in the
/// report, nothing else), gets the next id, and dies in the step its speed falls below its
/// death speed (one death in the report).
#[test]
fn scripted_vortices_are_born_and_die_once_with_the_next_ids() {
    let v = |start: &str| {
        format!("[[vortices.scripted]]\nx = 2.0\ny = 2.0\nradius = 0.2\nv_max = 0.8\ngrowth_time = 0.1\ndecay_speed = 1.0\ndeath_speed = 0.4\nstart_time = {start}\n")
    };
    let src = format!("{}{}{}", header(60), v("0.1"), v("0.3"));
    let mut e = engine::<I16F16>(&src);
    let (mut births, mut deaths) = (Vec::new(), Vec::new());
    for _ in 0..60 {
        let before: Vec<(u64, f64)> = (0..e.world.vortices.len())
            .map(|i| (e.world.vortices.id[i], e.world.vortices.v_r[i].to_f64()))
            .collect();
        let r = e.step();
        let s = e.world.step;
        for _ in 0..r.vortex_births {
            births.push(s);
        }
        for _ in 0..r.vortex_deaths {
            deaths.push(s);
        }
        let v = &e.world.vortices;
        // The ids alive are the ones alive before, less the dead, plus the new, in order.
        let ids: Vec<u64> = v.id.clone();
        assert!(ids.windows(2).all(|w| w[0] < w[1]), "{ids:?}");
        assert_eq!(
            ids.len() as i64,
            before.len() as i64 + r.vortex_births as i64 - r.vortex_deaths as i64
        );
        for i in 0..v.len() {
            assert!(
                v.v_r[i].to_f64() >= 0.4 || v.age[i] as u64 <= 5,
                "a vortex at {} lives",
                v.v_r[i].to_f64()
            );
        }
    }
    // Born in steps round(0.1/dt) = 5 and 15 (reported after the step that made them).
    assert_eq!(births, vec![6, 16], "births");
    assert_eq!(deaths.len(), 2, "deaths {deaths:?}");
    // v_R = 0.8 R0 / R with R growing 0.02 a step from R0 = 0.2 after 5 steps of growth: below
    // 0.4 once R > 0.4, eleven steps into the decay.
    assert_eq!(
        deaths[1] - deaths[0],
        10,
        "the two die the same age apart as they were born"
    );
}

/// Random births: the report's count is the number of new vortices, and ids go on from the
/// scripted ones.
#[test]
fn random_vortex_births_are_counted_and_numbered_in_order() {
    let src = format!(
        "{}[[vortices.scripted]]\nx = 1.0\ny = 1.0\nradius = 0.2\nv_r = 0.3\n[vortices.random]\nrate = 75.0\nradius_min = 0.1\nradius_max = 0.3\nv_max_min = 0.1\nv_max_max = 0.3\ngrowth_time = 0.1\ndecay_speed = 0.5\ndeath_speed = 0.2\n",
        header(50)
    );
    let mut e = engine::<I32F32>(&src);
    let mut next = 0u64;
    let mut total = 0u32;
    for _ in 0..50 {
        let r = e.step();
        let v = &e.world.vortices;
        let new: Vec<u64> = (0..v.len())
            .filter(|&i| v.age[i] == 0)
            .map(|i| v.id[i])
            .collect();
        assert_eq!(new.len() as u32, r.vortex_births);
        for id in new {
            assert_eq!(id, next, "ids are given in birth order");
            next += 1;
        }
        total += r.vortex_births;
    }
    // floor(75 * 0.02) = 1 a step, plus one more with probability 1/2: 50 to 100 in 50 steps,
    // and the scripted vortex first.
    assert!((51..=101).contains(&total), "{total}");
}
