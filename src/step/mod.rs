//! The engine: a world, its parameters and the plan of passes, stepped one step at a time by
//! walking the pass table (`plan.rs`).

pub mod bodies;
mod passes;
pub mod plan;

pub use plan::{Facts, Group, Pass, Plan, Why};

use crate::field::{FieldView, SampledField};
use crate::fuel::FuelState;
use crate::grid::Grid;
use crate::num::vector::Kernels;
use crate::num::{sat, Real};
use crate::obstacle::Shape;
use crate::particle::interaction::{self, Sums};
use crate::rng::{Stream, STREAM_VORTEX_BIRTHS};
use crate::scene::params::Params;
use crate::state::{Particles, Vortices, World};
use bodies::Bodies;
use std::time::{Duration, Instant};

/// What a pass, or a whole step, did: its counts (not state).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    pub vortex_births: u32,
    pub vortex_deaths: u32,
    pub particle_births: u32,
    /// Every particle removed: the sum of the causes below.
    pub particle_deaths: u32,
    /// Removed by the death pass, by cause.
    pub deaths: crate::particle::death::Deaths,
    /// Pushed into a solid with no way out (collisions).
    pub trapped: u32,
    /// Flames turned to smoke (rule (3)').
    pub became_smoke: u32,
    pub saturations: u64,
}

impl Tally {
    pub fn vortex_births(n: u32) -> Tally {
        Tally {
            vortex_births: n,
            ..Tally::default()
        }
    }
    pub fn vortex_deaths(n: u32) -> Tally {
        Tally {
            vortex_deaths: n,
            ..Tally::default()
        }
    }
    pub fn particle_births(n: u32) -> Tally {
        Tally {
            particle_births: n,
            ..Tally::default()
        }
    }
    pub fn particle_deaths(n: u32) -> Tally {
        Tally {
            particle_deaths: n,
            ..Tally::default()
        }
    }
}

impl std::ops::AddAssign for Tally {
    fn add_assign(&mut self, o: Tally) {
        self.vortex_births += o.vortex_births;
        self.vortex_deaths += o.vortex_deaths;
        self.particle_births += o.particle_births;
        self.particle_deaths += o.particle_deaths;
        self.deaths.top_flame += o.deaths.top_flame;
        self.deaths.top_smoke += o.deaths.top_smoke;
        self.deaths.edge += o.deaths.edge;
        self.deaths.cold += o.deaths.cold;
        self.deaths.old += o.deaths.old;
        self.trapped += o.trapped;
        self.became_smoke += o.became_smoke;
        self.saturations += o.saturations;
    }
}

/// What happened in one step: the sum of its passes' tallies.
pub type StepReport = Tally;

/// Buffers reused from step to step (no allocation in steady state), and the values the
/// motion passes of one substep share.
#[derive(Debug)]
struct Scratch<N: Real> {
    view: FieldView<N>,
    /// The grid-sampled field, if the run asks for that approximation.
    sampled: Option<SampledField<N>>,
    grid: Grid<N>,
    field_x: Vec<N>,
    field_y: Vec<N>,
    /// The field at the particles in the grid's cell order (see `passes::particle_field`).
    field_in_cells: (Vec<N>, Vec<N>),
    sums: Sums<N>,
    sorted: interaction::Sorted<N>,
    vort_vx: Vec<N>,
    vort_vy: Vec<N>,
    keep: Vec<bool>,
    prev_x: Vec<N>,
    prev_y: Vec<N>,
    bodies: Bodies<N>,
    /// Σ T_p of the flame particles that hit each fuel cell this step.
    hits: bodies::Hits<N>,
    hit_sums: Vec<N>,
    heat_acc: Vec<N::Acc>,
    /// The laminar wind of this step.
    wind: (N, N),
    /// Whether this is the step's last substep (ages advance on it).
    last_substep: bool,
}

impl<N: Real> Scratch<N> {
    fn new(params: &Params<N>) -> Scratch<N> {
        Scratch {
            view: FieldView::new(),
            sampled: params.field_grid.map(|n| {
                SampledField::new(N::ratio(1, n), params.domain.width, params.domain.height)
            }),
            grid: Grid::new(),
            field_x: Vec::new(),
            field_y: Vec::new(),
            field_in_cells: (Vec::new(), Vec::new()),
            sums: Sums::new(),
            sorted: interaction::Sorted::new(),
            vort_vx: Vec::new(),
            vort_vy: Vec::new(),
            keep: Vec::new(),
            prev_x: Vec::new(),
            prev_y: Vec::new(),
            bodies: Bodies::at_start(params),
            hits: params
                .fuels
                .iter()
                .map(|f| vec![N::ACC_ZERO; f.cells.len()])
                .collect(),
            hit_sums: Vec::new(),
            heat_acc: Vec::new(),
            wind: (N::ZERO, N::ZERO),
            last_substep: true,
        }
    }
}

