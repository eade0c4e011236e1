//! The vortices' rules: life cycle (births, growth, decay, death) and motion.

pub mod life;
pub mod motion;
