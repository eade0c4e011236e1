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
            ("flame", "1.0", far),
            // Beyond a side at the height of the top edge: a side's death, not the top's.
            ("flame", &format!("-{out}"), "4.0"),
            ("smoke", far, "4.0"),
        ],
    );
    let mut e = engine::<N>(&src);
    for step in 1..=10u32 {
        let r = step_balanced(&mut e);
        assert_eq!(r.particle_births, 14, "{}", N::NAME);
        // Five leave by a side or the bottom, two flames and one smoke through the top (not
        // as many as at the top's height beyond a side, which count as the side's).
        assert_eq!(
            (r.deaths.edge, r.deaths.top_flame, r.deaths.top_smoke),
            (5, 2, 1),
            "{}",
            N::NAME
        );
        assert_eq!(r.particle_deaths, 8);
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
    // floor(75 * 0.02) = 1 a step, plus one more with probability 1/2: 75 in 50 steps on
    // average (standard deviation 3.5; within 4 of them here), and the scripted vortex first.
    assert!((1 + 61..=1 + 89).contains(&total), "{total}");
}

/// Each random vortex's whole life: born growing with v_R = 0, its centre in the birth
/// region, R in [radius_min, radius_max], v_max in [v_max_min, v_max_max), either sign;
/// v_R = v_max k / n after k of n = round(Tc/dt) steps and v_max exactly at n; then R grows
/// by v_s dt a step with v_R R kept, and it dies in the step v_R falls below the death speed.
#[test]
fn random_vortices_live_by_eqs_2_to_4() {
    use kaen::state::Phase;
    use std::collections::BTreeMap;
    let src = format!(
        "{}[vortices.random]\nrate = 50.0\nradius_min = 0.125\nradius_max = 0.375\nv_max_min = 0.25\nv_max_max = 0.5\ngrowth_time = 0.1\ndecay_speed = 0.5\ndeath_speed = 0.2\nregion = {{ x_min = 1.0, y_min = 0.5, x_max = 3.0, y_max = 1.5 }}\n",
        header(200)
    );
    let mut e = engine::<I32F32>(&src);
    // id -> (steps lived, R at birth, v_max, R and v_R R at the end of growth)
    type Life = (u32, f64, f64, Option<(f64, f64)>);
    let mut seen: BTreeMap<u64, Life> = BTreeMap::new();
    let (mut signs, mut deaths) = ([0u32; 2], 0u32);
    let mut centres = Vec::new();
    for _ in 0..200 {
        let before: Vec<u64> = e.world.vortices.id.clone();
        let r = e.step();
        let v = &e.world.vortices;
        let gone = before.iter().filter(|id| !v.id.contains(id)).count() as u32;
        assert_eq!(gone, r.vortex_deaths, "deaths counted");
        deaths += r.vortex_deaths;
        for i in 0..v.len() {
            let (radius, v_r, v_max) =
                (v.radius[i].to_f64(), v.v_r[i].to_f64(), v.v_max[i].to_f64());
            let entry = seen.entry(v.id[i]).or_insert_with(|| {
                assert!((0.125..=0.375).contains(&radius) && (0.25..0.5).contains(&v_max));
                // Born in the region, then moved once by the others' field (under 2 units/s).
                let (x, y) = (v.x[i].to_f64(), v.y[i].to_f64());
                let m = 0.04;
                assert!(
                    (1.0 - m..3.0 + m).contains(&x) && (0.5 - m..1.5 + m).contains(&y),
                    "({x}, {y})"
                );
                centres.push((x, y));
                signs[(v.sign[i] > 0) as usize] += 1;
                (0, radius, v_max, None)
            });
            entry.0 += 1;
            // Born with age 0 at the end of its first step; aged 1 a step after.
            let k = v.age[i];
            assert_eq!(k + 1, entry.0);
            if k < 5 {
                assert_eq!(v.phase[i], Phase::Growing);
                assert_eq!(radius, entry.1, "R constant while growing");
                assert!((v_r - v_max * k as f64 / 5.0).abs() < 1e-8, "k = {k}");
            } else if k == 5 {
                assert_eq!(
                    (v.phase[i], v_r),
                    (Phase::Decaying, v_max),
                    "v_max at Tc exactly"
                );
                entry.3 = Some((radius, v_max * radius));
            } else {
                let (r5, gamma) = entry.3.unwrap();
                let want_r = r5 + (k - 5) as f64 * 0.5 * 0.02;
                assert!((radius - want_r).abs() < 1e-6, "R grows by v_s dt");
                assert!((v_r * radius - gamma).abs() < 1e-6, "v_R R kept");
                assert!(v_r >= 0.2, "alive at {v_r}: below the death speed it dies");
            }
        }
    }
    assert!(signs[0] > 10 && signs[1] > 10, "both signs: {signs:?}");
    // Uniform in the region: the means near its centre (2, 1).
    let n = centres.len() as f64;
    let (mx, my) = centres
        .iter()
        .fold((0.0, 0.0), |a, c| (a.0 + c.0 / n, a.1 + c.1 / n));
    assert!(
        (mx - 2.0).abs() < 0.15 && (my - 1.0).abs() < 0.08,
        "({mx}, {my}) of {n}"
    );
    assert!(deaths > 50, "{deaths} deaths");
}

/// A decaying vortex dies only strictly below its death speed: v_R = v_R R / R reaches the
/// death speed 0.125 exactly at R = 1 (it lives) and falls below it at R = 1.25 (it dies).
#[test]
fn a_vortex_at_its_death_speed_exactly_lives() {
    // v_max 0.5 at R 0.25 (Γ = 0.125) after one step of growth; R grows by
    // v_s dt = 12.5 * 0.02 = 0.25 a step: v_R = 0.25, 1/6, 0.125, 0.1.
    let src = format!(
        "{}[[vortices.scripted]]\nx = 2.0\ny = 2.0\nradius = 0.25\nv_max = 0.5\ngrowth_time = 0.02\ndecay_speed = 12.5\ndeath_speed = 0.125\n",
        header(10)
    );
    let mut e = engine::<I32F32>(&src);
    let mut speeds = Vec::new();
    for _ in 0..6 {
        let r = e.step();
        let v = &e.world.vortices;
        speeds.push((v.v_r.first().map(|s| s.to_f64()), r.vortex_deaths));
    }
    assert_eq!(
        speeds,
        vec![
            (Some(0.0), 0),
            (Some(0.5), 0),
            (Some(0.25), 0),
            (Some(I32F32::ratio(1, 6).to_f64()), 0),
            (Some(0.125), 0),
            (None, 1),
        ]
    );
}
