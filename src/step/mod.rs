//! The engine: a world, its parameters and the plan of passes, stepped one step at a time.

pub mod plan;

pub use plan::{Pass, Plan};

use crate::field::{self, FieldView, SampledField};
use crate::fuel::geometry::Pose;
use crate::fuel::{self as fuelmod, collide::Hit, FuelState};
use crate::grid::Grid;
use crate::num::{sat, Real};
use crate::obstacle;
use crate::particle::interaction::{self, Sums, Wanted};
use crate::particle::{death, emission, motion};
use crate::rng::{Stream, STREAM_VORTEX_BIRTHS};
use crate::scene::params::{Params, Shape};
use crate::scene::Kind;
use crate::state::{Particles, Vortices, World};
use crate::vortex::{life, motion as vmotion};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// What happened in one step (not state: the counts of the step just taken).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepReport {
    pub vortex_births: u32,
    pub vortex_deaths: u32,
    pub particle_births: u32,
    pub particle_deaths: u32,
    pub saturations: u64,
}

/// What one motion substep did.
#[derive(Clone, Copy, Debug, Default)]
struct MotionReport {
    vortex_deaths: u32,
    trapped: u32,
    worker_sats: u64,
}

/// Buffers reused from step to step (no allocation in steady state).
#[derive(Debug, Default)]
struct Scratch<N: Real> {
    view: FieldView<N>,
    /// The grid-sampled field, if the run asks for that approximation.
    sampled: Option<SampledField<N>>,
    grid: Grid<N>,
    field_x: Vec<N>,
    field_y: Vec<N>,
    sums: Sums<N>,
    sorted: interaction::Sorted<N>,
    vort_vx: Vec<N>,
    vort_vy: Vec<N>,
    keep: Vec<bool>,
    prev_x: Vec<N>,
    prev_y: Vec<N>,
    /// Obstacles at the start and at the end of the step.
    shapes_old: Vec<Shape<N>>,
    shapes_new: Vec<Shape<N>>,
    /// Fuel regions' poses at the start and at the end of the step.
    poses_old: Vec<Pose<N>>,
    poses_new: Vec<Pose<N>>,
    /// Σ T_p of the flame particles that hit each fuel cell this step.
    hits: Vec<Vec<N::Acc>>,
    hit_sums: Vec<N>,
    heat_acc: Vec<N::Acc>,
}

pub struct Engine<N: Real> {
    pub params: Params<N>,
    pub world: World<N>,
    pub plan: Plan,
    scratch: Scratch<N>,
    /// Wall time spent in each pass (indexed by [`Pass::index`]); not part of the state.
    pub pass_time: [Duration; Pass::ALL.len()],
    /// Saturations over the whole run.
    pub saturations: u64,
}

impl<N: Real> Engine<N> {
    pub fn new(params: Params<N>) -> Engine<N> {
        let plan = Plan::of(&params);
        Self::with_plan(params, plan)
    }

    pub fn with_plan(params: Params<N>, plan: Plan) -> Engine<N> {
        let world = World {
            step: 0,
            particles: Particles::new(),
            vortices: Vortices::new(),
            next_particle_id: 0,
            next_vortex_id: 0,
            birth_rng: Stream::new(params.seed, STREAM_VORTEX_BIRTHS),
            source_rngs: params
                .sources
                .iter()
                .map(|s| Stream::new(params.seed, s.stream))
                .collect(),
            fuels: params.fuels.iter().map(FuelState::new).collect(),
            fuel_rngs: params
                .fuels
                .iter()
                .map(|f| Stream::new(params.seed, f.stream))
                .collect(),
        };
        let mut scratch = Scratch {
            view: FieldView::new(),
            sampled: params
                .field_grid
                .map(|n| SampledField::new(N::ratio(1, n), params.width, params.height)),
            grid: Grid::new(),
            field_x: Vec::new(),
            field_y: Vec::new(),
            sums: Sums::new(),
            sorted: interaction::Sorted::new(),
            vort_vx: Vec::new(),
            vort_vy: Vec::new(),
            keep: Vec::new(),
            prev_x: Vec::new(),
            prev_y: Vec::new(),
            shapes_old: params.obstacles.clone(),
            shapes_new: params.obstacles.clone(),
            poses_old: params.fuels.iter().map(|f| f.pose_at(0)).collect(),
            poses_new: params.fuels.iter().map(|f| f.pose_at(0)).collect(),
            hits: params
                .fuels
                .iter()
                .map(|f| vec![N::ACC_ZERO; f.cells.len()])
                .collect(),
            hit_sums: Vec::new(),
            heat_acc: Vec::new(),
        };
        if plan.has(Pass::Grid) {
            let range = params.p.d.max(params.p.d1).max(N::EPS);
            scratch.grid.configure(range, params.width, params.height);
        }
        Engine {
            params,
            world,
            plan,
            scratch,
            pass_time: [Duration::ZERO; Pass::ALL.len()],
            saturations: 0,
        }
    }

