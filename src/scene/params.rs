//! A checked scene in the simulation's number type: every constant converted once.
//!
//! Conversion is exact rounding from the decimal text ([`Real::from_decimal`]); a value the
//! format cannot hold is an error at its line. Derived constants (D², 1/D², Rankine birth
//! sampling constants, dt-scaled rates) are computed here, once, in the same format.

use super::*;
use crate::fuel::FuelP;
use crate::num::Real;
use crate::particle::kernel_table::KernelTables;
use crate::particle::kernels::inv_square;
use crate::rng;

#[derive(Clone, Debug)]
pub struct Params<N: Real> {
    pub name: String,
    pub seed: u64,
    pub steps: u64,
    pub dt: N,
    pub width: N,
    pub height: N,
    pub wind: Option<WindP<N>>,
    pub random: Option<RandomP<N>>,
    pub scripted: Vec<ScriptedP<N>>,
    pub vortex_buoyancy: bool,
    pub p: ParticleP<N>,
    pub sources: Vec<SourceP<N>>,
    /// Obstacles where they start.
    pub obstacles: Vec<Shape<N>>,
    /// Keyframes of each obstacle's centre (empty: it does not move), parallel to `obstacles`.
    pub obstacle_paths: Vec<Vec<(u64, N, N)>>,
    pub fuels: Vec<FuelP<N>>,
    pub radius_edges: Vec<N>,
    pub output: OutputOpts,
    /// Approximation (off by default): cut the vortices' 1/r tail beyond this many radii.
    pub tail_cutoff: Option<i64>,
    /// The clock of the motion passes (substeps of the scene's dt).
    pub motion: MotionClock<N>,
    /// Approximation (off by default): particles read the vortex field interpolated from
    /// a grid of this many nodes per unit length (`field::SampledField`).
    pub field_grid: Option<i64>,
}

/// The motion clock (SPEC is open here; the dt ladder of the accuracy study needs it).
/// Events (vortex life and births, emission, smoke, deaths, ages) keep the scene's step; the
/// motion group of passes (field, neighbour sums, particle and vortex motion, collisions)
/// runs `substeps` times a step with h = dt/k, as explicit Euler of the ODEs the paper's
/// per-step rules discretize, so that as k grows the runs converge to one limit:
/// - eq. (8): T' = T - ((1-α)/k) T + (β/k) heat (α and β are per scene step);
/// - eqs. (5)-(7): C = 1/dt is the drag of the scene's dt, a constant, so the velocity
///   relaxes towards u + F dt at the rate 1/dt: v' = v + (u + F dt - v)/k (k = 1: v' =
///   u + F dt, the paper's rule, bit for bit); positions move by v h;
/// - a vortex centre (no velocity of its own) moves by (u + f_v dt) h.
#[derive(Clone, Debug)]
pub struct MotionClock<N: Real> {
    pub substeps: u32,
    /// The substep h.
    pub dt: N,
    /// The scene's dt: the drag time 1/C that turns a force into a velocity.
    pub force_dt: N,
    pub alpha: N,
    pub beta: N,
}

impl<N: Real> MotionClock<N> {
    pub fn new(dt: N, alpha: N, beta: N, k: u32) -> Self {
        let k = k.max(1);
        if k == 1 {
            return MotionClock {
                substeps: 1,
                dt,
                force_dt: dt,
                alpha,
                beta,
            };
        }
        let k64 = k as i64;
        MotionClock {
            substeps: k,
            dt: dt.mul_ratio(1, k64),
            force_dt: dt,
            alpha: N::ONE.sub(N::ONE.sub(alpha).mul_ratio(1, k64)),
            beta: beta.mul_ratio(1, k64),
        }
    }
}

#[derive(Clone, Debug)]
pub struct WindP<N: Real> {
    pub vx: N,
    pub vy: N,
    pub keys: Vec<(u64, N, N)>,
}

