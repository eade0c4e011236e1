//! The life cycle of a vortex (docs/method.md §2.2-2.5, eqs. (2)-(4)).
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

use crate::domain::Domain;
use crate::input::{Check, Conv, Convert, Rect, SceneError, Tab, Val};
use crate::num::{Decimal, Real};
use crate::rng::Stream;
use crate::state::{NewVortex, Phase, Vortices, World};

crate::section! {
    /// `[vortices.random]`: births by eq. (2), growth (3), decay (4) and death.
    pub struct RandomVortices<V> {
        /// Mean births per unit of simulated time.
        pub rate: V,
        pub radius_min: V,
        pub radius_max: V,
        /// The exponent p of n(R) = N R^p, eq. (2).
        pub size_exponent: V,
        pub v_max_min: V,
        pub v_max_max: V,
        /// Tc in steps (round(Tc / dt), at least 1).
        pub growth_steps: u64,
        pub decay_speed: V,
        pub death_speed: V,
        /// Where centres are born (default: the domain).
        pub region: Rect<V>,
    }
}

impl RandomVortices<Val> {
    pub fn load(t: &Tab, dt: &Val, domain: &Domain<Val>) -> Result<Self, SceneError> {
        let doc = t.doc();
        let growth_time = t.num("growth_time", Check::Positive)?;
        let r = RandomVortices {
            rate: t.num("rate", Check::range("0", "1000000"))?,
            radius_min: t.num("radius_min", Check::Positive)?,
            radius_max: t.num("radius_max", Check::Positive)?,
            size_exponent: t.num_or("size_exponent", "-2", Check::range("-8", "8"))?,
            v_max_min: t.num("v_max_min", Check::Positive)?,
            v_max_max: t.num("v_max_max", Check::Positive)?,
            growth_steps: doc.steps_of(&growth_time, dt, 1)?,
            decay_speed: t.num("decay_speed", Check::Positive)?,
            death_speed: t.num("death_speed", Check::Positive)?,
            region: match t.table("region")? {
                Some(rg) => rg.rect()?,
                None => Rect {
                    x_min: Val::default_of(&t.key("region.x_min"), Decimal::ZERO),
                    y_min: Val::default_of(&t.key("region.y_min"), Decimal::ZERO),
                    x_max: domain.width.clone(),
                    y_max: domain.height.clone(),
                },
            },
        };
        doc.less_eq(&r.radius_min, &r.radius_max)?;
        doc.less_eq(&r.v_max_min, &r.v_max_max)?;
        Ok(r)
    }
}

/// A scripted vortex's life.
#[derive(Clone, Debug, PartialEq)]
pub enum VortexMode<V> {
    /// Constant radius and speed for ever.
    Fixed { v_r: V },
    /// Growth, decay and death like a random vortex.
    Life {
        v_max: V,
        growth_steps: u64,
        decay_speed: V,
        death_speed: V,
    },
}

impl Convert for VortexMode<Val> {
    type In<N: Real> = VortexMode<N>;
    fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<VortexMode<N>, SceneError> {
        Ok(match self {
            VortexMode::Fixed { v_r } => VortexMode::Fixed {
                v_r: v_r.convert(cv)?,
            },
            VortexMode::Life {
                v_max,
                growth_steps,
                decay_speed,
                death_speed,
            } => VortexMode::Life {
                v_max: v_max.convert(cv)?,
                growth_steps: *growth_steps,
                decay_speed: decay_speed.convert(cv)?,
                death_speed: death_speed.convert(cv)?,
            },
        })
    }
}

crate::section! {
    /// `[[vortices.scripted]]`: a vortex the scene places itself.
    pub struct ScriptedVortex<V> {
        pub x: V,
        pub y: V,
        pub radius: V,
        pub sign: i8,
        pub mode: VortexMode<V>,
        pub start_step: u64,
    }
}

impl ScriptedVortex<Val> {
    pub fn load(t: &Tab, dt: &Val) -> Result<Self, SceneError> {
        let doc = t.doc();
        let sign = match t.opt_int("sign", -1, 1)? {
            None | Some(1) => 1,
            Some(-1) => -1,
            Some(_) => return Err(doc.err_at(t.offset(), &t.key("sign"), "must be 1 or -1")),
        };
        let mode = match (t.has("v_r"), t.has("v_max")) {
            (true, false) => VortexMode::Fixed {
                v_r: t.num("v_r", Check::NonNegative)?,
            },
            (false, true) => VortexMode::Life {
                v_max: t.num("v_max", Check::Positive)?,
                growth_steps: doc.steps_of(&t.num("growth_time", Check::Positive)?, dt, 1)?,
                decay_speed: t.num("decay_speed", Check::Positive)?,
                death_speed: t.num("death_speed", Check::Positive)?,
            },
            _ => {
                return Err(t.err_here(
                    "give exactly one of `v_r` (fixed for ever) or `v_max` (with a life cycle)",
                ))
            }
        };
        let start_step = match t.opt_num("start_time", Check::NonNegative)? {
            Some(s) => doc.steps_of(&s, dt, 0)?,
            None => 0,
        };
        Ok(ScriptedVortex {
            x: t.num("x", Check::Any)?,
            y: t.num("y", Check::Any)?,
            radius: t.num("radius", Check::Positive)?,
            sign,
            mode,
            start_step,
        })
    }
}

