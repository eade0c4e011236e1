use super::{compact, hash_vec};
use crate::hash::StateSink;
use crate::num::Real;

/// Where a vortex is in its life cycle (docs/method.md §2.3-2.4, eqs. (3)-(4)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// v_R rises linearly to v_max over `growth_steps`, radius constant (eq. (3)).
    Growing = 0,
    /// Radius grows by `decay_step` a step, v_R = gamma / R (eq. (4)).
    Decaying = 1,
    /// Scripted: radius and speed fixed for ever.
    Fixed = 2,
}

impl Phase {
    pub fn name(self) -> &'static str {
        match self {
            Phase::Growing => "growing",
            Phase::Decaying => "decaying",
            Phase::Fixed => "fixed",
        }
    }
}

/// Rankine vortices (eq. (1)).
#[derive(Clone, Debug, Default)]
pub struct Vortices<N: Real> {
    pub id: Vec<u64>,
    pub x: Vec<N>,
    pub y: Vec<N>,
    pub radius: Vec<N>,
    /// Speed on the radius, v_R.
    pub v_r: Vec<N>,
    pub v_max: Vec<N>,
    /// v_R * R fixed when decay starts: eq. (4) keeps it invariant, so v_R = gamma / R.
    pub gamma: Vec<N>,
    /// +1 counter-clockwise, -1 clockwise.
    pub sign: Vec<i8>,
    pub phase: Vec<Phase>,
    /// Steps since birth.
    pub age: Vec<u32>,
    pub growth_steps: Vec<u32>,
    pub decay_step: Vec<N>,
    pub death_speed: Vec<N>,
}

/// What a new vortex starts with.
pub struct NewVortex<N: Real> {
    pub x: N,
    pub y: N,
    pub radius: N,
    pub v_r: N,
    pub v_max: N,
    pub sign: i8,
    pub phase: Phase,
    pub growth_steps: u32,
    pub decay_step: N,
    pub death_speed: N,
}

impl<N: Real> Vortices<N> {
    pub fn new() -> Self {
        Vortices {
            id: Vec::new(),
            x: Vec::new(),
            y: Vec::new(),
            radius: Vec::new(),
            v_r: Vec::new(),
            v_max: Vec::new(),
            gamma: Vec::new(),
            sign: Vec::new(),
            phase: Vec::new(),
            age: Vec::new(),
            growth_steps: Vec::new(),
            decay_step: Vec::new(),
            death_speed: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.id.len()
    }

    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    pub fn push(&mut self, id: u64, v: NewVortex<N>) {
        self.id.push(id);
        self.x.push(v.x);
        self.y.push(v.y);
        self.radius.push(v.radius);
        self.v_r.push(v.v_r);
        self.v_max.push(v.v_max);
        self.gamma.push(v.v_r.mul(v.radius));
        self.sign.push(v.sign);
        self.phase.push(v.phase);
        self.age.push(0);
        self.growth_steps.push(v.growth_steps);
        self.decay_step.push(v.decay_step);
        self.death_speed.push(v.death_speed);
    }

    pub fn retain(&mut self, keep: &[bool]) {
        compact(&mut self.id, keep);
        compact(&mut self.x, keep);
        compact(&mut self.y, keep);
        compact(&mut self.radius, keep);
        compact(&mut self.v_r, keep);
        compact(&mut self.v_max, keep);
        compact(&mut self.gamma, keep);
        compact(&mut self.sign, keep);
        compact(&mut self.phase, keep);
        compact(&mut self.age, keep);
        compact(&mut self.growth_steps, keep);
        compact(&mut self.decay_step, keep);
        compact(&mut self.death_speed, keep);
    }

    pub fn hash_into<S: StateSink>(&self, h: &mut S) {
        h.write_len(self.id.len());
        for &id in &self.id {
            h.write_u64(id);
        }
        hash_vec(h, &self.x);
        hash_vec(h, &self.y);
        hash_vec(h, &self.radius);
        hash_vec(h, &self.v_r);
        hash_vec(h, &self.v_max);
        hash_vec(h, &self.gamma);
        h.write_len(self.sign.len());
        for &s in &self.sign {
            h.write_u8(s as u8);
        }
        h.write_len(self.phase.len());
        for &p in &self.phase {
            h.write_u8(p as u8);
        }
        h.write_len(self.age.len());
        for &a in &self.age {
            h.write_u32(a);
        }
        h.write_len(self.growth_steps.len());
        for &g in &self.growth_steps {
            h.write_u32(g);
        }
        hash_vec(h, &self.decay_step);
        hash_vec(h, &self.death_speed);
    }
}