#[derive(Clone, Debug)]
pub struct RandomP<N: Real> {
    /// Expected births per step (rate * dt).
    pub per_step: N,
    pub r_min: N,
    pub r_max: N,
    pub exponent: N,
    pub v_lo: N,
    pub v_hi: N,
    pub growth_steps: u64,
    /// v_s * dt: the radius growth per decaying step.
    pub decay_step: N,
    pub death_speed: N,
    pub region: [N; 4],
    /// Inverse-CDF constants of eq. (2), see `vortex::life::sample_radius`.
    pub q: N,
    pub inv_q: N,
    pub ratio_pow: N,
    pub ln_ratio: N,
}

#[derive(Clone, Debug)]
pub enum ModeP<N: Real> {
    Fixed {
        v_r: N,
    },
    Life {
        v_max: N,
        growth_steps: u64,
        decay_step: N,
        death_speed: N,
    },
}

#[derive(Clone, Debug)]
pub struct ScriptedP<N: Real> {
    pub x: N,
    pub y: N,
    pub radius: N,
    pub sign: i8,
    pub mode: ModeP<N>,
    pub start_step: u64,
}

#[derive(Clone, Debug)]
pub struct ParticleP<N: Real> {
    pub alpha: N,
    pub beta: N,
    pub d: N,
    pub d2: N,
    /// 1 / D²: so the kernels need no division per pair.
    pub inv_d2: N,
    pub h: N,
    pub s: N,
    pub d1: N,
    pub d1_2: N,
    pub inv_d1_2: N,
    /// D == D1: one s = d²/D² serves both kernels.
    pub same_range: bool,
    /// 1/D1² >= 1/D² (as the format holds them): a pair beyond D is beyond D1.
    pub d1_within_d: bool,
    /// The kernels over s: exact tables where the format allows (see `kernel_table`).
    pub tables: KernelTables<N>,
    pub flame_death_temp: Option<N>,
    pub lifetime_steps: Option<u64>,
    pub smoke_temp: Option<N>,
}

#[derive(Clone, Debug)]
pub enum SourceShapeP<N: Real> {
    Point { x: N, y: N, jitter: N },
    Box { x0: N, y0: N, x1: N, y1: N },
}

#[derive(Clone, Debug)]
pub struct SourceP<N: Real> {
    pub name: String,
    pub stream: u64,
    pub kind: Kind,
    pub rate: u32,
    pub t0: N,
    pub shape: SourceShapeP<N>,
    pub path: Vec<(u64, N, N)>,
}

/// An obstacle's shape (static for now; moving ones come with paths).
#[derive(Clone, Copy, Debug)]
pub enum Shape<N: Real> {
    Box { x0: N, y0: N, x1: N, y1: N },
    Circle { x: N, y: N, r: N, r2: N },
}

/// Errors of the conversion are scene errors, at the value's line.
pub type ParamError = SceneError;

/// Converts one checked value to `N`, or says at its line that `N` cannot hold it.
pub(crate) fn conv<N: Real>(scene: &Scene, v: &Val) -> Result<N, SceneError> {
    N::from_decimal(v.d).ok_or_else(|| SceneError {
        file: scene.file.clone(),
        line: v.loc.line,
        col: v.loc.col,
        key: v.key.clone(),
        msg: format!(
            "{} is outside the range of the number format {}",
            v.d,
            N::NAME
        ),
    })
}

/// The smallest dt each format represents meaningfully: 64 units in the last place (so dt
/// itself carries at least 6 significant bits and dt-scaled rates are not all rounding).
pub fn min_dt<N: Real>() -> N {
    if N::FRAC_BITS >= 40 {
        N::ratio(1, 1_000_000_000)
    } else {
        N::ratio(64, 1i64 << N::FRAC_BITS)
    }
}

