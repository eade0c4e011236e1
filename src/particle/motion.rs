//! One explicit Euler step of eqs. (5)-(8) and (10) for every particle.
//!
//! With M = 1 and C = 1/dt the particle has no inertia:
//! `v(t+dt) = u(x(t)) + (f_c + f_h) dt` and, as eq. (6) is written, `x(t+dt) = x(t) + v(t) dt`
//! with the velocity of the previous step. f_h = (0, H T(t)) (eq. (10)), f_c = S * force sum
//! (eq. (11)), and `T(t+dt) = α T(t) + β heat` (eq. (8)). Everything reads the state at t.
//! On a motion clock of k substeps, positions move by v dt/k, α and β are the clock's, the
//! velocity relaxes towards u + F dt (see `MotionClock`), and the age (counted in scene
//! steps) advances on the last substep only.

use crate::num::Real;
use crate::particle::interaction::Sums;
use crate::scene::params::{MotionClock, ParticleP};
use crate::state::Particles;

/// What the step's earlier passes computed for each particle.
pub struct Inputs<'a, N: Real> {
    /// Field velocity at x(t) (vortices plus wind); `None` if the scene has no field.
    pub field: Option<(&'a [N], &'a [N])>,
    /// Neighbour sums; `None` if the scene needs none.
    pub sums: Option<&'a Sums<N>>,
    pub heat: bool,
    pub force: bool,
}

pub fn advance<N: Real>(
    ps: &mut Particles<N>,
    k: &ParticleP<N>,
    clock: &MotionClock<N>,
    inp: &Inputs<N>,
    age: bool,
) {
    let (dt, alpha, beta) = (clock.dt, clock.alpha, clock.beta);
    let (force_dt, subs) = (clock.force_dt, clock.substeps as i64);
    let cool = alpha != N::ONE;
    for i in 0..ps.len() {
        let t = ps.temp[i];
        // x(t+dt) = x(t) + v(t) dt
        ps.x[i] = ps.x[i].add(ps.vx[i].mul(dt));
        ps.y[i] = ps.y[i].add(ps.vy[i].mul(dt));
        let (mut ux, mut uy) = match inp.field {
            Some((fx, fy)) => (fx[i], fy[i]),
            None => (N::ZERO, N::ZERO),
        };
        let mut ay = k.h.mul(t);
        let mut ax = N::ZERO;
        if let (true, Some(s)) = (inp.force, inp.sums) {
            ax = k.s.mul(s.fx[i]);
            ay = ay.add(k.s.mul(s.fy[i]));
        }
        ux = ux.add(ax.mul(force_dt));
        uy = uy.add(ay.mul(force_dt));
        if subs == 1 {
            ps.vx[i] = ux;
            ps.vy[i] = uy;
        } else {
            // Relaxation towards u + F dt at the rate 1/dt over the substep dt/k.
            ps.vx[i] = ps.vx[i].add(ux.sub(ps.vx[i]).mul_ratio(1, subs));
            ps.vy[i] = ps.vy[i].add(uy.sub(ps.vy[i]).mul_ratio(1, subs));
        }
        let mut nt = if cool { alpha.mul(t) } else { t };
        if let (true, Some(s)) = (inp.heat, inp.sums) {
            nt = nt.add(beta.mul(s.heat[i]));
        }
        ps.temp[i] = nt;
        if age {
            ps.age[i] = ps.age[i].saturating_add(1);
        }
    }
}
