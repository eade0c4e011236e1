//! The whole step and each of its passes, per format.
//!
//! - `step_1e4/<format>`: one `Engine::step` of `experiments/campfire.toml` four times as
//!   dense (every rate x4, beta / 4: the same gain) and warmed up to 10^4 live particles
//!   (the real mix of passes);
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

/// Campfire four times as dense, warmed up to 10^4 live particles. Every source emits four
/// times as many (the nested sources keep the flame's shape) and beta is a quarter of the
/// scene's, so that a particle's heat sum, four times as large, gives the same gain
/// alpha + beta sum: the scene's fire, not one that runs away (scaling the rates alone
/// heated its heart to 18 T0). The shipped scene's 28 a step keep 2,800 to 4,800 particles
/// alive; 112 reach 10^4 within about 100 steps and hold 10^4 to 2 10^4 while criterion steps.
fn warmed_campfire<N: Real>() -> Engine<N> {
    const TARGET: usize = 10_000;
    let file = scene_file("campfire");
    let base = scene::load_file(&file).unwrap();
    assert_eq!(
        base.particles.beta.d.to_f64(),
        0.001220703125,
        "campfire's beta changed: change the quarter below"
    );
    let mut sets: Vec<String> = (base.sources.iter().enumerate())
        .map(|(i, s)| format!("source[{i}].rate={}", s.rate * 4))
        .collect();
    sets.push("particles.beta=0.00030517578125".into()); // 5 * 2^-14, exact
    let sc = scene::load_file_with(&file, &sets).unwrap();
    let mut e = Engine::new(Params::<N>::from_scene(&sc).unwrap());
    for _ in 0..400 {
        if e.world.particles.len() >= TARGET {
            return e;
        }
        e.step();
    }
    panic!("campfire x4 did not reach {TARGET} particles in 400 steps");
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
    bench_step(c, "step_1e4", warmed_campfire::<I16F16>(), 5);
    bench_step(c, "step_1e4", warmed_campfire::<I32F32>(), 5);
    bench_step(c, "step_1e4", warmed_campfire::<f64>(), 5);
}

fn passes_10k(c: &mut Criterion) {
    // campfire is in a steady state: one warm-up serves every pass.
    bench_passes(c, "1e4", warmed_campfire::<I16F16>, u64::MAX / 2);
    bench_passes(c, "1e4", warmed_campfire::<f64>, u64::MAX / 2);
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
