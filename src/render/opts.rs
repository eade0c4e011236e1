//! `[render]`: what the scene asks of the renderer (docs/rendering.md), checked and
//! converted once at load.

use super::{ramp, SUB};
use crate::domain::Domain;
use crate::input::{Check, SceneError, Tab, Val};
use crate::num::Decimal;

/// The most pixels of a frame's side.
pub const MAX_PX: i64 = 4096;

/// What the scene asks of the renderer, converted once.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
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
    /// The GIF's frame time in hundredths of a second, from `gif_fps`; `None`: real time
    /// (dt × every).
    pub gif_delay_cs: Option<u16>,
    /// Overlay the field's velocity as arrows.
    pub arrows: bool,
    /// The domain's width and height, exactly (the pixel mapping's scale).
    pub domain: (Decimal, Decimal),
    /// Also plot the cross-section of a streamline's ridge against the tent (figure 7).
    pub profile: bool,
}

impl RenderOpts {
    /// The renderer's defaults for a scene without `[render]` (used by `kaen render`).
    pub fn default_for(domain: &Domain<Val>) -> RenderOpts {
        let mut o = Self::with_size(640, height_px(640, domain));
        o.domain = (domain.width.d, domain.height.d);
        o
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
            gif_delay_cs: None,
            profile: false,
            arrows: false,
            domain: (Decimal::int(width as i64), Decimal::int(height as i64)),
        }
    }
}

/// The frame's height in pixels for `px` across: the domain's aspect ratio, exactly rounded.
fn height_px(px: i64, d: &Domain<Val>) -> u32 {
    let (w, h) = (d.width.d, d.height.d);
    Decimal {
        mant: h.mant * px as i128 * 10i128.pow(w.scale),
        scale: h.scale,
    }
    .div_round(Decimal {
        mant: w.mant,
        scale: 0,
    })
    .unwrap_or(0)
    .clamp(16, MAX_PX as i128) as u32
}

impl RenderOpts {
    /// `[render]` for a domain of this shape.
    pub fn load(t: &Tab, domain: &Domain<Val>) -> Result<RenderOpts, SceneError> {
        let px = t.int_or("width", 640, 16, MAX_PX)?;
        let q8 = |v: &Val| -> i64 { v.d.to_scaled(8).unwrap_or(0) as i64 };
        let w = t.num_or("w", "2", Check::range("0.25", "64"))?;
        let l_ref = t.num_or("l_ref", "4", Check::range("0.01", "4096"))?;
        let k = t.num_or("k", "1", Check::range("0", "1000"))?;
        let t_ref = t.num_or("t_ref", "1", Check::Positive)?;
        let smoke_t_ref = t.opt_num("smoke_t_ref", Check::Positive)?;
        Ok(RenderOpts {
            every: t.int("every", 1, crate::scene::MAX_STEPS)? as u64,
            width: px as u32,
            height: height_px(px, domain),
            exposure: t.int_or("exposure", 3, 1, 64)? as u32,
            w: q8(&w).max(SUB / 4),
            t_ref: t_ref.d,
            smoke_t_ref: smoke_t_ref.map(|v| v.d).unwrap_or(t_ref.d),
            l_ref: q8(&l_ref).max(1),
            k_q16: k.d.to_scaled(16).unwrap_or(0) as i64,
            flame_ramp: ramp_of(t, "flame_ramp", ramp::FLAME)?,
            smoke_ramp: ramp_of(t, "smoke_ramp", ramp::CHIMNEY)?,
            vortices: t.bool_or("vortices", false)?,
            gif: t.bool_or("gif", true)?,
            gif_delay_cs: t
                .opt_num("gif_fps", Check::range("0.5", "50"))?
                .map(|fps| gif_delay(&fps)),
            profile: t.bool_or("profile", false)?,
            arrows: t.bool_or("arrows", false)?,
            domain: (domain.width.d, domain.height.d),
        })
    }
}

/// 100 / fps hundredths of a second, rounded to the nearest (GIF's unit), from the exact
/// decimal: in [2, 200] for fps in [0.5, 50].
fn gif_delay(fps: &Val) -> u16 {
    use num_traits::ToPrimitive;
    let q = crate::num::exact::Q::from_integer(100.into()) / fps.exact();
    q.round().to_integer().to_u16().unwrap_or(200)
}

fn ramp_of(t: &Tab, key: &str, default: ramp::Ramp) -> Result<ramp::Ramp, SceneError> {
    match t.opt_str(key)? {
        None => Ok(default),
        Some((n, at)) => ramp::by_name(&n).ok_or_else(|| {
            let msg = format!("unknown colour ramp `{n}` (flame, cigarette, chimney)");
            t.doc().err_at(at, &t.key(key), msg)
        }),
    }
}
