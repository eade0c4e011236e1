//! One step of the campfire scene at about 10^4 and 10^5 live particles, in each format.
//!
//! The scene's source rate is scaled and the engine warmed up until the live count reaches
//! the target, so the step measured is the real mix of passes at that density.
//! `cargo bench --bench step`; figures in benches/README.md.

use criterion::{criterion_group, criterion_main, Criterion};
use kaen::num::{Real, I16F16, I32F32};
use kaen::scene::{self, params::Params};
use kaen::step::Engine;
use std::time::Duration;

fn warmed<N: Real>(target: usize) -> Engine<N> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    let mut sc = scene::load_file(path).unwrap();
    // About 50 live particles per unit of rate at this scene's lifetimes.
    sc.sources[0].rate = (target / 50).max(1) as u32;
    let mut e = Engine::new(Params::<N>::from_scene(&sc).unwrap());
    let mut guard = 0;
    while e.world.particles.len() < target && guard < 400 {
        e.step();
        guard += 1;
    }
    e
}

fn bench_format<N: Real>(c: &mut Criterion, target: usize, label: &str) {
    let mut e = warmed::<N>(target);
    let mut g = c.benchmark_group(format!("campfire_step_{label}"));
    g.sample_size(10)
        .measurement_time(Duration::from_secs(if target > 50_000 { 20 } else { 5 }));
    g.bench_function(N::NAME, |b| b.iter(|| e.step()));
    g.finish();
}

fn step_10k(c: &mut Criterion) {
    bench_format::<I16F16>(c, 10_000, "1e4");
    bench_format::<I32F32>(c, 10_000, "1e4");
    bench_format::<f64>(c, 10_000, "1e4");
}

fn step_100k(c: &mut Criterion) {
    bench_format::<I16F16>(c, 100_000, "1e5");
    bench_format::<I32F32>(c, 100_000, "1e5");
    bench_format::<f64>(c, 100_000, "1e5");
}

criterion_group!(benches, step_10k, step_100k);
criterion_main!(benches);
