//! A checked scene in the simulation's number type: every section converted once, and the
//! constants derived from each (by the function of the rule that owns it).
//!
//! Conversion is exact rounding from the decimal text ([`Real::from_decimal`]); a value the
//! format cannot hold is an error at its line.

use super::{OutputOpts, Scene, SceneError};
use crate::domain::Domain;
use crate::field::Wind;
use crate::fuel::FuelP;
use crate::input::{Constant, Conv, Convert};
use crate::num::exact;
use crate::num::Real;
use crate::obstacle::Shape;
use crate::particle::emission::Source;
use crate::particle::ParticleP;
use crate::vortex::life::{BirthConsts, RandomP, ScriptedP};

pub use crate::clock::MotionClock;
pub use crate::input::conv;

#[derive(Clone, Debug)]
pub struct Params<N: Real> {
    pub name: String,
    pub seed: u64,
    pub steps: u64,
    pub dt: N,
    pub domain: Domain<N>,
    pub wind: Option<Wind<N>>,
    pub random: Option<RandomP<N>>,
    pub scripted: Vec<ScriptedP<N>>,
    pub vortex_buoyancy: bool,
    pub p: ParticleP<N>,
    pub sources: Vec<Source<N>>,
    /// Obstacles where they start.
    pub obstacles: Vec<Shape<N>>,
    /// Keyframes of each obstacle's centre (empty: it does not move), parallel to `obstacles`.
    pub obstacle_paths: Vec<Vec<(u64, N, N)>>,
    pub fuels: Vec<FuelP<N>>,
    pub radius_edges: Vec<N>,
    pub output: OutputOpts<N>,
    /// Approximation (off by default): cut the vortices' 1/r tail beyond this many radii.
    pub tail_cutoff: Option<i64>,
    /// The clock of the motion passes (substeps of the scene's dt).
    pub motion: MotionClock<N>,
    /// Approximation (off by default): particles read the vortex field interpolated from
    /// a grid of this many nodes per unit length (`field::SampledField`).
    pub field_grid: Option<i64>,
    /// Every scene value the run converted and every constant it derived, exactly and as
    /// this format holds it (`--explain`, summary.json).
    pub constants: Vec<Constant>,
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
        Self::from_scene_here(sc).map_err(|e| sc.locate(e))
    }

    fn from_scene_here(sc: &Scene) -> Result<Params<N>, SceneError> {
        crate::scene::budget::Peak::check_scene(sc)?;
        let cv = Conv::new(&sc.file);
        let dt: N = sc.dt.convert(&cv)?;
        check_dt(sc, dt)?;
        let v = &sc.vortices;
        let random = match &v.random {
            Some(e) => Some(RandomP {
                c: e.convert(&cv)?,
                d: BirthConsts::derive(e, &sc.dt, &cv)?,
            }),
            None => None,
        };
        let scripted = v
            .scripted
            .iter()
            .map(|e| ScriptedP::derive(e, &sc.dt, &cv))
            .collect::<Result<Vec<_>, _>>()?;
        let pc = &sc.particles;
        let p = ParticleP::derive(pc, &cv)?;
        let motion = MotionClock::derive([&sc.dt, &pc.alpha, &pc.beta], sc.substeps, &cv)?;
        let obstacles = sc
            .obstacles
            .iter()
            .map(|o| Shape::derive(&o.body, &cv))
            .collect::<Result<Vec<_>, _>>()?;
        let obstacle_paths = sc
            .obstacles
            .iter()
            .map(|o| o.path.convert(&cv))
            .collect::<Result<Vec<_>, _>>()?;
        let fuels = sc
            .fuels
            .iter()
            .map(|r| FuelP::derive(r, &sc.dt, &cv))
            .collect::<Result<Vec<_>, SceneError>>()?;
        let output: OutputOpts<N> = sc.output.convert(&cv)?;
        let radius_edges = match &output.radius_edges {
            Some(e) => e.clone(),
            None => default_edges(&random, &scripted, output.radius_bins),
        };
        let mut params = Params {
            name: sc.name.clone(),
            seed: sc.seed,
            steps: sc.steps,
            dt,
            domain: sc.domain.convert(&cv)?,
            wind: sc.wind.convert(&cv)?,
            random,
            scripted,
            vortex_buoyancy: v.self_buoyancy,
            motion,
            p,
            sources: sc.sources.convert(&cv)?,
            obstacles,
            obstacle_paths,
            fuels,
            radius_edges,
            output,
            tail_cutoff: sc.approx.tail_cutoff,
            field_grid: sc.approx.field_grid,
            constants: Vec::new(),
        };
        params.check_overlaps(sc)?;
        if sc.approx.kernel_table_bits.is_some() {
            params.set_kernel_table_bits(sc.approx.kernel_table_bits);
        }
        params.constants = cv.table.into_inner();
        Ok(params)
    }

    /// The constants (scene values and derived) whose rounding to this format loses more than
    /// `limit` of their value, relatively: one line each, naming the key(s).
    pub fn imprecise(&self, limit: f64) -> Vec<String> {
        self.constants
            .iter()
            .filter(|c| c.rel_err() > limit)
            .map(|c| {
                let from = match c.keys.is_empty() {
                    true => String::new(),
                    false => format!(" (from {})", c.keys.join(", ")),
                };
                format!(
                    "`{}`{from} is {} exactly but {} in {}: relative error {:.1e}",
                    c.name,
                    exact::show(&c.exact),
                    exact::show(&c.value),
                    N::NAME,
                    c.rel_err()
                )
            })
            .collect()
    }
}

