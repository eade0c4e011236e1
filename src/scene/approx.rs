//! `[approximations]`: settings that trade accuracy for time (all off unless the scene asks;
//! docs/accuracy.md).

use crate::input::{SceneError, Tab};

#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Approximations {
    /// Cut each vortex's 1/r tail beyond this many radii.
    pub tail_cutoff: Option<i64>,
    /// Kernel tables of 2^bits cells.
    pub kernel_table_bits: Option<u32>,
    /// The field sampled on a grid of this many nodes per unit length.
    pub field_grid: Option<i64>,
}

impl Approximations {
    pub fn load(t: Option<Tab>) -> Result<Self, SceneError> {
        let Some(t) = t else {
            return Ok(Approximations::default());
        };
        let max_bits = crate::particle::kernel_table::MAX_BITS as i64;
        Ok(Approximations {
            tail_cutoff: t.opt_int("tail_cutoff", 1, 1000)?,
            kernel_table_bits: t
                .opt_int("kernel_table_bits", 1, max_bits)?
                .map(|b| b as u32),
            field_grid: t.opt_int("field_grid", 1, 1000)?,
        })
    }

    /// "none", or the approximations in force, for `--explain` and messages.
    pub fn describe(&self) -> String {
        let mut v = Vec::new();
        if let Some(c) = self.tail_cutoff {
            v.push(format!("vortex tail cut off beyond {c} R"));
        }
        if let Some(b) = self.kernel_table_bits {
            v.push(format!("kernel tables of 2^{b} cells"));
        }
        if let Some(n) = self.field_grid {
            v.push(format!("field sampled on a 1/{n} grid"));
        }
        if v.is_empty() {
            "none".into()
        } else {
            v.join(", ")
        }
    }
}