/// Random births in the run's format: the section and its derived constants.
#[derive(Clone, Debug)]
pub struct RandomP<N: Real> {
    pub c: RandomVortices<N>,
    pub d: BirthConsts<N>,
}

/// Constants derived once from `[vortices.random]`.
#[derive(Clone, Debug)]
pub struct BirthConsts<N: Real> {
    /// Expected births per step (rate * dt).
    pub per_step: N,
    /// v_s * dt: the radius growth per decaying step.
    pub decay_step: N,
    /// Inverse-CDF constants of eq. (2), see [`sample_radius`].
    pub q: N,
    pub inv_q: N,
    pub ratio_pow: N,
    pub ln_ratio: N,
}

impl<N: Real> BirthConsts<N> {
    pub fn of(c: &RandomVortices<N>, dt: N) -> BirthConsts<N> {
        let q = c.size_exponent.add(N::ONE);
        let ln_ratio = c.radius_max.div(c.radius_min).ln();
        // q < 0: ratio_pow = (r_max/r_min)^q in (0, 1];  q > 0: (r_min/r_max)^q.
        let ratio_pow = if q < N::ZERO {
            ln_ratio.mul(q).exp()
        } else {
            ln_ratio.neg().mul(q).exp()
        };
        BirthConsts {
            per_step: c.rate.mul(dt),
            decay_step: c.decay_speed.mul(dt),
            inv_q: if q.is_zero() { N::ZERO } else { N::ONE.div(q) },
            q,
            ratio_pow,
            ln_ratio,
        }
    }
}

/// A scripted vortex in the run's format, with its decay per step (v_s dt) if it decays.
#[derive(Clone, Debug)]
pub struct ScriptedP<N: Real> {
    pub c: ScriptedVortex<N>,
    pub decay_step: N,
}

impl<N: Real> ScriptedP<N> {
    pub fn of(c: ScriptedVortex<N>, dt: N) -> ScriptedP<N> {
        let decay_step = match &c.mode {
            VortexMode::Life { decay_speed, .. } => decay_speed.mul(dt),
            VortexMode::Fixed { .. } => N::ZERO,
        };
        ScriptedP { c, decay_step }
    }
}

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
    let (one, d) = (N::ONE, &r.d);
    let (r_min, r_max) = (r.c.radius_min, r.c.radius_max);
    let radius = if d.q.is_zero() {
        r_min.mul(u.mul(d.ln_ratio).exp())
    } else if d.q < N::ZERO {
        // X in [c, 1], R = r_min X^(1/q)
        let x = one.sub(u.mul(one.sub(d.ratio_pow)));
        r_min.mul(x.ln().mul(d.inv_q).exp())
    } else {
        let x = d.ratio_pow.add(u.mul(one.sub(d.ratio_pow)));
        r_max.mul(x.ln().mul(d.inv_q).exp())
    };
    radius.max(r_min).min(r_max)
}

/// How many random births this step: floor(λ) plus one with probability frac(λ).
fn birth_count<N: Real>(per_step: N, rng: &mut Stream) -> u64 {
    let whole = per_step.floor_i64().max(0);
    let frac = per_step.sub(N::from_int(whole));
    whole as u64 + rng.chance(frac) as u64
}

/// Random births of this step.
pub fn random_births<N: Real>(w: &mut World<N>, r: &RandomP<N>) -> u32 {
    let (c, region) = (&r.c, &r.c.region);
    let n = birth_count(r.d.per_step, &mut w.birth_rng);
    for _ in 0..n {
        let rng = &mut w.birth_rng;
        let x = rng.range(region.x_min, region.x_max);
        let y = rng.range(region.y_min, region.y_max);
        let radius = sample_radius(r, rng.unit());
        let v_max = rng.range(c.v_max_min, c.v_max_max).max(c.v_max_min);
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
                growth_steps: c.growth_steps.min(u32::MAX as u64) as u32,
                decay_step: r.d.decay_step,
                death_speed: c.death_speed,
            },
        );
    }
    n as u32
}

/// Scripted vortices whose start step is the step being computed.
pub fn scripted_births<N: Real>(w: &mut World<N>, scripted: &[ScriptedP<N>]) -> u32 {
    let mut n = 0;
    for sp in scripted {
        let s = &sp.c;
        if s.start_step != w.step {
            continue;
        }
        let (v_r, v_max, phase, growth, decay, death) = match s.mode {
            VortexMode::Fixed { v_r } => (v_r, v_r, Phase::Fixed, 0, N::ZERO, N::ZERO),
            VortexMode::Life {
                v_max,
                growth_steps,
                death_speed,
                ..
            } => (
                N::ZERO,
                v_max,
                Phase::Growing,
                growth_steps.min(u32::MAX as u64) as u32,
                sp.decay_step,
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
