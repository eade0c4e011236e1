//! The vortices' rules: life cycle (births, growth, decay, death) and motion.

pub mod life;
pub mod motion;

use crate::input::{SceneError, Tab, Val};
use life::{RandomVortices, ScriptedVortex};

crate::section! {
    /// `[vortices]`: random births, the scene's own vortices, and whether the particles'
    /// buoyancy moves vortex centres (paper §2.1 (5), f_v).
    pub struct VortexConsts<V> {
        pub random: Option<RandomVortices<V>>,
        pub scripted: Vec<ScriptedVortex<V>>,
        pub self_buoyancy: bool,
    }
}

impl VortexConsts<Val> {
    /// `[vortices]` (absent: no vortices).
    pub fn load(
        t: Option<Tab>,
        dt: &Val,
        domain: &crate::domain::Domain<Val>,
    ) -> Result<Self, SceneError> {
        let Some(t) = t else {
            return Ok(VortexConsts {
                random: None,
                scripted: Vec::new(),
                self_buoyancy: true,
            });
        };
        let random = match t.table("random")? {
            Some(r) => Some(RandomVortices::load(&r, dt, domain)?),
            None => None,
        };
        let scripted = t
            .tables("scripted")?
            .iter()
            .map(|s| ScriptedVortex::load(s, dt))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(VortexConsts {
            random,
            scripted,
            self_buoyancy: t.bool_or("self_buoyancy", true)?,
        })
    }
}
