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
use crate::input::{Check, Conv, Convert, Exact, Rect, SceneError, Tab, Val};
use crate::num::exact::{self, Q};
use crate::num::{Decimal, Real};
use crate::rng::Stream;
use crate::state::{NewVortex, Phase, Vortices, World};
use num_traits::{One, Signed, ToPrimitive, Zero};

crate::section! {
    /// `[vortices.random]`: births by eq. (2), growth (3), decay (4) and death.
    pub struct RandomVortices<V> {
        /// Mean births per unit of simulated time (enters only `per_step`, exactly).
        pub rate: Exact,
        pub radius_min: V,
        pub radius_max: V,
        /// The exponent p of n(R) = N R^p, eq. (2).
        pub size_exponent: V,
        pub v_max_min: V,
        pub v_max_max: V,
        /// Tc in steps (round(Tc / dt), at least 1).
        pub growth_steps: u64,
        /// v_s (enters only `decay_step`, exactly).
        pub decay_speed: Exact,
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
            rate: Exact(t.num("rate", Check::range("0", "1000000"))?),
            radius_min: t.num("radius_min", Check::Positive)?,
            radius_max: t.num("radius_max", Check::Positive)?,
            size_exponent: t.num_or("size_exponent", "-2", Check::range("-8", "8"))?,
            v_max_min: t.num("v_max_min", Check::Positive)?,
            v_max_max: t.num("v_max_max", Check::Positive)?,
            growth_steps: doc.steps_of(&growth_time, dt, 1)?,
            decay_speed: Exact(t.num("decay_speed", Check::Positive)?),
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
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum VortexMode<V> {
    /// Constant radius and speed for ever.
    Fixed { v_r: V },
    /// Growth, decay and death like a random vortex.
    Life {
        v_max: V,
        growth_steps: u64,
        decay_speed: Exact,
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
                decay_speed: decay_speed.clone(),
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
                decay_speed: Exact(t.num("decay_speed", Check::Positive)?),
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
    /// Each from the scene's exact values, rounded once: rate dt, v_s dt, q = p + 1, 1/q,
    /// ln(R_max/R_min) and the ratio's power (exact for an integer q, else by the integer
    /// exp and ln of `qmath`, to about 2^-48).
    pub fn derive(e: &RandomVortices<Val>, dt: &Val, cv: &Conv) -> Result<Self, SceneError> {
        let (rate, vs) = (&e.rate.0, &e.decay_speed.0);
        let (p, rmin, rmax) = (&e.size_exponent, &e.radius_min, &e.radius_max);
        let q = p.exact() + Q::one();
        let ratio = rmax.exact() / rmin.exact();
        let ln_ratio = exact::ln(&ratio).unwrap_or_default();
        // q < 0: ratio_pow = (r_max/r_min)^q in (0, 1];  q > 0: (r_min/r_max)^q.
        let pow = if q.is_integer() {
            let n = q.to_integer().to_i32().unwrap_or(0);
            let base = if q.is_negative() {
                ratio.clone()
            } else {
                ratio.recip()
            };
            exact::powi(&base, n)
        } else {
            exact::exp(&-(q.abs() * &ln_ratio)).unwrap_or_default()
        };
        Ok(BirthConsts {
            per_step: cv.derive(
                "per_step",
                "rate * dt",
                &[rate, dt],
                rate.exact() * dt.exact(),
            )?,
            decay_step: cv.derive(
                "decay_step",
                "decay_speed * dt",
                &[vs, dt],
                vs.exact() * dt.exact(),
            )?,
            inv_q: match q.is_zero() {
                true => N::ZERO,
                false => cv.derive("inv_q", "1 / (size_exponent + 1)", &[p], q.recip())?,
            },
            q: cv.derive("q", "size_exponent + 1", &[p], q)?,
            ratio_pow: cv.derive(
                "ratio_pow",
                "(radius_max / radius_min)^-|q|",
                &[rmax, rmin],
                pow,
            )?,
            ln_ratio: cv.derive(
                "ln_ratio",
                "ln(radius_max / radius_min)",
                &[rmax, rmin],
                ln_ratio,
            )?,
        })
    }
}

/// A scripted vortex in the run's format, with its decay per step (v_s dt) if it decays.
#[derive(Clone, Debug)]
pub struct ScriptedP<N: Real> {
    pub c: ScriptedVortex<N>,
    pub decay_step: N,
}

impl<N: Real> ScriptedP<N> {
    /// The vortex in the run's format with its v_s dt, exact and rounded once.
    pub fn derive(e: &ScriptedVortex<Val>, dt: &Val, cv: &Conv) -> Result<Self, SceneError> {
        let decay_step = match &e.mode {
            VortexMode::Life { decay_speed, .. } => {
                let vs = &decay_speed.0;
                cv.derive(
                    "decay_step",
                    "decay_speed * dt",
                    &[vs, dt],
                    vs.exact() * dt.exact(),
                )?
            }
            VortexMode::Fixed { .. } => N::ZERO,
        };
        Ok(ScriptedP {
            c: e.convert(cv)?,
            decay_step,
        })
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
    if deaths != 0 {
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
    // The inverse CDF's rounding can land a unit beyond the range: brought back, and counted
    // as a saturation.
    let inside = radius.max(r_min).min(r_max);
    if inside != radius {
        crate::num::sat::hit();
    }
    inside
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
        // lo + (hi - lo) u with u >= 0: never below lo (a saturation of the difference is
        // counted by `sub`).
        let v_max = rng.range(c.v_max_min, c.v_max_max);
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
