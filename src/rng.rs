//! Seeded randomness: ChaCha8, one stream per subsystem, values mapped by our own code.
//!
//! Every subsystem that draws (random vortex births, each source) owns a `ChaCha8Rng` seeded
//! with the scene's `seed` and its own stream number, so adding or removing one effect leaves
//! every other draw unchanged. A source's stream comes from its name, not its position in the
//! file. Only raw `next_u64` is used: the mapping to numbers is ours ([`Real::unit_from_bits`],
//! [`Stream::below`]), so it cannot change under us with a `rand` release.

use crate::hash::StateSink;
use crate::num::Real;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Stream of random vortex births.
pub const STREAM_VORTEX_BIRTHS: u64 = 1;

/// The stream number of a named subsystem (FNV-1a of the name, with the top bit set so it
/// cannot collide with the fixed streams above).
pub fn stream_for(name: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in name.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h | (1 << 63)
}

#[derive(Clone, Debug)]
pub struct Stream {
    rng: ChaCha8Rng,
}

impl Stream {
    pub fn new(seed: u64, stream: u64) -> Stream {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Stream { rng }
    }

    #[inline]
    pub fn bits(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// Uniform in [0, 1).
    pub fn unit<N: Real>(&mut self) -> N {
        N::unit_from_bits(self.bits())
    }

    /// Uniform in [lo, hi).
    pub fn range<N: Real>(&mut self, lo: N, hi: N) -> N {
        let u: N = self.unit();
        lo.add(hi.sub(lo).mul(u))
    }

    /// Uniform integer in [0, n) by a widening multiply (no `usize`, no rejection loop; the
    /// bias is below 2^-32 for any n used here).
    pub fn below(&mut self, n: u64) -> u64 {
        ((self.bits() as u128 * n as u128) >> 64) as u64
    }

    /// +1 or -1 with equal probability.
    pub fn sign(&mut self) -> i8 {
        if self.bits() >> 63 == 0 {
            1
        } else {
            -1
        }
    }

    /// True with probability p (p in [0, 1]).
    pub fn chance<N: Real>(&mut self, p: N) -> bool {
        self.unit::<N>() < p
    }

    /// The stream's full position, for the state hash.
    pub fn hash_into<S: StateSink>(&self, h: &mut S) {
        h.write_bytes(&self.rng.get_seed());
        h.write_u64(self.rng.get_stream());
        h.write_bytes(&self.rng.get_word_pos().to_le_bytes());
    }

    /// The stream written by [`Stream::hash_into`], at the same position.
    pub fn read_from(t: &mut crate::state::Tape) -> Result<Stream, crate::state::TapeError> {
        let seed: [u8; 32] = t.bytes(32)?.try_into().unwrap_or([0; 32]);
        let stream = t.u64()?;
        let pos = u128::from_le_bytes(t.bytes(16)?.try_into().unwrap_or([0; 16]));
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(stream);
        rng.set_word_pos(pos);
        Ok(Stream { rng })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pins the generator: if `rand_chacha` or our seeding changed, every golden hash would
    /// move, and this test says why.
    #[test]
    fn golden_first_outputs() {
        let mut s = Stream::new(42, STREAM_VORTEX_BIRTHS);
        let got: Vec<u64> = (0..4).map(|_| s.bits()).collect();
        assert_eq!(got, GOLDEN_42_1);
        let mut t = Stream::new(42, stream_for("campfire"));
        assert_ne!(t.bits(), GOLDEN_42_1[0]);
    }

    const GOLDEN_42_1: [u64; 4] = [
        13222472167927179408,
        3078952320862533021,
        8898984633443201687,
        15610855884041310734,
    ];

    #[test]
    fn streams_are_independent_of_each_other() {
        let mut a = Stream::new(7, 1);
        let mut b = Stream::new(7, 2);
        let xa: Vec<u64> = (0..8).map(|_| a.bits()).collect();
        let xb: Vec<u64> = (0..8).map(|_| b.bits()).collect();
        assert_ne!(xa, xb);
        // Drawing from b does not move a.
        let mut a2 = Stream::new(7, 1);
        let _ = Stream::new(7, 2).bits();
        assert_eq!(a2.bits(), xa[0]);
    }

    #[test]
    fn below_stays_in_range() {
        let mut s = Stream::new(1, 3);
        for n in [1u64, 2, 3, 10, 1000] {
            for _ in 0..1000 {
                assert!(s.below(n) < n);
            }
        }
    }
}