    fn timed<R>(&mut self, pass: Pass, f: impl FnOnce(&mut Self) -> R) -> Option<R> {
        if !self.plan.has(pass) {
            return None;
        }
        let t = Instant::now();
        let r = f(self);
        self.pass_time[pass.index()] += t.elapsed();
        Some(r)
    }

    /// Advances the world by one step.
    pub fn step(&mut self) -> StepReport {
        let (mut rep, sats) = sat::measure(|| self.step_inner());
        rep.saturations += sats;
        self.saturations += rep.saturations;
        rep
    }

    /// Obstacles and fuel regions where they are at `step` (for a scene's moving bodies).
    pub fn obstacles_at(&self, step: u64) -> Vec<Shape<N>> {
        let p = &self.params;
        (0..p.obstacles.len())
            .map(|k| obstacle::shape_at(&p.obstacles[k], &p.obstacle_paths[k], step))
            .collect()
    }

    /// Places the moving bodies at the start and the end of this step.
    fn place_bodies(&mut self) {
        let (s, p, sc) = (self.world.step, &self.params, &mut self.scratch);
        if p.obstacle_paths.iter().any(|k| !k.is_empty()) {
            for k in 0..p.obstacles.len() {
                sc.shapes_old[k] = obstacle::shape_at(&p.obstacles[k], &p.obstacle_paths[k], s);
                sc.shapes_new[k] = obstacle::shape_at(&p.obstacles[k], &p.obstacle_paths[k], s + 1);
            }
        }
        for (r, f) in p.fuels.iter().enumerate() {
            if f.moves() {
                sc.poses_old[r] = f.pose_at(s);
                sc.poses_new[r] = f.pose_at(s + 1);
            }
        }
    }

