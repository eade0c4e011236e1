//! The engine: a world, its parameters and the plan of passes, stepped one step at a time.

pub mod plan;

pub use plan::{Pass, Plan};

use crate::field::{self, FieldView};
use crate::grid::Grid;
use crate::num::{sat, Real};
use crate::obstacle;
use crate::particle::interaction::{self, Sums, Wanted};
use crate::particle::{death, emission, motion};
use crate::rng::{Stream, STREAM_VORTEX_BIRTHS};
use crate::scene::params::Params;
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

/// Buffers reused from step to step (no allocation in steady state).
#[derive(Debug, Default)]
struct Scratch<N: Real> {
    view: FieldView<N>,
    grid: Grid<N>,
    field_x: Vec<N>,
    field_y: Vec<N>,
    sums: Sums<N>,
    vort_vx: Vec<N>,
    vort_vy: Vec<N>,
    keep: Vec<bool>,
    prev_x: Vec<N>,
    prev_y: Vec<N>,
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
        };
        let mut scratch = Scratch {
            view: FieldView::new(),
            grid: Grid::new(),
            field_x: Vec::new(),
            field_y: Vec::new(),
            sums: Sums::new(),
            vort_vx: Vec::new(),
            vort_vy: Vec::new(),
            keep: Vec::new(),
            prev_x: Vec::new(),
            prev_y: Vec::new(),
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

    fn step_inner(&mut self) -> StepReport {
        let mut rep = StepReport::default();
        let mut worker_sats = 0u64;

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
        self.timed(Pass::FieldView, |e| e.scratch.view.build(&e.world.vortices));
        self.timed(Pass::Grid, |e| {
            let ps = &e.world.particles;
            e.scratch.grid.build(&ps.x, &ps.y)
        });
        let wind = field::wind_at(&self.params.wind, self.world.step);
        if let Some(s) = self.timed(Pass::ParticleField, |e| {
            let ps = &e.world.particles;
            let view = &e.scratch.view;
            let n = ps.len();
            e.scratch.field_x.resize(n, N::ZERO);
            e.scratch.field_y.resize(n, N::ZERO);
            e.scratch
                .field_x
                .par_chunks_mut(interaction::CHUNK)
                .zip(e.scratch.field_y.par_chunks_mut(interaction::CHUNK))
                .enumerate()
                .map(|(c, (fx, fy))| {
                    sat::measure(|| {
                        for o in 0..fx.len() {
                            let i = c * interaction::CHUNK + o;
                            let (vx, vy) = view.velocity_at(ps.x[i], ps.y[i], None);
                            fx[o] = vx.add(wind.0);
                            fy[o] = vy.add(wind.1);
                        }
                    })
                    .1
                })
                .sum::<u64>()
        }) {
            worker_sats += s;
        }
        let want = Wanted {
            heat: self.plan.heat,
            force: self.plan.force,
        };
        if let Some(s) = self.timed(Pass::Neighbours, |e| {
            interaction::neighbour_sums(
                &e.world.particles,
                &e.scratch.grid,
                &e.params.p,
                want,
                &mut e.scratch.sums,
            )
        }) {
            worker_sats += s;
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
            worker_sats += s;
        }
        let collisions = self.plan.has(Pass::Collisions);
        self.timed(Pass::ParticleMotion, |e| {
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
            motion::advance(ps, &e.params.p, e.params.dt, &inputs);
        });
        if let Some(d) = self.timed(Pass::VortexMotion, |e| {
            let collide = !e.params.obstacles.is_empty();
            vmotion::advance(
                &mut e.world.vortices,
                &e.params,
                &e.scratch.vort_vx,
                &e.scratch.vort_vy,
                collide,
                &mut e.scratch.keep,
            )
        }) {
            rep.vortex_deaths += d;
        }
        let mut trapped = 0;
        self.timed(Pass::Collisions, |e| {
            let ps = &mut e.world.particles;
            e.scratch.keep.clear();
            for i in 0..ps.len() {
                let prev = (e.scratch.prev_x[i], e.scratch.prev_y[i]);
                let (x, rest) = (&mut ps.x[i], &mut ps.y[i]);
                let ok = obstacle::collide(
                    &e.params.obstacles,
                    x,
                    rest,
                    Some((&mut ps.vx[i], &mut ps.vy[i])),
                    prev,
                );
                trapped += !ok as u32;
                e.scratch.keep.push(ok);
            }
            if trapped > 0 {
                ps.retain(&e.scratch.keep);
            }
        });
        rep.particle_deaths += trapped;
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
