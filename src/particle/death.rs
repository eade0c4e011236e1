//! Death (docs/method.md §3.6): a flame particle dies below its death temperature or at its lifetime
//! (the cut that forms the flame's tips); every particle leaves the simulation at the domain
//! edge (smoke only there).

use super::ParticleConsts;
use crate::domain::Domain;
use crate::num::Real;
use crate::state::{Kind, Particles};
use rayon::prelude::*;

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

/// Why a particle dies.
#[derive(Clone, Copy)]
enum Cause {
    TopFlame,
    TopSmoke,
    Edge,
    Cold,
    Old,
}

impl Deaths {
    fn count(&mut self, cause: Cause) {
        *match cause {
            Cause::TopFlame => &mut self.top_flame,
            Cause::TopSmoke => &mut self.top_smoke,
            Cause::Edge => &mut self.edge,
            Cause::Cold => &mut self.cold,
            Cause::Old => &mut self.old,
        } += 1;
    }

    fn plus(self, o: Deaths) -> Deaths {
        Deaths {
            top_flame: self.top_flame + o.top_flame,
            top_smoke: self.top_smoke + o.top_smoke,
            edge: self.edge + o.edge,
            cold: self.cold + o.cold,
            old: self.old + o.old,
        }
    }
}

/// Particles per parallel task.
const CHUNK: usize = 8192;

/// Removes the dead; returns how many died of each cause. The particles are classified in
/// parallel chunks: only comparisons, so nothing saturates (no `sat::par_for_each` needed),
/// and the counts are sums of integers, the same in any order and at any thread count.
pub fn remove_dead<N: Real>(
    ps: &mut Particles<N>,
    c: &ParticleConsts<N>,
    domain: &Domain<N>,
    keep: &mut Vec<bool>,
) -> Deaths {
    keep.resize(ps.len(), true);
    let ps_ref = &*ps;
    let d = keep
        .par_chunks_mut(CHUNK)
        .enumerate()
        .map(|(k, keep)| classify(ps_ref, c, domain, k * CHUNK, keep))
        .reduce(Deaths::default, Deaths::plus);
    if d.total() != 0 {
        ps.retain(keep);
    }
    d
}

/// Sets `keep` for the particles from index `first` on, and counts the dead by cause.
fn classify<N: Real>(
    ps: &Particles<N>,
    c: &ParticleConsts<N>,
    domain: &Domain<N>,
    first: usize,
    keep: &mut [bool],
) -> Deaths {
    // With a smoke temperature, cooling flames become smoke instead (rule (3)').
    let death_temp = c.flame_death_temp.filter(|_| c.smoke_temp.is_none());
    let mut d = Deaths::default();
    for (o, k) in keep.iter_mut().enumerate() {
        let i = first + o;
        let flame = ps.kind[i] == Kind::Flame;
        let cause = if !domain.contains(ps.x[i], ps.y[i]) {
            Some(match (ps.y[i] > domain.height, flame) {
                (true, true) => Cause::TopFlame,
                (true, false) => Cause::TopSmoke,
                (false, _) => Cause::Edge,
            })
        } else if flame && death_temp.is_some_and(|t| ps.temp[i] < t) {
            Some(Cause::Cold)
        } else if flame
            && c.flame_lifetime_steps
                .is_some_and(|l| ps.age[i] as u64 >= l)
        {
            Some(Cause::Old)
        } else {
            None
        };
        *k = cause.is_none();
        if let Some(cause) = cause {
            d.count(cause);
        }
    }
    d
}
