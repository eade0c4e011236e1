//! The life cycle of a vortex (SPEC 2, eqs. (2)-(4)).
//!
//! - Growth (3) is evaluated in closed form, `v_R = v_max * k / n_c` after k of n_c = round(Tc/dt)
//!   steps, so v_R reaches v_max exactly at Tc and each step adds v_max/n_c = a_c*dt (within
//!   one rounding) with no accumulated drift.
//! - Decay (4) keeps gamma = v_R R fixed from the moment decay starts and sets
//!   `v_R = gamma / R(t+dt)`, which is eq. (4)'s `v_R(t) R(t) / R(t+dt)` with one rounding
//!   per step instead of a rounding that accumulates: |v_R R - gamma| <= R * ulp / 2 + ulp.
//! - Death: a decaying vortex whose v_R falls below its death speed.
//! - Births: random ones with radii drawn from n(R) ∝ R^p (2) on [R_min, R_max] by inverse
//!   CDF, and scripted ones at their start step.

use crate::num::Real;
use crate::rng::Stream;
use crate::scene::params::{ModeP, Params, RandomP};
use crate::state::{NewVortex, Phase, Vortices, World};

/// Advances growth and decay by one step; returns how many vortices died.
pub fn grow_decay_die<N: Real>(v: &mut Vortices<N>, keep: &mut Vec<bool>) -> u32 {
    keep.clear();
    let mut deaths = 0;
    for i in 0..v.len() {
        let mut alive = true;
        match v.phase[i] {
            Phase::Growing => {
                v.age[i] = v.age[i].saturating_add(1);
                let n = v.growth_steps[i].max(1);
                if v.age[i] >= n {
                    v.v_r[i] = v.v_max[i];
                    v.gamma[i] = v.v_max[i].mul(v.radius[i]);
                    v.phase[i] = Phase::Decaying;
                } else {
                    v.v_r[i] = v.v_max[i].mul_ratio(v.age[i] as i64, n as i64);
                }
            }
            Phase::Decaying => {
                v.age[i] = v.age[i].saturating_add(1);
                v.radius[i] = v.radius[i].add(v.decay_step[i]);
                v.v_r[i] = v.gamma[i].div(v.radius[i]);
                if v.v_r[i] < v.death_speed[i] {
                    alive = false;
                    deaths += 1;
                }
            }
            Phase::Fixed => {
                v.age[i] = v.age[i].saturating_add(1);
            }
        }
        keep.push(alive);
    }
    if deaths > 0 {
        v.retain(keep);
    }
    deaths
}

/// A radius from n(R) ∝ R^p on [r_min, r_max], by inverse CDF from u in [0, 1).
pub fn sample_radius<N: Real>(r: &RandomP<N>, u: N) -> N {
    let one = N::ONE;
    let radius = if r.q.is_zero() {
        r.r_min.mul(u.mul(r.ln_ratio).exp())
    } else if r.q < N::ZERO {
        // X in [c, 1], R = r_min X^(1/q)
        let x = one.sub(u.mul(one.sub(r.ratio_pow)));
        r.r_min.mul(x.ln().mul(r.inv_q).exp())
    } else {
        let x = r.ratio_pow.add(u.mul(one.sub(r.ratio_pow)));
        r.r_max.mul(x.ln().mul(r.inv_q).exp())
    };
    radius.max(r.r_min).min(r.r_max)
}

/// How many random births this step: floor(λ) plus one with probability frac(λ).
fn birth_count<N: Real>(per_step: N, rng: &mut Stream) -> u64 {
    let whole = per_step.floor_i64().max(0);
    let frac = per_step.sub(N::from_int(whole));
    whole as u64 + rng.chance(frac) as u64
}

/// Random births of this step.
pub fn random_births<N: Real>(w: &mut World<N>, r: &RandomP<N>) -> u32 {
    let n = birth_count(r.per_step, &mut w.birth_rng);
    for _ in 0..n {
        let rng = &mut w.birth_rng;
        let x = rng.range(r.region[0], r.region[2]);
        let y = rng.range(r.region[1], r.region[3]);
        let radius = sample_radius(r, rng.unit());
        let v_max = rng.range(r.v_lo, r.v_hi).max(r.v_lo);
        let sign = rng.sign();
        let id = w.next_vortex_id;
        w.next_vortex_id += 1;
        w.vortices.push(
            id,
            NewVortex {
                x,
                y,
                radius,
                v_r: N::ZERO,
                v_max,
                sign,
                phase: Phase::Growing,
                growth_steps: r.growth_steps.min(u32::MAX as u64) as u32,
                decay_step: r.decay_step,
                death_speed: r.death_speed,
            },
        );
    }
    n as u32
}

/// Scripted vortices whose start step is the step being computed.
pub fn scripted_births<N: Real>(w: &mut World<N>, p: &Params<N>) -> u32 {
    let mut n = 0;
    for s in &p.scripted {
        if s.start_step != w.step {
            continue;
        }
        let (v_r, v_max, phase, growth, decay, death) = match s.mode {
            ModeP::Fixed { v_r } => (v_r, v_r, Phase::Fixed, 0, N::ZERO, N::ZERO),
            ModeP::Life {
                v_max,
                growth_steps,
                decay_step,
                death_speed,
            } => (
                N::ZERO,
                v_max,
                Phase::Growing,
                growth_steps.min(u32::MAX as u64) as u32,
                decay_step,
                death_speed,
            ),
        };
        let id = w.next_vortex_id;
        w.next_vortex_id += 1;
        w.vortices.push(
            id,
            NewVortex {
                x: s.x,
                y: s.y,
                radius: s.radius,
                v_r,
                v_max,
                sign: s.sign,
                phase,
                growth_steps: growth,
                decay_step: decay,
                death_speed: death,
            },
        );
        n += 1;
    }
    n
}