impl<N: Real> Params<N> {
    pub fn from_scene(sc: &Scene) -> Result<Params<N>, SceneError> {
        let c = |v: &Val| conv::<N>(sc, v);
        let dt = c(&sc.dt)?;
        // dt, and dt / substeps, must be steps the format represents meaningfully.
        let too_small = |what: String| SceneError {
            file: sc.file.clone(),
            line: sc.dt.loc.line,
            col: sc.dt.loc.col,
            key: "dt".into(),
            msg: format!(
                "{what} is below the smallest step {} represents meaningfully ({})",
                N::NAME,
                min_dt::<N>().to_f64()
            ),
        };
        if dt < min_dt::<N>() {
            return Err(too_small(sc.dt.d.to_string()));
        }
        let rect = |r: &Rect| -> Result<[N; 4], SceneError> {
            Ok([c(&r.x_min)?, c(&r.y_min)?, c(&r.x_max)?, c(&r.y_max)?])
        };
        let wind = match &sc.wind {
            Some(w) => Some(WindP {
                vx: c(&w.vx)?,
                vy: c(&w.vy)?,
                keys: w
                    .keys
                    .iter()
                    .map(|(s, a, b)| Ok((*s, c(a)?, c(b)?)))
                    .collect::<Result<_, SceneError>>()?,
            }),
            None => None,
        };
        let random = match &sc.random_vortices {
            Some(r) => {
                let r_min = c(&r.radius_min)?;
                let r_max = c(&r.radius_max)?;
                let exponent = c(&r.size_exponent)?;
                let q = exponent.add(N::ONE);
                let ln_ratio = r_max.div(r_min).ln();
                // q < 0: ratio_pow = (r_max/r_min)^q in (0, 1];  q > 0: (r_min/r_max)^q.
                let ratio_pow = if q < N::ZERO {
                    ln_ratio.mul(q).exp()
                } else {
                    ln_ratio.neg().mul(q).exp()
                };
                Some(RandomP {
                    per_step: c(&r.rate)?.mul(dt),
                    r_min,
                    r_max,
                    exponent,
                    v_lo: c(&r.v_max_min)?,
                    v_hi: c(&r.v_max_max)?,
                    growth_steps: r.growth_steps,
                    decay_step: c(&r.decay_speed)?.mul(dt),
                    death_speed: c(&r.death_speed)?,
                    region: rect(&r.region)?,
                    inv_q: if q.is_zero() { N::ZERO } else { N::ONE.div(q) },
                    q,
                    ratio_pow,
                    ln_ratio,
                })
            }
            None => None,
        };
        let scripted = sc
            .scripted_vortices
            .iter()
            .map(|v| {
                Ok(ScriptedP {
                    x: c(&v.x)?,
                    y: c(&v.y)?,
                    radius: c(&v.radius)?,
                    sign: v.sign,
                    start_step: v.start_step,
                    mode: match &v.mode {
                        VortexMode::Fixed { v_r } => ModeP::Fixed { v_r: c(v_r)? },
                        VortexMode::Life {
                            v_max,
                            growth_steps,
                            decay_speed,
                            death_speed,
                        } => ModeP::Life {
                            v_max: c(v_max)?,
                            growth_steps: *growth_steps,
                            decay_step: c(decay_speed)?.mul(dt),
                            death_speed: c(death_speed)?,
                        },
                    },
                })
            })
            .collect::<Result<Vec<_>, SceneError>>()?;
        let pc = &sc.particles;
        let d = c(&pc.d)?;
        let d1 = c(&pc.d1)?;
        let p = ParticleP {
            alpha: c(&pc.alpha)?,
            beta: c(&pc.beta)?,
            d,
            d2: d.mul(d),
            inv_d2: inv_square(d),
            h: c(&pc.h)?,
            s: c(&pc.s)?,
            d1,
            d1_2: d1.mul(d1),
            inv_d1_2: inv_square(d1),
            same_range: d == d1,
            d1_within_d: inv_square(d1) >= inv_square(d),
            tables: KernelTables::exact(d1),
            flame_death_temp: match &pc.flame_death_temp {
                Some(v) => Some(c(v)?),
                None => None,
            },
            lifetime_steps: pc.flame_lifetime_steps,
            smoke_temp: match &pc.smoke_temp {
                Some(v) => Some(c(v)?),
                None => None,
            },
        };
        let (p_alpha, p_beta) = (p.alpha, p.beta);
        let sub_dt = dt.mul_ratio(1, sc.substeps.max(1) as i64);
        if sub_dt < min_dt::<N>() {
            return Err(too_small(format!("dt / substeps = {}", sub_dt.to_f64())));
        }
        let sources = sc
            .sources
            .iter()
            .map(|s| {
                Ok(SourceP {
                    name: s.name.clone(),
                    stream: rng::stream_for(&s.name),
                    kind: s.kind,
                    rate: s.rate,
                    t0: c(&s.t0)?,
                    shape: match &s.shape {
                        SourceShape::Point { x, y, jitter } => SourceShapeP::Point {
                            x: c(x)?,
                            y: c(y)?,
                            jitter: c(jitter)?,
                        },
                        SourceShape::Box(r) => {
                            let [x0, y0, x1, y1] = rect(r)?;
                            SourceShapeP::Box { x0, y0, x1, y1 }
                        }
                    },
                    path: s
                        .path
                        .iter()
                        .map(|(st, a, b)| Ok((*st, c(a)?, c(b)?)))
                        .collect::<Result<_, SceneError>>()?,
                })
            })
            .collect::<Result<Vec<_>, SceneError>>()?;
        let obstacles = sc
            .obstacles
            .iter()
            .map(|o| {
                Ok(match o {
                    Obstacle::Box(r) => {
                        let [x0, y0, x1, y1] = rect(r)?;
                        Shape::Box { x0, y0, x1, y1 }
                    }
                    Obstacle::Circle { x, y, radius } => {
                        let r = c(radius)?;
                        Shape::Circle {
                            x: c(x)?,
                            y: c(y)?,
                            r,
                            r2: r.mul(r),
                        }
                    }
                })
            })
            .collect::<Result<Vec<_>, SceneError>>()?;
        let obstacle_paths = sc
            .obstacle_paths
            .iter()
            .map(|keys| {
                keys.iter()
                    .map(|(st, a, b)| Ok((*st, c(a)?, c(b)?)))
                    .collect::<Result<Vec<_>, SceneError>>()
            })
            .collect::<Result<Vec<_>, SceneError>>()?;
        let fuels = sc
            .fuels
            .iter()
            .map(|r| FuelP::from_region(sc, r, dt))
            .collect::<Result<Vec<_>, SceneError>>()?;
        for (f, r) in fuels.iter().zip(&sc.fuels) {
            let pose = f.pose_at(0);
            for (k, o) in obstacles.iter().enumerate() {
                let o = crate::obstacle::shape_at(o, &obstacle_paths[k], 0);
                if let Some(i) = (0..f.cells.len()).find(|&i| overlaps(f, &pose, i, &o)) {
                    let (x, y) = f.centre_world(&pose, i);
                    return Err(SceneError {
                        file: sc.file.clone(),
                        line: r.loc.line,
                        col: r.loc.col,
                        key: r.key.clone(),
                        msg: format!(
                            "fuel region `{}` overlaps obstacle[{k}] at its start (cell at x = {:.3}, y = {:.3})",
                            r.name,
                            x.to_f64(),
                            y.to_f64()
                        ),
                    });
                }
            }
        }
        let radius_edges = match &sc.output.radius_edges {
            Some(e) => e.iter().map(c).collect::<Result<Vec<_>, _>>()?,
            None => {
                let (lo, hi) = match &random {
                    Some(r) => (r.r_min, r.r_max),
                    None => {
                        let mut lo = N::MAX;
                        let mut hi = N::ZERO;
                        for v in &scripted {
                            lo = lo.min(v.radius);
                            hi = hi.max(v.radius);
                        }
                        if scripted.is_empty() {
                            (N::ratio(1, 100), N::ONE)
                        } else {
                            (lo, hi.max(lo.mul(N::from_int(2))))
                        }
                    }
                };
                log_edges(lo, hi, sc.output.radius_bins)
            }
        };
        let mut params = Params {
            name: sc.name.clone(),
            seed: sc.seed,
            steps: sc.steps,
            dt,
            width: c(&sc.width)?,
            height: c(&sc.height)?,
            wind,
            random,
            scripted,
            vortex_buoyancy: sc.vortex_buoyancy,
            p,
            sources,
            obstacles,
            obstacle_paths,
            fuels,
            radius_edges,
            output: sc.output.clone(),
            tail_cutoff: None,
            motion: MotionClock::new(dt, p_alpha, p_beta, sc.substeps),
            field_grid: sc.approx.field_grid,
        };
        params.tail_cutoff = sc.approx.tail_cutoff;
        if sc.approx.kernel_table_bits.is_some() {
            params.set_kernel_table_bits(sc.approx.kernel_table_bits);
        }
        Ok(params)
    }
}