    /// One substep of the motion group: the field and neighbour sums at the current state,
    /// then particle and vortex motion and collisions with the motion clock's dt. `last`:
    /// the step's last substep (ages advance).
    fn motion_substep(&mut self, last: bool) -> MotionReport {
        let mut out = MotionReport::default();
        let mut trapped = 0;
        self.timed(Pass::FieldView, |e| {
            e.scratch
                .view
                .build_with(&e.world.vortices, e.params.tail_cutoff)
        });
        self.timed(Pass::Grid, |e| {
            let ps = &e.world.particles;
            e.scratch.grid.build(&ps.x, &ps.y)
        });
        let wind = field::wind_at(&self.params.wind, self.world.step);
        if let Some(s) = self.timed(Pass::ParticleField, |e| {
            let ps = &e.world.particles;
            let mut node_sats = 0;
            if let Some(sf) = e.scratch.sampled.as_mut() {
                node_sats = sf.build(&e.scratch.view);
            }
            let view = &e.scratch.view;
            let sampled = e.scratch.sampled.as_ref();
            let n = ps.len();
            e.scratch.field_x.resize(n, N::ZERO);
            e.scratch.field_y.resize(n, N::ZERO);
            e.scratch
                .field_x
                .par_chunks_mut(interaction::CHUNK)
                .zip(e.scratch.field_y.par_chunks_mut(interaction::CHUNK))
                .enumerate()
                .map(|(c, (fx, fy))| {
                    sat::isolate(|| {
                        let a = c * interaction::CHUNK;
                        let (xs, ys) = (&ps.x[a..a + fx.len()], &ps.y[a..a + fx.len()]);
                        match sampled {
                            Some(sf) => {
                                for o in 0..fx.len() {
                                    (fx[o], fy[o]) = sf.at(xs[o], ys[o]);
                                }
                            }
                            None => view.velocities(xs, ys, fx, fy),
                        }
                        for o in 0..fx.len() {
                            fx[o] = fx[o].add(wind.0);
                            fy[o] = fy[o].add(wind.1);
                        }
                    })
                    .1
                })
                .sum::<u64>()
                + node_sats
        }) {
            out.worker_sats += s;
        }
        let want = Wanted {
            heat: self.plan.heat,
            force: self.plan.force,
        };
        if let Some(s) = self.timed(Pass::Neighbours, |e| {
            interaction::grid_sums(
                &e.world.particles,
                &e.scratch.grid,
                &e.params.p,
                want,
                &mut e.scratch.sorted,
                &mut e.scratch.sums,
            )
        }) {
            out.worker_sats += s;
        }
        if let Some(s) = self.timed(Pass::VortexVelocity, |e| {
            let buoy = e.plan.vortex_buoyancy.then_some(vmotion::Buoyancy {
                particles: &e.world.particles,
                near: &e.scratch.grid,
            });
            vmotion::velocities(
                &e.scratch.view,
                wind,
                &e.params,
                buoy,
                &mut e.scratch.vort_vx,
                &mut e.scratch.vort_vy,
            )
        }) {
            out.worker_sats += s;
        }
        let collisions = self.plan.has(Pass::Collisions);
        if let Some(s) = self.timed(Pass::ParticleMotion, |e| {
            let ps = &mut e.world.particles;
            if collisions {
                e.scratch.prev_x.clone_from(&ps.x);
                e.scratch.prev_y.clone_from(&ps.y);
            }
            let field = e
                .plan
                .has(Pass::ParticleField)
                .then_some((&e.scratch.field_x[..], &e.scratch.field_y[..]));
            let sums = e.plan.has(Pass::Neighbours).then_some(&e.scratch.sums);
            let inputs = motion::Inputs {
                field,
                sums,
                heat: want.heat,
                force: want.force,
            };
            motion::advance(ps, &e.params.p, &e.params.motion, &inputs, last)
        }) {
            out.worker_sats += s;
        }
        if let Some(d) = self.timed(Pass::VortexMotion, |e| {
            let (p, sc, w) = (&e.params, &mut e.scratch, &mut e.world);
            let fuels = &w.fuels;
            let (so, sn, po, pn) = (&sc.shapes_old, &sc.shapes_new, &sc.poses_old, &sc.poses_new);
            let solid = !p.obstacles.is_empty() || !p.fuels.is_empty();
            let mut collide = |x: &mut N, y: &mut N, prev: (N, N)| {
                !solid || resolve(p, fuels, so, sn, po, pn, x, y, None, prev, None)
            };
            vmotion::advance(
                &mut w.vortices,
                p,
                &sc.vort_vx,
                &sc.vort_vy,
                &mut collide,
                &mut sc.keep,
            )
        }) {
            out.vortex_deaths += d;
        }
        self.timed(Pass::Collisions, |e| {
            let (p, sc, w) = (&e.params, &mut e.scratch, &mut e.world);
            let ps = &mut w.particles;
            sc.keep.clear();
            for h in sc.hits.iter_mut() {
                h.iter_mut().for_each(|a| *a = N::ACC_ZERO);
            }
            for i in 0..ps.len() {
                let prev = (sc.prev_x[i], sc.prev_y[i]);
                let heat = (ps.kind[i] == Kind::Flame).then_some((&mut sc.hits, ps.temp[i]));
                let ok = resolve(
                    p,
                    &w.fuels,
                    &sc.shapes_old,
                    &sc.shapes_new,
                    &sc.poses_old,
                    &sc.poses_new,
                    &mut ps.x[i],
                    &mut ps.y[i],
                    Some((&mut ps.vx[i], &mut ps.vy[i])),
                    prev,
                    heat,
                );
                trapped += !ok as u32;
                sc.keep.push(ok);
            }
            if trapped > 0 {
                ps.retain(&sc.keep);
            }
        });
        out.trapped = trapped;
        out
    }

