//! The simulation state: plain data, no behaviour beyond bookkeeping and hashing.
//!
//! Particles and vortices are structures of arrays. Ids are never reused, so a trace or an
//! accuracy comparison can match the same particle across runs.

mod particles;
mod tape;
mod vortices;

pub use particles::{Kind, Particles};
pub use tape::{Tape, TapeError};
pub use vortices::{NewVortex, Phase, Vortices};

use crate::fuel::FuelState;
use crate::hash::{StateHasher, StateSink};
use crate::num::Real;
use crate::rng::Stream;

#[derive(Clone, Debug)]
pub struct World<N: Real> {
    /// Steps completed.
    pub step: u64,
    pub particles: Particles<N>,
    pub vortices: Vortices<N>,
    pub next_particle_id: u64,
    pub next_vortex_id: u64,
    /// Random vortex births.
    pub birth_rng: Stream,
    /// One per source, in scene order.
    pub source_rngs: Vec<Stream>,
    /// Fuel and temperature of each fuel region's cells, in scene order.
    pub fuels: Vec<FuelState<N>>,
    /// One per fuel region (where its burning cells emit).
    pub fuel_rngs: Vec<Stream>,
}

impl<N: Real> World<N> {
    /// The state hash: every field of every particle and vortex, the id counters and the
    /// position of every random stream.
    pub fn hash(&self) -> u64 {
        let mut h = StateHasher::new();
        self.write_state(&mut h);
        h.finish()
    }

    /// Every bit of the state, in the hash's order: into the hasher, or onto a tape.
    fn write_state<S: StateSink>(&self, h: &mut S) {
        h.write_u64(self.step);
        h.write_u64(self.next_particle_id);
        h.write_u64(self.next_vortex_id);
        self.particles.hash_into(h);
        self.vortices.hash_into(h);
        self.birth_rng.hash_into(h);
        h.write_len(self.source_rngs.len());
        for r in &self.source_rngs {
            r.hash_into(h);
        }
        h.write_len(self.fuels.len());
        for f in &self.fuels {
            f.hash_into(h);
        }
        for r in &self.fuel_rngs {
            r.hash_into(h);
        }
    }
}

/// The state hash split by component, for finding what made two runs part (`kaen diff`):
/// each covers its part of what [`World::hash`] covers, which stays the one hash of record.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ComponentHashes {
    /// Every field of every particle and the next particle id.
    pub particles: u64,
    /// Every field of every vortex and the next vortex id.
    pub vortices: u64,
    /// Every fuel region's cells.
    pub fuel: u64,
    /// The position of every random stream.
    pub rng: u64,
}

impl ComponentHashes {
    pub const NAMES: [&'static str; 4] = ["particles", "vortices", "fuel", "rng"];

    pub fn values(&self) -> [u64; 4] {
        [self.particles, self.vortices, self.fuel, self.rng]
    }
}

impl<N: Real> World<N> {
    pub fn component_hashes(&self) -> ComponentHashes {
        let of = |f: &dyn Fn(&mut StateHasher)| {
            let mut h = StateHasher::new();
            f(&mut h);
            h.finish()
        };
        ComponentHashes {
            particles: of(&|h| {
                h.write_u64(self.next_particle_id);
                self.particles.hash_into(h);
            }),
            vortices: of(&|h| {
                h.write_u64(self.next_vortex_id);
                self.vortices.hash_into(h);
            }),
            fuel: of(&|h| {
                h.write_len(self.fuels.len());
                for f in &self.fuels {
                    f.hash_into(h);
                }
            }),
            rng: of(&|h| {
                self.birth_rng.hash_into(h);
                h.write_len(self.source_rngs.len());
                for r in self.source_rngs.iter().chain(&self.fuel_rngs) {
                    r.hash_into(h);
                }
            }),
        }
    }
}

pub fn hash_vec<N: Real, S: StateSink>(h: &mut S, v: &[N]) {
    h.write_len(v.len());
    crate::hash::write_all(h, v, N::HASH_BYTES, |x, b| {
        x.hash_bytes(&mut crate::hash::SliceSink(b))
    });
}

/// Keeps the elements whose `keep` flag is set, in order (stable, so ids stay sorted). The
/// runs of kept elements move with one `copy_within` each: few die per step, so the runs are
/// long, and the kept prefix does not move at all.
pub(crate) fn compact<T: Copy>(v: &mut Vec<T>, keep: &[bool]) {
    let n = keep.len();
    let next = |from: usize, kept: bool| {
        keep[from..]
            .iter()
            .position(|&k| k == kept)
            .map_or(n, |p| from + p)
    };
    let (mut w, mut r) = (0, next(0, true));
    while r < n {
        let end = next(r, false);
        if w != r {
            v.copy_within(r..end, w);
        }
        w += end - r;
        r = next(end, true);
    }
    v.truncate(w);
}

#[cfg(test)]
mod tests {
    use super::compact;

    /// Runs of kept and dead elements anywhere (the ends included) keep the order of the kept.
    #[test]
    fn compact_keeps_the_kept_in_order() {
        for mask in 0u32..(1 << 9) {
            let keep: Vec<bool> = (0..9).map(|b| mask >> b & 1 == 1).collect();
            let mut v: Vec<u32> = (0..9).collect();
            compact(&mut v, &keep);
            let want: Vec<u32> = (0..9).filter(|&i| keep[i as usize]).collect();
            assert_eq!(v, want, "mask {mask:09b}");
        }
    }
}
