//! The scene file as TOML gives it: every value with its span, every table closed to
//! unknown keys. Nothing here is checked beyond its type; `load` does the rest.

use serde::Deserialize;
use toml::Spanned;

pub type F = Spanned<f64>;
pub type I = Spanned<i64>;
pub type S = Spanned<String>;
pub type B = Spanned<bool>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub name: Option<S>,
    pub seed: Option<I>,
    pub numeric: Option<S>,
    pub steps: I,
    pub dt: F,
    pub substeps: Option<I>,
    pub domain: Domain,
    pub wind: Option<Wind>,
    pub vortices: Option<Vortices>,
    pub particles: Option<Particles>,
    #[serde(default, rename = "source")]
    pub sources: Vec<Source>,
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<Obstacle>,
    #[serde(default, rename = "fuel")]
    pub fuels: Vec<Fuel>,
    pub output: Option<Output>,
    pub approximations: Option<Approximations>,
    pub render: Option<Render>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Render {
    pub every: I,
    pub width: Option<I>,
    pub exposure: Option<I>,
    pub w: Option<F>,
    pub t_ref: Option<F>,
    pub smoke_t_ref: Option<F>,
    pub l_ref: Option<F>,
    pub k: Option<F>,
    pub flame_ramp: Option<S>,
    pub smoke_ramp: Option<S>,
    pub vortices: Option<B>,
    pub gif: Option<B>,
    pub profile: Option<B>,
    pub arrows: Option<B>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    pub width: F,
    pub height: F,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    pub vx: Option<F>,
    pub vy: Option<F>,
    #[serde(default)]
    pub keys: Vec<WindKey>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindKey {
    pub time: F,
    pub vx: F,
    pub vy: F,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vortices {
    pub random: Option<RandomVortices>,
    #[serde(default)]
    pub scripted: Vec<Vortex>,
    pub self_buoyancy: Option<B>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomVortices {
    pub rate: F,
    pub radius_min: F,
    pub radius_max: F,
    pub size_exponent: Option<F>,
    pub v_max_min: F,
    pub v_max_max: F,
    pub growth_time: F,
    pub decay_speed: F,
    pub death_speed: F,
    pub region: Option<Rect>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rect {
    pub x_min: F,
    pub y_min: F,
    pub x_max: F,
    pub y_max: F,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vortex {
    pub x: F,
    pub y: F,
    pub radius: F,
    pub sign: Option<I>,
    /// Set for a vortex fixed for ever at this speed on its radius.
    pub v_r: Option<F>,
    /// Set (with the three below) for a vortex with a life cycle.
    pub v_max: Option<F>,
    pub growth_time: Option<F>,
    pub decay_speed: Option<F>,
    pub death_speed: Option<F>,
    pub start_time: Option<F>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Particles {
    pub alpha: F,
    pub beta: Option<F>,
    #[serde(rename = "D")]
    pub d: Option<F>,
    #[serde(rename = "H")]
    pub h: Option<F>,
    #[serde(rename = "S")]
    pub s: Option<F>,
    #[serde(rename = "D1")]
    pub d1: Option<F>,
    pub flame_death_temp: Option<F>,
    pub flame_lifetime: Option<F>,
    pub smoke_temp: Option<F>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    pub name: Option<S>,
    pub shape: S,
    pub kind: Option<S>,
    pub rate: I,
    #[serde(rename = "T0")]
    pub t0: F,
    pub x: Option<F>,
    pub y: Option<F>,
    pub jitter: Option<F>,
    pub x_min: Option<F>,
    pub y_min: Option<F>,
    pub x_max: Option<F>,
    pub y_max: Option<F>,
    #[serde(default)]
    pub path: Vec<PathKey>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathKey {
    pub time: F,
    pub x: F,
    pub y: F,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    pub shape: S,
    pub x: Option<F>,
    pub y: Option<F>,
    pub radius: Option<F>,
    pub x_min: Option<F>,
    pub y_min: Option<F>,
    pub x_max: Option<F>,
    pub y_max: Option<F>,
    #[serde(default)]
    pub path: Vec<PathKey>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fuel {
    pub name: Option<S>,
    pub cell: F,
    pub fuel: I,
    pub temp: Option<F>,
    pub ignition: F,
    #[serde(rename = "C_s")]
    pub c_s: F,
    pub h: F,
    pub lambda: F,
    pub c_v: F,
    pub emit: Option<I>,
    #[serde(rename = "T0")]
    pub t0: Option<F>,
    pub solid_when_extinguished: Option<B>,
    pub x_min: Option<F>,
    pub y_min: Option<F>,
    pub x_max: Option<F>,
    pub y_max: Option<F>,
    pub mask: Option<Vec<S>>,
    pub image: Option<S>,
    pub x: Option<F>,
    pub y: Option<F>,
    pub hot: Option<Hot>,
    #[serde(default)]
    pub path: Vec<PoseKey>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Hot {
    pub x_min: F,
    pub y_min: F,
    pub x_max: F,
    pub y_max: F,
    pub temp: F,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseKey {
    pub time: F,
    pub x: F,
    pub y: F,
    pub angle: Option<F>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Approximations {
    pub tail_cutoff: Option<I>,
    pub kernel_table_bits: Option<I>,
    pub field_grid: Option<I>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    pub radius_bins: Option<I>,
    pub radius_edges: Option<Vec<F>>,
    pub trace_particles: Option<Spanned<toml::Value>>,
    pub trace_vortices: Option<Spanned<toml::Value>>,
    pub temp_bins: Option<I>,
    pub fuel_every: Option<I>,
}