pub struct Engine<N: Real> {
    pub params: Params<N>,
    pub world: World<N>,
    pub plan: Plan,
    /// Which kernels compute the field and the neighbour sums (the same bits either way).
    pub kernels: Kernels,
    scratch: Scratch<N>,
    /// Wall time spent in each pass (indexed by [`Pass::index`]); not part of the state.
    pub pass_time: [Duration; Pass::COUNT],
    /// Saturations of each pass over the whole run (indexed by [`Pass::index`]).
    pub pass_saturations: [u64; Pass::COUNT],
    /// Saturations over the whole run.
    pub saturations: u64,
}

impl<N: Real> Engine<N> {
    pub fn new(params: Params<N>) -> Engine<N> {
        let plan = Plan::of(&params);
        Self::with_plan(params, plan)
    }

    pub fn with_plan(params: Params<N>, plan: Plan) -> Engine<N> {
        let mut scratch = Scratch::new(&params);
        if plan.has(Pass::Grid) {
            let range = params.p.c.d.max(params.p.c.d1).max(N::EPS);
            let d = &params.domain;
            scratch.grid.configure(range, d.width, d.height);
        }
        Engine {
            world: World::at_start(&params),
            params,
            plan,
            kernels: Kernels::default_for_run(),
            scratch,
            pass_time: [Duration::ZERO; Pass::COUNT],
            pass_saturations: [0; Pass::COUNT],
            saturations: 0,
        }
    }

    /// The same engine on other kernels (the results are the same bits; tests and benches
    /// compare them).
    pub fn with_kernels(mut self, k: Kernels) -> Engine<N> {
        self.kernels = k;
        self
    }

    /// Advances the world by one step: the event passes before the motion group, the motion
    /// group once per substep, then the events after it, in the table's order.
    ///
    /// The step runs on a worker of the current rayon pool (the global one when called
    /// from outside any pool: the thread of `scope`'s closure), so that each parallel pass
    /// starts from inside the pool. From outside it, every pass would be handed to the pool
    /// through a lock on which the calling thread sleeps until the workers wake it: at 10^5
    /// particles about 60 context switches a step, 12300 in 200 steps of campfire_100k
    /// against 3970 from inside (`perf stat -e context-switches`). The bits are the same:
    /// no pass depends on the thread it runs on.
    pub fn step(&mut self) -> StepReport {
        rayon::scope(|_| self.step_in_pool())
    }

    /// `step`, on whichever thread calls it.
    fn step_in_pool(&mut self) -> StepReport {
        let mut rep = Tally::default();
        let n = self.plan.passes.len();
        let mut i = 0;
        while i < n {
            let p = self.plan.passes[i].0;
            if p.group() == Group::Event {
                rep += self.run(p);
                i += 1;
                continue;
            }
            // The motion group stands together in the table (tested in `plan`).
            let end = (i..n)
                .find(|&j| self.plan.passes[j].0.group() != Group::Motion)
                .unwrap_or(n);
            self.scratch.wind = crate::field::wind_at(&self.params.wind, self.world.step);
            let k = self.params.motion.substeps;
            for sub in 0..k {
                self.scratch.last_substep = sub + 1 == k;
                for j in i..end {
                    rep += self.run(self.plan.passes[j].0);
                }
            }
            i = end;
        }
        self.world.step += 1;
        self.saturations += rep.saturations;
        rep
    }

    /// One pass, timed, with the saturations it caused (on any thread) in its tally.
    fn run(&mut self, p: Pass) -> Tally {
        let t = Instant::now();
        let (mut tally, sats) = sat::measure(|| p.run(self));
        self.pass_time[p.index()] += t.elapsed();
        tally.saturations += sats;
        self.pass_saturations[p.index()] += sats;
        tally
    }

    /// Obstacles where they are at `step` (for a scene's moving bodies).
    pub fn obstacles_at(&self, step: u64) -> Vec<Shape<N>> {
        bodies::obstacles_at(&self.params, step)
    }
}

/// The final state hash of a scene run for its steps on `kernels`, with no output.
pub fn final_hash(
    scene: &crate::scene::Scene,
    kernels: Kernels,
) -> Result<u64, crate::scene::SceneError> {
    crate::with_numeric!(scene.numeric, N => {
        let params = Params::<N>::from_scene(scene)?;
        let steps = params.steps;
        let mut eng = Engine::new(params).with_kernels(kernels);
        for _ in 0..steps {
            eng.step();
        }
        Ok(eng.world.hash())
    })
}

impl<N: Real> World<N> {
    /// The world before the first step: empty, the id counters at zero, every random stream
    /// at its start, the fuel regions as the scene lays them out.
    pub fn at_start(params: &Params<N>) -> World<N> {
        World {
            step: 0,
            particles: Particles::new(),
            vortices: Vortices::new(),
            next_particle_id: 0,
            next_vortex_id: 0,
            birth_rng: Stream::new(params.seed, STREAM_VORTEX_BIRTHS),
            source_rngs: params
                .sources
                .iter()
                .map(|s| Stream::new(params.seed, crate::rng::stream_for(&s.name)))
                .collect(),
            fuels: params.fuels.iter().map(FuelState::new).collect(),
            fuel_rngs: params
                .fuels
                .iter()
                .map(|f| Stream::new(params.seed, f.stream))
                .collect(),
        }
    }
}
