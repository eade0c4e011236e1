//! The particles' rules (SPEC 3): emission, the kernels of eqs. (9) and (12), the neighbour
//! sums of temperature and forces, motion, and death.

pub mod death;
pub mod emission;
pub mod interaction;
mod interaction_avx512;
pub mod kernel_table;
pub mod kernels;
pub mod motion;
