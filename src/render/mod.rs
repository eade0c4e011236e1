//! The picture (docs/method.md §5 and §6): unit streamlines drawn as ridge lines into a max Z-buffer,
//! a 3x3 low-pass filter, colour ramps, and the compositing of flame and smoke, eq. (15).
//!
//! Everything is integer arithmetic on values taken from the state once per step
//! (positions to pixels with 8 fractional bits, temperatures to 16-bit intensities), so a
//! run gives the same image bits every time. Rendering is output: it never feeds the state,
//! and a scene without `[render]` collects nothing and draws nothing.

#[cfg(feature = "output")]
pub mod composite;
#[cfg(all(feature = "output", target_arch = "x86_64"))]
mod composite_avx2;
#[cfg(all(feature = "output", target_arch = "x86_64"))]
mod composite_avx512;
#[cfg(feature = "output")]
pub mod filter;
pub mod opts;
pub mod ramp;
#[cfg(feature = "output")]
pub mod raster;
#[cfg(all(feature = "output", target_arch = "x86_64"))]
mod raster_avx2;
#[cfg(all(feature = "output", target_arch = "x86_64"))]
mod raster_avx512;
#[cfg(feature = "output")]
pub mod streamlines;

pub use opts::RenderOpts;
#[cfg(feature = "output")]
pub use snapshot::Snapshot;
#[cfg(feature = "output")]
mod snapshot;
#[cfg(feature = "output")]
pub use raster::ZBuffer;

/// Fixed-point pixel coordinates: 8 fractional bits.
pub const SUB: i64 = 256;
