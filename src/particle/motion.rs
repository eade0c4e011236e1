//! One explicit Euler step of eqs. (5)-(8) and (10) for every particle.
//!
//! With M = 1 and C = 1/dt the particle has no inertia:
//! `v(t+dt) = u(x(t)) + (f_c + f_h) dt` and, as eq. (6) is written, `x(t+dt) = x(t) + v(t) dt`
//! with the velocity of the previous step. f_h = (0, H T(t)) (eq. (10)), f_c = S * force sum
//! (eq. (11)), and `T(t+dt) = α T(t) + β heat` (eq. (8)). Everything reads the state at t.
//! On a motion clock of k substeps, positions move by v dt/k, α and β are the clock's, the
//! velocity relaxes towards u + F dt (see `MotionClock`), and the age (counted in scene
//! steps) advances on the last substep only.

use crate::clock::MotionClock;
use crate::num::{sat, Real};
use crate::particle::interaction::Sums;
use crate::particle::ParticleP;
use crate::state::{Kind, Particles};
use rayon::prelude::*;

/// What the step's earlier passes computed for each particle.
pub struct Inputs<'a, N: Real> {
    /// Field velocity at x(t) (vortices plus wind); `None` if the scene has no field.
    pub field: Option<(&'a [N], &'a [N])>,
    /// Neighbour sums; `None` if the scene needs none.
    pub sums: Option<&'a Sums<N>>,
    pub heat: bool,
    pub force: bool,
}

/// Particles per parallel task.
const CHUNK: usize = 4096;

/// Advances every particle, in parallel chunks (each particle reads only its own state and
/// inputs, so the chunks are independent).
pub fn advance<N: Real>(
    ps: &mut Particles<N>,
    k: &ParticleP<N>,
    clock: &MotionClock<N>,
    inp: &Inputs<N>,
    age: bool,
) {
    let chunks =
        ps.x.par_chunks_mut(CHUNK)
            .zip(ps.y.par_chunks_mut(CHUNK))
            .zip(ps.vx.par_chunks_mut(CHUNK))
            .zip(ps.vy.par_chunks_mut(CHUNK))
            .zip(ps.temp.par_chunks_mut(CHUNK))
            .zip(ps.age.par_chunks_mut(CHUNK))
            .zip(ps.kind.par_chunks(CHUNK))
            .enumerate();
    sat::par_for_each(
        chunks,
        |(c, ((((((x, y), vx), vy), temp), age_col), kind))| {
            let cols = Columns {
                kind,
                x,
                y,
                vx,
                vy,
                temp,
                age: age_col,
            };
            advance_chunk(cols, c * CHUNK, k, clock, inp, age)
        },
    );
}

/// One chunk's columns, from particle `base` on.
struct Columns<'a, N> {
    kind: &'a [Kind],
    x: &'a mut [N],
    y: &'a mut [N],
    vx: &'a mut [N],
    vy: &'a mut [N],
    temp: &'a mut [N],
    age: &'a mut [u32],
}

fn advance_chunk<N: Real>(
    ps: Columns<N>,
    base: usize,
    k: &ParticleP<N>,
    clock: &MotionClock<N>,
    inp: &Inputs<N>,
    age: bool,
) {
    let (dt, alpha, beta) = (clock.dt, clock.alpha, clock.beta);
    let (force_dt, subs) = (clock.force_dt, clock.substeps as i64);
    let cool = alpha != N::ONE;
    for o in 0..ps.x.len() {
        let i = base + o;
        let t = ps.temp[o];
        // x(t+dt) = x(t) + v(t) dt
        ps.x[o] = ps.x[o].add(ps.vx[o].mul(dt));
        ps.y[o] = ps.y[o].add(ps.vy[o].mul(dt));
        let (mut ux, mut uy) = match inp.field {
            Some((fx, fy)) => (fx[i], fy[i]),
            None => (N::ZERO, N::ZERO),
        };
        let mut ay = k.c.h.mul(t);
        let mut ax = N::ZERO;
        if let (true, Some(s)) = (inp.force, inp.sums) {
            // Flames are drawn together, smoke spreads: each kind has its own S.
            let sk = match ps.kind[o] {
                Kind::Flame => k.c.s,
                Kind::Smoke => k.c.smoke_s,
            };
            ax = sk.mul(s.fx[i]);
            ay = ay.add(sk.mul(s.fy[i]));
        }
        ux = ux.add(ax.mul(force_dt));
        uy = uy.add(ay.mul(force_dt));
        if subs == 1 {
            ps.vx[o] = ux;
            ps.vy[o] = uy;
        } else {
            // Relaxation towards u + F dt at the rate 1/dt over the substep dt/k.
            ps.vx[o] = ps.vx[o].add(ux.sub(ps.vx[o]).mul_ratio(1, subs));
            ps.vy[o] = ps.vy[o].add(uy.sub(ps.vy[o]).mul_ratio(1, subs));
        }
        let mut nt = if cool { alpha.mul(t) } else { t };
        if let (true, Some(s)) = (inp.heat, inp.sums) {
            nt = nt.add(beta.mul(s.heat[i]));
        }
        ps.temp[o] = nt;
        if age {
            ps.age[o] = ps.age[o].saturating_add(1);
        }
    }
}