impl<N: Real> Params<N> {
    /// Runs the motion passes `k` times a step (see [`MotionClock`]); refused where the
    /// scene has bodies placed once per step, or where dt/k is below the format's smallest
    /// meaningful step.
    pub fn set_substeps(&mut self, k: u32) -> Result<(), String> {
        if k > 1 && (!self.fuels.is_empty() || self.obstacle_paths.iter().any(|p| !p.is_empty())) {
            return Err(
                "substeps > 1 is not supported with fuel regions or moving obstacles".into(),
            );
        }
        let clock = MotionClock::new(self.dt, self.p.alpha, self.p.beta, k);
        if clock.dt < min_dt::<N>() {
            return Err(format!(
                "dt / {k} is below the smallest step {} represents meaningfully",
                N::NAME
            ));
        }
        self.motion = clock;
        Ok(())
    }

    /// Approximation (off by default): kernel tables of 2^bits cells in place of the exact
    /// kernels (`None`: back to the exact default).
    pub fn set_kernel_table_bits(&mut self, bits: Option<u32>) {
        self.p.tables = match bits {
            Some(b) => KernelTables::with_bits(self.p.d1, b),
            None => KernelTables::exact(self.p.d1),
        };
    }
}

/// Whether cell i of a region (an unrotated square at its start) overlaps an obstacle's
/// interior: the square's centre and corners, and the obstacle's nearest point, are tested.
fn overlaps<N: Real>(
    f: &FuelP<N>,
    pose: &crate::fuel::geometry::Pose<N>,
    i: usize,
    o: &Shape<N>,
) -> bool {
    let (cx, cy) = f.centre_world(pose, i);
    let h = f.l.mul_ratio(1, 2);
    let (x0, y0, x1, y1) = (cx.sub(h), cy.sub(h), cx.add(h), cy.add(h));
    match *o {
        Shape::Box {
            x0: a,
            y0: b,
            x1: c,
            y1: d,
        } => x0 < c && a < x1 && y0 < d && b < y1,
        Shape::Circle { x, y, r2, .. } => {
            let nx = x.max(x0).min(x1);
            let ny = y.max(y0).min(y1);
            let (dx, dy) = (nx.sub(x), ny.sub(y));
            dx.mul(dx).add(dy.mul(dy)) < r2
        }
    }
}

/// n + 1 logarithmically spaced edges from lo to hi (both included exactly).
pub fn log_edges<N: Real>(lo: N, hi: N, n: u32) -> Vec<N> {
    let l = hi.div(lo).ln();
    let mut e: Vec<N> = (0..=n)
        .map(|k| lo.mul(l.mul_ratio(k as i64, n as i64).exp()))
        .collect();
    e[0] = lo;
    e[n as usize] = hi;
    e
}
