use super::{compact, hash_vec};
use crate::hash::{write_all, StateSink};
use crate::num::Real;

/// Flame and smoke particles. `vx, vy` is the velocity computed in the last step: by eq. (6)
/// as written, it moves the particle in the *next* step.
#[derive(Clone, Debug, Default)]
pub struct Particles<N: Real> {
    pub id: Vec<u64>,
    pub kind: Vec<Kind>,
    pub x: Vec<N>,
    pub y: Vec<N>,
    pub vx: Vec<N>,
    pub vy: Vec<N>,
    pub temp: Vec<N>,
    /// Steps lived.
    pub age: Vec<u32>,
}

impl<N: Real> Particles<N> {
    pub fn new() -> Self {
        Particles {
            id: Vec::new(),
            kind: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            vx: Vec::new(),
            vy: Vec::new(),
            temp: Vec::new(),
            age: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    pub fn push(&mut self, id: u64, kind: Kind, x: N, y: N, temp: N) {
        self.id.push(id);
        self.kind.push(kind);
        self.x.push(x);
        self.y.push(y);
        self.vx.push(N::ZERO);
        self.vy.push(N::ZERO);
        self.temp.push(temp);
        self.age.push(0);
    }

    /// Keeps the particles for which `keep[i]`, in order (stable, so ids stay sorted).
    /// Keeps the particles whose `keep` is true, in order; the columns are compacted in
    /// parallel (each is independent, and moving values does no arithmetic).
    pub fn retain(&mut self, keep: &[bool]) {
        let Particles {
            id,
            kind,
            x,
            y,
            vx,
            vy,
            temp,
            age,
        } = self;
        // Nested joins (stack jobs: no allocation per step, as a scope's spawns would be).
        rayon::join(
            || {
                rayon::join(
                    || (compact(id, keep), compact(kind, keep)),
                    || (compact(x, keep), compact(y, keep)),
                )
            },
            || {
                rayon::join(
                    || (compact(vx, keep), compact(vy, keep)),
                    || (compact(temp, keep), compact(age, keep)),
                )
            },
        );
    }

    pub fn hash_into<S: StateSink>(&self, h: &mut S) {
        // Each column in long writes (`write_all`): the bytes of one write per field.
        h.write_len(self.id.len());
        write_all(h, &self.id, 8, |id, b| b.copy_from_slice(&id.to_le_bytes()));
        h.write_len(self.kind.len());
        write_all(h, &self.kind, 1, |k, b| b[0] = k as u8);
        hash_vec(h, &self.x);
        hash_vec(h, &self.y);
        hash_vec(h, &self.vx);
        hash_vec(h, &self.vy);
        hash_vec(h, &self.temp);
        h.write_len(self.age.len());
        write_all(h, &self.age, 4, |a, b| b.copy_from_slice(&a.to_le_bytes()));
    }
}

/// A particle's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Flame = 0,
    Smoke = 1,
}

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Flame => "flame",
            Kind::Smoke => "smoke",
        }
    }

    pub fn by_name(s: &str) -> Option<Kind> {
        match s {
            "flame" => Some(Kind::Flame),
            "smoke" => Some(Kind::Smoke),
            _ => None,
        }
    }
}
