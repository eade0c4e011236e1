//! The whole step and each of its passes, per format.
//!
//! - `step_1e4/<format>`: one `Engine::step` of `experiments/campfire.toml` with its sources
//!   scaled and the engine warmed up to about 10^4 live particles (the real mix of passes);
//! - `step_100k/<format>`: one step of `experiments/campfire_100k.toml` (the speed target:
//!   about 10^5 particles and 200 vortices) after 200 steps of warm-up;
//! - `pass_1e4_<format>/<pass>`: the time of each pass the scene runs, measured inside real
//!   steps (criterion's `iter_custom` with the engine's own per-pass clock), so each pass is
//!   timed on the state it really sees; `pass_board_I16F16/*` and `pass_pot_moving_I16F16/*`
//!   add the fire and moving-body passes (no shipped scene has scripted vortices, whose pass
//!   is a few pushes at their start steps); `pass_100k_I16F16/*` the speed scene's passes.
//!
//! `cargo bench --bench step`; figures and how to keep a baseline in benches/README.md.

use criterion::{criterion_group, criterion_main, Criterion};
use kaen::num::{Real, I16F16, I32F32};
use kaen::scene::{self, params::Params};
use kaen::step::{Engine, Pass};
use std::time::Duration;

fn scene_file(name: &str) -> String {
    format!("{}/experiments/{name}.toml", env!("CARGO_MANIFEST_DIR"))
}

/// Campfire warmed up to about `target` live particles.
fn warmed_campfire<N: Real>(target: usize) -> Engine<N> {
    let mut sc = scene::load_file(&scene_file("campfire")).unwrap();
    // Every source scaled alike, so the nested sources keep the flame's shape. At this
    // scene's lifetimes a unit of total rate keeps 100 to 170 particles alive (campfire's
    // 28 a step hold 2,800 to 4,800): a total of target/100 (102 for 10^4) reaches 10^4 at
    // step 115 in I16F16, well within the guard, and stays near it.
    let total: u64 = sc.sources.iter().map(|s| u64::from(s.rate)).sum();
    let want = (target as u64 / 100).max(1);
    for s in &mut sc.sources {
        s.rate = (u64::from(s.rate) * want).div_ceil(total.max(1)) as u32;
    }
    let mut e = Engine::new(Params::<N>::from_scene(&sc).unwrap());
    let mut guard = 0;
    while e.world.particles.len() < target && guard < 400 {
        e.step();
        guard += 1;
    }
    e
}

/// A scene after `steps` steps.
fn warmed<N: Real>(name: &str, steps: u64) -> Engine<N> {
    let sc = scene::load_file(&scene_file(name)).unwrap();
    let mut e = Engine::new(Params::<N>::from_scene(&sc).unwrap());
    for _ in 0..steps {
        e.step();
    }
    e
}

fn bench_step<N: Real>(c: &mut Criterion, group: &str, mut e: Engine<N>, secs: u64) {
    let mut g = c.benchmark_group(group);
    g.sample_size(10)
        .measurement_time(Duration::from_secs(secs));
    g.bench_function(N::NAME, |b| b.iter(|| e.step()));
    g.finish();
}

/// Each pass of the scene, timed inside real steps. `make` builds the warmed engine; after
/// `span` measured steps it is rebuilt (untimed), so a scene that burns out is measured while
/// it burns.
fn bench_passes<N: Real>(c: &mut Criterion, label: &str, make: impl Fn() -> Engine<N>, span: u64) {
    let mut e = make();
    let start = e.world.step;
    let mut g = c.benchmark_group(format!("pass_{label}_{}", N::NAME));
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for pass in Pass::ALL {
        if !e.plan.has(pass) {
            continue; // a pass the scene does not need is not run (and costs nothing)
        }
        g.bench_function(pass.name(), |b| {
            b.iter_custom(|iters| {
                let mut spent = Duration::ZERO;
                for _ in 0..iters {
                    if e.world.step >= start + span {
                        e = make();
                    }
                    let before = e.pass_time[pass.index()];
                    e.step();
                    spent += e.pass_time[pass.index()] - before;
                }
                spent
            })
        });
    }
    g.finish();
}

fn step_10k(c: &mut Criterion) {
    bench_step(c, "step_1e4", warmed_campfire::<I16F16>(10_000), 5);
    bench_step(c, "step_1e4", warmed_campfire::<I32F32>(10_000), 5);
    bench_step(c, "step_1e4", warmed_campfire::<f64>(10_000), 5);
}

fn passes_10k(c: &mut Criterion) {
    // campfire is in a steady state: one warm-up serves every pass.
    bench_passes(c, "1e4", || warmed_campfire::<I16F16>(10_000), u64::MAX / 2);
    bench_passes(c, "1e4", || warmed_campfire::<f64>(10_000), u64::MAX / 2);
}

/// The passes campfire does not run: fuel emission, fuel heat and collisions (board, steps
/// 100 to 400 while it burns), moving bodies (pot_moving, steps 100 to 400).
fn passes_fire(c: &mut Criterion) {
    bench_passes(c, "board", || warmed::<I16F16>("board", 100), 300);
    bench_passes(c, "pot_moving", || warmed::<I16F16>("pot_moving", 100), 300);
}

/// The passes of the speed scene at its steady state (about 10^5 particles).
fn passes_100k(c: &mut Criterion) {
    bench_passes(
        c,
        "100k",
        || warmed::<I16F16>("campfire_100k", 200),
        u64::MAX / 2,
    );
}

fn step_100k(c: &mut Criterion) {
    // I32F32 is left out here: its warm-up alone takes minutes (see benches/README.md).
    bench_step(c, "step_100k", warmed::<I16F16>("campfire_100k", 200), 15);
    bench_step(c, "step_100k", warmed::<f64>("campfire_100k", 200), 15);
    // The approximation that pays at this density: the field sampled on a 1/20 grid.
    let e = warmed::<I16F16>("campfire_100k", 200);
    let mut p = e.params.clone();
    p.field_grid = Some(20);
    let mut g = Engine::new(p);
    g.world = e.world;
    bench_step(c, "step_100k_grid20", g, 15);
}

criterion_group!(
    benches,
    step_10k,
    passes_10k,
    passes_fire,
    passes_100k,
    step_100k
);
criterion_main!(benches);
