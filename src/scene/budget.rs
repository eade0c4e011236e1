//! What a scene can cost before it runs: an upper bound on the live particles and vortices
//! at any step, from the scene's rates and lifetimes, checked at load against a limit
//! (`--max-particles`), so that a scene whose every key is in range but whose product is
//! absurd is refused with one line instead of running out of memory.
//!
//! The bound, for S steps (each term counts what can be alive at once):
//! - a source emits exactly `rate` particles a step; each lives at most the flame lifetime L
//!   (age >= L dies) if it is a flame that cannot become smoke (no `smoke_temp`), else up to S
//!   steps (smoke and flames without a lifetime leave only through the domain's edge): rate
//!   × min(S, L + 1);
//! - a fuel region emits at most `emit` a step from each of its n cells and at most `fuel`
//!   from each in all (each particle burns one unit): min(n × fuel, n × emit × min(S, L + 1));
//! - random vortices are born at most floor(rate dt) + 1 a step, and each lives at most its
//!   growth (Tc / dt steps) plus its decay: R grows by v_s dt a step from at least R_min, and
//!   the vortex dies once v_max R_0 / R < the death speed, so within
//!   (v_max_max R_max / death_speed - R_min) / (v_s dt) + 1 steps, with each constant moved
//!   by an ulp of the run's format the way that lengthens the life, and two steps more;
//! - a scripted vortex is one vortex.
//!
//! Computed in exact rationals from the scene's decimals (no float), rounded up.

use super::{Scene, SceneError};
use crate::input::Loc;
use crate::num::exact::Q;
use num_traits::{ToPrimitive, Zero};

/// The default of `--max-particles`: about 3 GB of state and buffers in I16F16 (kaen needs
/// about 300 bytes a particle, measured on campfire_100k).
pub const DEFAULT_MAX_PARTICLES: u64 = 10_000_000;

/// The largest term of a bound: where in the scene it comes from.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Cause {
    pub key: String,
    pub loc: Loc,
    /// The term in words, for the message.
    pub what: String,
    pub count: u128,
}

/// Upper bounds on the live particles and vortices, with their largest terms.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Peak {
    pub particles: u128,
    pub vortices: u128,
    pub particle_cause: Cause,
    pub vortex_cause: Cause,
}

/// Where each source's `rate` is (the loaders keep no place for integers).
pub type RateLocs = Vec<Loc>;

fn ceil(q: &Q) -> u128 {
    q.ceil().to_integer().to_u128().unwrap_or(u128::MAX)
}

/// A term into its sum, kept as the cause when it is the largest so far.
fn add(total: &mut u128, largest: &mut Cause, term: Cause) {
    *total = total.saturating_add(term.count);
    if term.count > largest.count {
        *largest = term;
    }
}

impl Peak {
    /// The bound of a scene (`rates`: the place of each source's `rate`).
    pub fn of(sc: &Scene, rates: &RateLocs) -> Peak {
        let s = sc.steps as u128;
        let p = &sc.particles;
        let flame_life = match (&p.smoke_temp, p.flame_lifetime_steps) {
            (None, Some(l)) => s.min(l as u128 + 1),
            _ => s,
        };
        let mut peak = Peak::default();
        for (i, src) in sc.sources.iter().enumerate() {
            let life = match src.kind {
                crate::state::Kind::Flame => flame_life,
                crate::state::Kind::Smoke => s,
            };
            let n = src.rate as u128 * life;
            let what = format!("{} particles a step living up to {life} steps", src.rate);
            let key = format!("source[{i}].rate");
            peak.add_particles(n, key, rates.get(i).copied().unwrap_or_default(), what);
        }
        for (i, f) in sc.fuels.iter().enumerate() {
            let cells = f.cells.len() as u128;
            let total = cells * f.fuel as u128;
            let n = total.min(cells * f.emit as u128 * flame_life);
            let what = format!(
                "{cells} cells emitting {} a step (of {} fuel each) living up to {flame_life} steps",
                f.emit, f.fuel
            );
            peak.add_particles(n, format!("fuel[{i}].emit"), f.loc, what);
        }
        if let Some(r) = &sc.vortices.random {
            let per_step = ceil(&(r.rate.0.exact() * sc.dt.exact())) + 1;
            // The run's constants are these rounded to its format, each by at most an ulp:
            // the bound takes the slowest decay and the farthest reach they allow.
            let bits = crate::with_numeric!(sc.numeric, N => <N as crate::num::Real>::FRAC_BITS);
            let ulp = Q::new(1.into(), num_bigint::BigInt::from(1) << bits);
            let decay = r.decay_speed.0.exact() * sc.dt.exact() - &ulp;
            let death = r.death_speed.exact() - &ulp;
            let reach = (r.v_max_max.exact() + &ulp) * (r.radius_max.exact() + &ulp) / &death
                - (r.radius_min.exact() - &ulp);
            let decay_steps = match decay > Q::zero() && death > Q::zero() {
                false => s,
                // Two steps more for the rounding of v_R = gamma / R against the death speed.
                true => ceil(&(reach / decay)).saturating_add(3),
            };
            let life = s.min((r.growth_steps as u128).saturating_add(decay_steps));
            let n = per_step.saturating_mul(life);
            let what = format!("up to {per_step} births a step living up to {life} steps");
            let v = &r.rate.0;
            peak.add_vortices(n, v.key.clone(), v.loc, what);
        }
        peak.vortices += sc.vortices.scripted.len() as u128;
        peak
    }

    fn add_particles(&mut self, n: u128, key: String, loc: Loc, what: String) {
        add(
            &mut self.particles,
            &mut self.particle_cause,
            Cause {
                key,
                loc,
                what,
                count: n,
            },
        );
    }

    fn add_vortices(&mut self, n: u128, key: String, loc: Loc, what: String) {
        add(
            &mut self.vortices,
            &mut self.vortex_cause,
            Cause {
                key,
                loc,
                what,
                count: n,
            },
        );
    }

    /// The bound of a scene as it will run (after any override of its steps), checked
    /// against the scene's limit.
    pub fn check_scene(sc: &Scene) -> Result<Peak, SceneError> {
        let peak = Peak::of(sc, &sc.rate_locs);
        peak.check(&sc.file, sc.max_particles)?;
        Ok(peak)
    }

    /// Refuses a bound above `limit`, at the key of its largest term.
    pub fn check(&self, file: &str, limit: u64) -> Result<(), SceneError> {
        for (what, n, c) in [
            ("particles", self.particles, &self.particle_cause),
            ("vortices", self.vortices, &self.vortex_cause),
        ] {
            if n > limit as u128 {
                return Err(SceneError {
                    file: file.to_string(),
                    line: c.loc.line.max(1),
                    col: c.loc.col.max(1),
                    key: c.key.clone(),
                    msg: format!(
                        "the scene could hold up to {n} live {what} ({}), above the limit of {limit} (--max-particles): lower the rate, add a lifetime, or raise the limit",
                        c.what
                    ),
                });
            }
        }
        Ok(())
    }
}