/// dt, and dt / substeps, must be steps the format represents meaningfully.
fn check_dt<N: Real>(sc: &Scene, dt: N) -> Result<(), SceneError> {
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
    let sub_dt = dt.mul_ratio(1, sc.substeps.max(1) as i64);
    if sub_dt < min_dt::<N>() {
        return Err(too_small(format!("dt / substeps = {}", sub_dt.to_f64())));
    }
    Ok(())
}

/// The radius bins without `[output] radius_edges`: logarithmic over the random births'
/// radii, or the scripted vortices', or [0.01, 1].
fn default_edges<N: Real>(
    random: &Option<RandomP<N>>,
    scripted: &[ScriptedP<N>],
    bins: u32,
) -> Vec<N> {
    let (lo, hi) = match random {
        Some(r) => (r.c.radius_min, r.c.radius_max),
        None if scripted.is_empty() => (N::ratio(1, 100), N::ONE),
        None => {
            let lo = scripted.iter().fold(N::MAX, |a, v| a.min(v.c.radius));
            let hi = scripted.iter().fold(N::ZERO, |a, v| a.max(v.c.radius));
            (lo, hi.max(lo.mul(N::from_int(2))))
        }
    };
    log_edges(lo, hi, bins)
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
        let [dt, alpha, beta] = &self.motion.inputs;
        let cv = Conv::new("");
        let clock = MotionClock::<N>::derive([dt, alpha, beta], k, &cv).map_err(|e| e.msg)?;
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
        use crate::particle::kernel_table::KernelTables;
        self.p.k.tables = match bits {
            Some(b) => KernelTables::with_bits(self.p.c.d1, self.p.k.inv_d1_2, b),
            None => KernelTables::exact(self.p.c.d1, self.p.k.inv_d1_2),
        };
    }

    /// A fuel region may not start inside an obstacle.
    fn check_overlaps(&self, sc: &Scene) -> Result<(), SceneError> {
        for (f, r) in self.fuels.iter().zip(&sc.fuels) {
            let pose = f.pose_at(0);
            for (k, o) in self.obstacles.iter().enumerate() {
                let o = crate::obstacle::shape_at(o, &self.obstacle_paths[k], 0);
                let Some(i) = (0..f.cells.len()).find(|&i| overlaps(f, &pose, i, &o)) else {
                    continue;
                };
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
        Ok(())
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
