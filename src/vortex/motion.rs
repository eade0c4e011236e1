//! Vortex motion (docs/method.md §2.6): a centre moves with the field at its centre made by the other
//! vortices and the wind (its own field does not act on itself: it is zero there anyway, and
//! the paper leaves it open), plus the particles' buoyancy f_v = (0, H T_c) with
//! `T_c = β Σ_j g_r(|c - x_j|) T_j`, what a particle standing at the centre would receive
//! through eq. (8). Explicit Euler on the state at t: `c(t+dt) = c(t) + (u + f_v dt) dt`
//! (dt: the motion clock's).
//! A centre that leaves the domain dies; one that enters an obstacle bounces (docs/method.md §2.7).

use crate::domain::Domain;
use crate::field::FieldView;
use crate::num::{sat, Real};
use crate::particle::interaction::{heat_at, Neighbours};
use crate::particle::ParticleP;
use crate::state::{Particles, Vortices};
use rayon::prelude::*;

/// The particles a vortex feels, if the scene asks for vortex buoyancy.
pub struct Buoyancy<'a, N: Real, G: Neighbours<N>> {
    pub particles: &'a Particles<N>,
    pub near: &'a G,
    /// β and H (and the kernel of eq. (8)).
    pub k: &'a ParticleP<N>,
    /// The drag time 1/C that turns the force into a velocity (the scene's dt).
    pub force_dt: N,
}

/// Velocities of all vortex centres at t (into `vx`, `vy`).
pub fn velocities<N: Real, G: Neighbours<N>>(
    view: &FieldView<N>,
    wind: (N, N),
    buoy: Option<Buoyancy<N, G>>,
    vx: &mut Vec<N>,
    vy: &mut Vec<N>,
) {
    let n = view.len();
    vx.resize(n, N::ZERO);
    vy.resize(n, N::ZERO);
    let centres = vx.par_iter_mut().zip(vy.par_iter_mut()).enumerate();
    sat::par_for_each(centres, |(i, (ox, oy))| {
        let (fx, fy) = view.velocity_at(view.x[i], view.y[i], Some(i));
        let mut uy = fy.add(wind.1);
        if let Some(b) = &buoy {
            let h = heat_at(b.particles, b.near, b.k, view.x[i], view.y[i]);
            let t_c = b.k.c.beta.mul(h);
            uy = uy.add(b.k.c.h.mul(t_c).mul(b.force_dt));
        }
        *ox = fx.add(wind.0);
        *oy = uy;
    });
}

/// Moves the centres, bounces them off obstacles (`collide` resolves a centre against them
/// and says whether it got out) and removes those that left the domain; returns how many
/// died. `dt` is the motion clock's.
pub fn advance<N: Real>(
    v: &mut Vortices<N>,
    dt: N,
    domain: &Domain<N>,
    vx: &[N],
    vy: &[N],
    collide: &mut impl FnMut(&mut N, &mut N, (N, N)) -> bool,
    keep: &mut Vec<bool>,
) -> u32 {
    keep.clear();
    let mut dead = 0;
    for i in 0..v.len() {
        let prev = (v.x[i], v.y[i]);
        v.x[i] = v.x[i].add(vx[i].mul(dt));
        v.y[i] = v.y[i].add(vy[i].mul(dt));
        let bounced_free = collide(&mut v.x[i], &mut v.y[i], prev);
        let alive = bounced_free && domain.contains(v.x[i], v.y[i]);
        dead += !alive as u32;
        keep.push(alive);
    }
    if dead != 0 {
        v.retain(keep);
    }
    dead
}
