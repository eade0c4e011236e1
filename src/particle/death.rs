//! Death (docs/method.md §3.6): a flame particle dies below its death temperature or at its lifetime
//! (the cut that forms the flame's tips); every particle leaves the simulation at the domain
//! edge (smoke only there).

use super::ParticleConsts;
use crate::domain::Domain;
use crate::num::Real;
use crate::state::{Kind, Particles};

/// Removes the dead; returns how many died.
pub fn remove_dead<N: Real>(
    ps: &mut Particles<N>,
    c: &ParticleConsts<N>,
    domain: &Domain<N>,
    keep: &mut Vec<bool>,
) -> u32 {
    keep.clear();
    let mut dead = 0;
    for i in 0..ps.len() {
        let (x, y) = (ps.x[i], ps.y[i]);
        let outside = !domain.contains(x, y);
        let flame_done = ps.kind[i] == Kind::Flame
            // With a smoke temperature, cooling flames become smoke instead (rule (3)').
            && (c.smoke_temp.is_none() && c.flame_death_temp.is_some_and(|t| ps.temp[i] < t)
                || c.flame_lifetime_steps.is_some_and(|l| ps.age[i] as u64 >= l));
        let alive = !(outside || flame_done);
        dead += !alive as u32;
        keep.push(alive);
    }
    if dead > 0 {
        ps.retain(keep);
    }
    dead
}