    fn step_inner(&mut self) -> StepReport {
        let mut rep = StepReport::default();
        let mut worker_sats = 0u64;
        self.timed(Pass::MovingBodies, |e| e.place_bodies());

        if let Some(d) = self.timed(Pass::VortexLife, |e| {
            life::grow_decay_die(&mut e.world.vortices, &mut e.scratch.keep)
        }) {
            rep.vortex_deaths += d;
        }
        if let Some(n) = self.timed(Pass::VortexBirths, |e| match &e.params.random {
            Some(r) => life::random_births(&mut e.world, r),
            None => 0,
        }) {
            rep.vortex_births += n;
        }
        if let Some(n) = self.timed(Pass::ScriptedVortices, |e| {
            life::scripted_births(&mut e.world, &e.params)
        }) {
            rep.vortex_births += n;
        }
        if let Some(n) = self.timed(Pass::Emission, |e| emission::emit(&mut e.world, &e.params)) {
            rep.particle_births += n;
        }
        if let Some(n) = self.timed(Pass::FuelEmission, |e| {
            let w = &mut e.world;
            let mut n = 0;
            for (r, f) in e.params.fuels.iter().enumerate() {
                n += fuelmod::emit::emit(
                    f,
                    &mut w.fuels[r],
                    &e.scratch.poses_old[r],
                    &mut w.fuel_rngs[r],
                    &mut w.particles,
                    &mut w.next_particle_id,
                );
            }
            n
        }) {
            rep.particle_births += n;
        }
        // The motion group, on the motion clock (one substep unless the scene asks for more).
        let k = self.params.motion.substeps;
        for sub in 0..k {
            let m = self.motion_substep(sub + 1 == k);
            rep.vortex_deaths += m.vortex_deaths;
            rep.particle_deaths += m.trapped;
            worker_sats += m.worker_sats;
        }
        self.timed(Pass::FuelHeat, |e| {
            let (p, sc, w) = (&e.params, &mut e.scratch, &mut e.world);
            for (r, f) in p.fuels.iter().enumerate() {
                sc.hit_sums.clear();
                sc.hit_sums
                    .extend(sc.hits[r].iter().map(|&a| N::acc_finish(a)));
                fuelmod::heat::update(f, &mut w.fuels[r], &sc.hit_sums, &mut sc.heat_acc);
            }
        });
        self.timed(Pass::Smoke, |e| {
            if let Some(t) = e.params.p.smoke_temp {
                let ps = &mut e.world.particles;
                for i in 0..ps.len() {
                    if ps.kind[i] == Kind::Flame && ps.temp[i] < t {
                        ps.kind[i] = Kind::Smoke;
                    }
                }
            }
        });
        if let Some(d) = self.timed(Pass::Deaths, |e| {
            death::remove_dead(&mut e.world.particles, &e.params, &mut e.scratch.keep)
        }) {
            rep.particle_deaths += d;
        }
        sat::add(worker_sats);
        self.world.step += 1;
        rep
    }
}

/// Resolves a point against the obstacles and the solid fuel cells, a few rounds, since
/// leaving one may put it into another. `heat`, for a flame particle, collects its
/// temperature into the cells it hits. Returns false if the point is trapped.
#[allow(clippy::too_many_arguments)]
fn resolve<N: Real>(
    p: &Params<N>,
    fuels: &[FuelState<N>],
    shapes_old: &[Shape<N>],
    shapes_new: &[Shape<N>],
    poses_old: &[Pose<N>],
    poses_new: &[Pose<N>],
    x: &mut N,
    y: &mut N,
    mut v: Option<(&mut N, &mut N)>,
    prev: (N, N),
    mut heat: Option<(&mut Vec<Vec<N::Acc>>, N)>,
) -> bool {
    for _ in 0..3 {
        if !shapes_new.is_empty() {
            let vv = v.as_mut().map(|(a, b)| (&mut **a, &mut **b));
            if !obstacle::collide(shapes_old, shapes_new, x, y, vv, prev, p.motion.dt) {
                return false;
            }
        }
        let mut hit = false;
        for (r, f) in p.fuels.iter().enumerate() {
            let vv = v.as_mut().map(|(a, b)| (&mut **a, &mut **b));
            match fuelmod::collide::collide(
                f,
                &fuels[r],
                &poses_old[r],
                &poses_new[r],
                x,
                y,
                vv,
                prev,
                p.motion.dt,
            ) {
                Hit::Clear => {}
                Hit::Cell(c) => {
                    hit = true;
                    if let Some((hits, t)) = heat.as_mut() {
                        let a = &mut hits[r][c as usize];
                        *a = N::acc_add(*a, *t);
                    }
                    // One hit per particle and step heats a cell.
                    heat = None;
                }
                Hit::Trapped => return false,
            }
        }
        if !hit {
            break;
        }
    }
    let in_fuel = p
        .fuels
        .iter()
        .enumerate()
        .any(|(r, f)| fuelmod::collide::inside(f, &fuels[r], &poses_new[r], *x, *y));
    !(in_fuel || obstacle::inside_any(shapes_new, *x, *y))
}
