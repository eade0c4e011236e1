//! The particles' rules (paper §2.2): emission, the kernels of eqs. (9) and (12), the
//! neighbour sums of temperature and forces, motion, and death.

pub mod death;
pub mod emission;
pub mod interaction;
mod interaction_avx512;
mod interaction_lanes;
mod interaction_tiles;
pub mod kernel_table;
pub mod kernels;
pub mod motion;
mod motion_lanes;

use crate::input::{Check, Conv, SceneError, Tab, Val};
use crate::num::exact::Q;
use crate::num::{Decimal, Real};
use kernel_table::KernelTables;
use num_traits::{One, Zero};

crate::section! {
    /// `[particles]`: the constants of eqs. (8)-(12) and the flames' death (paper §2.2).
    pub struct ParticleConsts<V> {
        /// α of eq. (8): conservation.
        pub alpha: V,
        /// β of eq. (8): propagation.
        pub beta: V,
        /// D of eq. (9): the range of the heat kernel.
        pub d: V,
        /// H of eq. (10): the rising force per unit of temperature.
        pub h: V,
        /// S of eq. (11) for flame particles: attraction (> 0, drawn in by the rising air).
        pub s: V,
        /// S of eq. (11) for smoke particles: repulsion (< 0, smoke spreading); default S.
        pub smoke_s: V,
        /// D1 of eq. (12): the range of the force kernel (default D).
        pub d1: V,
        pub flame_death_temp: Option<V>,
        /// A flame's lifetime in steps.
        pub flame_lifetime_steps: Option<u64>,
        /// Rule (3)': flames below this temperature become smoke (instead of dying).
        pub smoke_temp: Option<V>,
    }
}

impl ParticleConsts<Val> {
    /// `[particles]` (absent: α = 1 and nothing else).
    pub fn load(t: Option<Tab>, dt: &Val) -> Result<Self, SceneError> {
        let Some(t) = t else {
            let v = |k: &str, d: i64| Val::default_of(&format!("particles.{k}"), Decimal::int(d));
            return Ok(ParticleConsts {
                alpha: v("alpha", 1),
                beta: v("beta", 0),
                d: v("D", 0),
                h: v("H", 0),
                s: v("S", 0),
                smoke_s: v("smoke_S", 0),
                d1: v("D1", 0),
                flame_death_temp: None,
                flame_lifetime_steps: None,
                smoke_temp: None,
            });
        };
        let d = t.num_or("D", "0", Check::NonNegative)?;
        let s = t.num_or("S", "0", Check::Any)?;
        let lifetime = t.opt_num("flame_lifetime", Check::Positive)?;
        let c = ParticleConsts {
            alpha: t.num("alpha", Check::range("0", "16"))?,
            beta: t.num_or("beta", "0", Check::range("-16", "16"))?,
            d1: match t.opt_num("D1", Check::NonNegative)? {
                Some(v) => v,
                None => Val {
                    key: t.key("D1"),
                    ..d.clone()
                },
            },
            d,
            h: t.num_or("H", "0", Check::Any)?,
            smoke_s: match t.opt_num("smoke_S", Check::Any)? {
                Some(v) => v,
                None => Val {
                    key: t.key("smoke_S"),
                    ..s.clone()
                },
            },
            s,
            flame_death_temp: t.opt_num("flame_death_temp", Check::NonNegative)?,
            smoke_temp: t.opt_num("smoke_temp", Check::NonNegative)?,
            flame_lifetime_steps: match lifetime {
                Some(l) => Some(t.doc().steps_of(&l, dt, 1)?),
                None => None,
            },
        };
        c.check_ranges(&t)?;
        Ok(c)
    }

    /// A kernel with a coefficient needs a range.
    fn check_ranges(&self, t: &Tab) -> Result<(), SceneError> {
        let doc = t.doc();
        if !self.beta.is_zero() && self.d.is_zero() {
            let msg = "beta is not zero, so D (the range of eq. (9)) must be greater than zero";
            return Err(doc.err_loc(self.beta.loc, &t.key("D"), msg));
        }
        for s in [&self.s, &self.smoke_s] {
            if !s.is_zero() && self.d1.is_zero() {
                let msg = format!(
                    "{} is not zero, so D1 (the range of eq. (12)) must be greater than zero",
                    s.key
                );
                return Err(doc.err_loc(s.loc, &t.key("D1"), msg));
            }
        }
        Ok(())
    }
}

/// The particles' constants in the run's format: the section, and what is derived from it.
#[derive(Clone, Debug)]
pub struct ParticleP<N: Real> {
    pub c: ParticleConsts<N>,
    pub k: KernelConsts<N>,
}

/// The kernels' constants, derived once from D and D1.
#[derive(Clone, Debug)]
pub struct KernelConsts<N: Real> {
    pub d2: N,
    /// 1 / D²: so the kernels need no division per pair.
    pub inv_d2: N,
    pub d1_2: N,
    pub inv_d1_2: N,
    /// D == D1: one s = d²/D² serves both kernels.
    pub same_range: bool,
    /// 1/D1² >= 1/D² (as the format holds them): a pair beyond D is beyond D1.
    pub d1_within_d: bool,
    /// The kernels over s: exact tables where the format allows (see `kernel_table`).
    pub tables: KernelTables<N>,
}

impl<N: Real> KernelConsts<N> {
    /// D², 1/D², D1², 1/D1², each from the exact D and D1, rounded once (1/D² is 0 where D
    /// is: no kernel).
    pub fn derive(
        e: &ParticleConsts<Val>,
        c: &ParticleConsts<N>,
        cv: &Conv,
    ) -> Result<Self, SceneError> {
        let (d, d1) = (e.d.exact(), e.d1.exact());
        let square = |name, v: &Val, q: &Q| cv.derive::<N>(name, "range²", &[v], q * q);
        let inverse = |name, v: &Val, q: &Q| -> Result<N, SceneError> {
            if q.is_zero() {
                return Ok(N::ZERO);
            }
            cv.derive::<N>(name, "1 / range²", &[v], Q::one() / (q * q))
        };
        let (inv_d2, inv_d1_2) = (
            inverse("inv_D2", &e.d, &d)?,
            inverse("inv_D1_2", &e.d1, &d1)?,
        );
        Ok(KernelConsts {
            d2: square("D2", &e.d, &d)?,
            inv_d2,
            d1_2: square("D1_2", &e.d1, &d1)?,
            inv_d1_2,
            same_range: d == d1,
            d1_within_d: inv_d1_2 >= inv_d2,
            tables: KernelTables::exact(c.d1, inv_d1_2),
        })
    }
}

impl<N: Real> ParticleP<N> {
    pub fn derive(e: &ParticleConsts<Val>, cv: &Conv) -> Result<ParticleP<N>, SceneError> {
        let c: ParticleConsts<N> = crate::input::Convert::convert(e, cv)?;
        Ok(ParticleP {
            k: KernelConsts::derive(e, &c, cv)?,
            c,
        })
    }
}
