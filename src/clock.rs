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

use crate::input::{Conv, SceneError, Val};
use crate::num::exact::{int, Q};
use crate::num::Real;
use num_traits::One;

#[derive(Clone, Debug)]
pub struct MotionClock<N: Real> {
    pub substeps: u32,
    /// The substep h.
    pub dt: N,
    /// The scene's dt: the drag time 1/C that turns a force into a velocity.
    pub force_dt: N,
    pub alpha: N,
    pub beta: N,
    /// The scene's dt, α and β, exactly: what a clock of other substeps derives from.
    pub inputs: [Val; 3],
}

impl<N: Real> MotionClock<N> {
    /// The clock of `k` substeps for the scene's `dt`, `alpha` and `beta`: h = dt/k,
    /// α' = 1 - (1-α)/k and β' = β/k, each exact and rounded once (k = 1: the scene's
    /// values).
    pub fn derive(inputs: [&Val; 3], k: u32, cv: &Conv) -> Result<Self, SceneError> {
        let [dt, alpha, beta] = inputs;
        let k = k.max(1);
        let force_dt = crate::input::conv::<N>(cv.file, dt)?;
        let (h, a, b) = if k == 1 {
            let c = |v: &Val| crate::input::conv::<N>(cv.file, v);
            (force_dt, c(alpha)?, c(beta)?)
        } else {
            let kq = int(k as i64);
            let one = Q::one();
            (
                cv.derive("substep_dt", "dt / substeps", &[dt], dt.exact() / &kq)?,
                cv.derive(
                    "substep_alpha",
                    "1 - (1 - alpha) / substeps",
                    &[alpha],
                    &one - (&one - alpha.exact()) / &kq,
                )?,
                cv.derive(
                    "substep_beta",
                    "beta / substeps",
                    &[beta],
                    beta.exact() / &kq,
                )?,
            )
        };
        Ok(MotionClock {
            substeps: k,
            dt: h,
            force_dt,
            alpha: a,
            beta: b,
            inputs: [dt.clone(), alpha.clone(), beta.clone()],
        })
    }
}
