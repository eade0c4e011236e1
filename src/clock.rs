//! The motion clock: the substeps on which the motion passes run (the paper's scheme is one
//! substep a step; the dt ladder of the accuracy study needs more).
//!
//! Events (vortex life and births, emission, smoke, deaths, ages) keep the scene's step; the
//! motion group of passes (field, neighbour sums, particle and vortex motion, collisions)
//! runs `substeps` times a step with h = dt/k, as explicit Euler of the ODEs the paper's
//! per-step rules discretize, so that as k grows the runs converge to one limit:
//! - eq. (8): T' = T - ((1-α)/k) T + (β/k) heat (α and β are per scene step);
//! - eqs. (5)-(7): C = 1/dt is the drag of the scene's dt, a constant, so the velocity
//!   relaxes towards u + F dt at the rate 1/dt: v' = v + (u + F dt - v)/k (k = 1: v' =
//!   u + F dt, the paper's rule, bit for bit); positions move by v h;
//! - a vortex centre (no velocity of its own) moves by (u + f_v dt) h.

use crate::num::Real;

#[derive(Clone, Debug)]
pub struct MotionClock<N: Real> {
    pub substeps: u32,
    /// The substep h.
    pub dt: N,
    /// The scene's dt: the drag time 1/C that turns a force into a velocity.
    pub force_dt: N,
    pub alpha: N,
    pub beta: N,
}

impl<N: Real> MotionClock<N> {
    pub fn new(dt: N, alpha: N, beta: N, k: u32) -> Self {
        let k = k.max(1);
        if k == 1 {
            return MotionClock {
                substeps: 1,
                dt,
                force_dt: dt,
                alpha,
                beta,
            };
        }
        let k64 = k as i64;
        MotionClock {
            substeps: k,
            dt: dt.mul_ratio(1, k64),
            force_dt: dt,
            alpha: N::ONE.sub(N::ONE.sub(alpha).mul_ratio(1, k64)),
            beta: beta.mul_ratio(1, k64),
        }
    }
}
