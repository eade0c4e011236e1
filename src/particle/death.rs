//! Death (docs/method.md §3.6): a flame particle dies below its death temperature or at its lifetime
//! (the cut that forms the flame's tips); every particle leaves the simulation at the domain
//! edge (smoke only there).

use super::ParticleConsts;
use crate::domain::Domain;
use crate::num::Real;
use crate::state::{Kind, Particles};

/// The particles a death pass removed, by cause (each counted once: leaving the domain
/// first, then the death temperature, then the lifetime).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Deaths {
    /// Flames that left through the top (y > height): what a flame taller than the domain
    /// loses.
    pub top_flame: u32,
    /// Smoke that left through the top.
    pub top_smoke: u32,
    /// Left through a side or the bottom.
    pub edge: u32,
    /// Flames below their death temperature (only without a smoke temperature).
    pub cold: u32,
    /// Flames at their lifetime.
    pub old: u32,
}

impl Deaths {
    pub fn total(&self) -> u32 {
        self.top_flame + self.top_smoke + self.edge + self.cold + self.old
    }
}

/// Removes the dead; returns how many died of each cause.
pub fn remove_dead<N: Real>(
    ps: &mut Particles<N>,
    c: &ParticleConsts<N>,
    domain: &Domain<N>,
    keep: &mut Vec<bool>,
) -> Deaths {
    keep.clear();
    let mut d = Deaths::default();
    for i in 0..ps.len() {
        let (x, y) = (ps.x[i], ps.y[i]);
        let flame = ps.kind[i] == Kind::Flame;
        // With a smoke temperature, cooling flames become smoke instead (rule (3)').
        let cold =
            flame && c.smoke_temp.is_none() && c.flame_death_temp.is_some_and(|t| ps.temp[i] < t);
        let old = flame
            && c.flame_lifetime_steps
                .is_some_and(|l| ps.age[i] as u64 >= l);
        let cause = if !domain.contains(x, y) {
            Some(match (y > domain.height, flame) {
                (true, true) => &mut d.top_flame,
                (true, false) => &mut d.top_smoke,
                (false, _) => &mut d.edge,
            })
        } else if cold {
            Some(&mut d.cold)
        } else if old {
            Some(&mut d.old)
        } else {
            None
        };
        let alive = cause.is_none();
        if let Some(n) = cause {
            *n += 1;
        }
        keep.push(alive);
    }
    if d.total() != 0 {
        ps.retain(keep);
    }
    d
}
