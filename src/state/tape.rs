//! A world as bytes and back: the checkpoint's tape.
//!
//! The tape is exactly the byte stream the state hash digests ([`World::hash`] feeds the
//! same `hash_into` calls to the hasher), so a tape covers every bit the hash covers, and
//! hashing a tape gives the world's hash. Reading mirrors writing field by field; every
//! length is checked against what is left, so a corrupt tape is an error, never a panic or
//! a huge allocation.

use super::{Kind, Particles, Phase, Vortices, World};
use crate::fuel::{FuelP, FuelState};
use crate::num::Real;
use crate::rng::Stream;

/// What is wrong with a tape.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TapeError(pub String);

impl std::fmt::Display for TapeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Reads a tape front to back.
pub struct Tape<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Tape<'a> {
    pub fn new(b: &'a [u8]) -> Tape<'a> {
        Tape { b, at: 0 }
    }

    pub fn bytes(&mut self, n: usize) -> Result<&'a [u8], TapeError> {
        if self.b.len() - self.at < n {
            return Err(TapeError(format!(
                "ends early: {n} bytes wanted at byte {} of {}",
                self.at,
                self.b.len()
            )));
        }
        let s = &self.b[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }

    pub fn u64(&mut self) -> Result<u64, TapeError> {
        Ok(u64::from_le_bytes(
            self.bytes(8)?.try_into().unwrap_or([0; 8]),
        ))
    }

    pub fn u32(&mut self) -> Result<u32, TapeError> {
        Ok(u32::from_le_bytes(
            self.bytes(4)?.try_into().unwrap_or([0; 4]),
        ))
    }

    pub fn u8(&mut self) -> Result<u8, TapeError> {
        Ok(self.bytes(1)?[0])
    }

    /// A length prefix for a sequence of items of at least `item` bytes each, which must fit
    /// in what is left.
    pub fn len(&mut self, item: usize) -> Result<usize, TapeError> {
        let n = self.u64()?;
        let left = (self.b.len() - self.at) as u64;
        if n.saturating_mul(item.max(1) as u64) > left {
            return Err(TapeError(format!(
                "a length of {n} at byte {} is longer than the rest ({left} bytes)",
                self.at - 8
            )));
        }
        Ok(n as usize)
    }

    /// `n` items read by `f`, after their length prefix (which must be `n` when given).
    pub fn seq<T>(
        &mut self,
        item: usize,
        want: Option<usize>,
        mut f: impl FnMut(&mut Self) -> Result<T, TapeError>,
    ) -> Result<Vec<T>, TapeError> {
        let n = self.len(item)?;
        if want.is_some_and(|w| w != n) {
            return Err(TapeError(format!(
                "a column of {n} entries where {} were expected",
                want.unwrap_or(0)
            )));
        }
        (0..n).map(|_| f(self)).collect()
    }

    pub fn real<N: Real>(&mut self) -> Result<N, TapeError> {
        Ok(N::from_hash_bytes(self.bytes(N::HASH_BYTES)?))
    }

    pub fn reals<N: Real>(&mut self, want: Option<usize>) -> Result<Vec<N>, TapeError> {
        self.seq(N::HASH_BYTES, want, |t| t.real())
    }

    /// The tape is used up.
    pub fn end(&self) -> Result<(), TapeError> {
        match self.b.len() - self.at {
            0 => Ok(()),
            n => Err(TapeError(format!("{n} bytes left over after the state"))),
        }
    }
}

impl<N: Real> World<N> {
    /// The world as its tape: the bytes its hash digests.
    pub fn to_tape(&self) -> Vec<u8> {
        let mut v = Vec::new();
        self.write_state(&mut v);
        v
    }

    /// The world written by [`World::to_tape`], for a run of `params` (which fixes how many
    /// sources and fuel regions, and the cells of each).
    pub fn from_tape(
        b: &[u8],
        params: &crate::scene::params::Params<N>,
    ) -> Result<Self, TapeError> {
        let mut t = Tape::new(b);
        let step = t.u64()?;
        let next_particle_id = t.u64()?;
        let next_vortex_id = t.u64()?;
        let particles = Particles::read_from(&mut t)?;
        let vortices = Vortices::read_from(&mut t)?;
        let birth_rng = Stream::read_from(&mut t)?;
        let source_rngs = t.seq(56, Some(params.sources.len()), Stream::read_from)?;
        let n = params.fuels.len();
        let want: Vec<&FuelP<N>> = params.fuels.iter().collect();
        let mut i = 0;
        let fuels = t.seq(16, Some(n), |t| {
            let f = FuelState::read_from(t, want[i].cells.len());
            i += 1;
            f
        })?;
        let fuel_rngs = (0..n)
            .map(|_| Stream::read_from(&mut t))
            .collect::<Result<Vec<_>, _>>()?;
        t.end()?;
        Ok(World {
            step,
            particles,
            vortices,
            next_particle_id,
            next_vortex_id,
            birth_rng,
            source_rngs,
            fuels,
            fuel_rngs,
        })
    }
}

impl<N: Real> Particles<N> {
    fn read_from(t: &mut Tape) -> Result<Self, TapeError> {
        let id = t.seq(8, None, |t| t.u64())?;
        let n = Some(id.len());
        let kind = t.seq(1, n, |t| match t.u8()? {
            0 => Ok(Kind::Flame),
            1 => Ok(Kind::Smoke),
            k => Err(TapeError(format!(
                "particle kind {k} is neither flame nor smoke"
            ))),
        })?;
        Ok(Particles {
            id,
            kind,
            x: t.reals(n)?,
            y: t.reals(n)?,
            vx: t.reals(n)?,
            vy: t.reals(n)?,
            temp: t.reals(n)?,
            age: t.seq(4, n, |t| t.u32())?,
        })
    }
}

impl<N: Real> Vortices<N> {
    fn read_from(t: &mut Tape) -> Result<Self, TapeError> {
        let id = t.seq(8, None, |t| t.u64())?;
        let n = Some(id.len());
        let (x, y, radius) = (t.reals(n)?, t.reals(n)?, t.reals(n)?);
        let (v_r, v_max, gamma) = (t.reals(n)?, t.reals(n)?, t.reals(n)?);
        let sign = t.seq(1, n, |t| match t.u8()? as i8 {
            s @ (1 | -1) => Ok(s),
            s => Err(TapeError(format!("vortex sign {s} is neither +1 nor -1"))),
        })?;
        let phase = t.seq(1, n, |t| match t.u8()? {
            0 => Ok(Phase::Growing),
            1 => Ok(Phase::Decaying),
            2 => Ok(Phase::Fixed),
            p => Err(TapeError(format!("vortex phase {p} is unknown"))),
        })?;
        Ok(Vortices {
            id,
            x,
            y,
            radius,
            v_r,
            v_max,
            gamma,
            sign,
            phase,
            age: t.seq(4, n, |t| t.u32())?,
            growth_steps: t.seq(4, n, |t| t.u32())?,
            decay_step: t.reals(n)?,
            death_speed: t.reals(n)?,
        })
    }
}
