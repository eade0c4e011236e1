//! The picture (SPEC 5 and 6): unit streamlines drawn as ridge lines into a max Z-buffer,
//! a 3x3 low-pass filter, colour ramps, and the compositing of flame and smoke, eq. (15).
//!
//! Everything is integer arithmetic on values taken from the state once per step
//! (positions to pixels with 8 fractional bits, temperatures to 16-bit intensities), so a
//! run gives the same image bits every time. Rendering is output: it never feeds the state,
//! and a scene without `[render]` collects nothing and draws nothing.

pub mod composite;
pub mod filter;
pub mod ramp;
pub mod raster;
pub mod streamlines;

pub use raster::ZBuffer;

/// Fixed-point pixel coordinates: 8 fractional bits.
pub const SUB: i64 = 256;

/// What the scene asks of the renderer, converted once.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOpts {
    /// A frame every `every` steps.
    pub every: u64,
    pub width: u32,
    pub height: u32,
    /// Steps of streamlines in one frame.
    pub exposure: u32,
    /// Skirt half-width in pixels, Q8.
    pub w: i64,
    /// Intensity: the temperature that gives full intensity, and the length (pixels, Q8) at
    /// which intensity halves (see `streamlines`).
    pub t_ref: crate::num::Decimal,
    /// The same for smoke particles (smoke is cooler; its ramp is its own).
    pub smoke_t_ref: crate::num::Decimal,
    pub l_ref: i64,
    /// eq. (15): t = 1 - k H, k in Q16.
    pub k_q16: i64,
    pub flame_ramp: ramp::Ramp,
    pub smoke_ramp: ramp::Ramp,
    pub vortices: bool,
    pub gif: bool,
    /// Overlay the field's velocity as arrows.
    pub arrows: bool,
    /// Also plot the cross-section of a streamline's ridge against the tent (figure 7).
    pub profile: bool,
}

impl RenderOpts {
    /// The renderer's defaults for a scene without `[render]` (used by `kaen render`).
    pub fn default_for(scene: &crate::scene::Scene) -> RenderOpts {
        let (w, h) = (scene.width.d.to_f64(), scene.height.d.to_f64());
        // The aspect ratio only sizes the image; it never feeds the state.
        let height = ((640.0 * h / w).round() as u32).clamp(16, 4096);
        Self::with_size(640, height)
    }

    /// The defaults of every key (see docs/rendering.md) for a frame of this size.
    pub fn with_size(width: u32, height: u32) -> RenderOpts {
        RenderOpts {
            every: 1,
            width,
            height,
            exposure: 3,
            w: 2 * SUB,
            t_ref: crate::num::Decimal::int(1),
            smoke_t_ref: crate::num::Decimal::int(1),
            l_ref: 4 * SUB,
            k_q16: 65536,
            flame_ramp: ramp::FLAME,
            smoke_ramp: ramp::CHIMNEY,
            vortices: false,
            gif: false,
            profile: false,
            arrows: false,
        }
    }
}
