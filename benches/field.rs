//! The vortex-field evaluation alone: P particles x V Rankine vortices (eq. (1)), per format,
//! on the run's kernels (`KAEN_VECTOR=avx2 cargo bench --bench field` for another path).
//! `cargo bench --bench field`; figures in benches/README.md.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use kaen::field::FieldView;
use kaen::num::vector::Kernels;
use kaen::num::{Real, I16F16, I32F32};
use kaen::rng::Stream;
use kaen::state::{NewVortex, Phase, Vortices};

fn setup<N: Real>(p: usize, v: usize) -> (FieldView<N>, Vec<N>, Vec<N>) {
    let mut rng = Stream::new(1, 1);
    let four = N::from_int(4);
    let mut vs = Vortices::<N>::new();
    for i in 0..v {
        vs.push(
            i as u64,
            NewVortex {
                x: rng.range(N::ZERO, four),
                y: rng.range(N::ZERO, four),
                radius: rng.range(N::ratio(1, 20), N::ratio(1, 2)),
                v_r: rng.range(N::ratio(1, 10), N::ONE),
                v_max: N::ONE,
                sign: rng.sign(),
                phase: Phase::Fixed,
                growth_steps: 1,
                decay_step: N::ZERO,
                death_speed: N::ZERO,
            },
        );
    }
    let mut view = FieldView::new();
    // The run's kernels (KAEN_VECTOR, else the best this CPU has), as an engine takes them:
    // `build` alone is the scalar code.
    view.build_with(&vs, None, Kernels::default_for_run());
    let xs = (0..p).map(|_| rng.range(N::ZERO, four)).collect();
    let ys = (0..p).map(|_| rng.range(N::ZERO, four)).collect();
    (view, xs, ys)
}

/// p points uniform over a square of p / 10^4 units² within the vortices' square, sorted
/// by row of 0.04 then by x.
fn in_cells<N: Real>(p: usize) -> (Vec<N>, Vec<N>) {
    let mut rng = Stream::new(2, 1);
    let side = N::ratio((p as u64).isqrt() as i64, 100);
    let lo = N::ONE;
    let mut pts: Vec<(N, N)> = (0..p)
        .map(|_| (rng.range(lo, lo.add(side)), rng.range(lo, lo.add(side))))
        .collect();
    let row = |y: N| y.mul_ratio(25, 1).floor_i64();
    pts.sort_by(|a, b| {
        (row(a.1), a.0)
            .partial_cmp(&(row(b.1), b.0))
            .expect("no NaN")
    });
    pts.into_iter().unzip()
}

fn field<N: Real>(c: &mut Criterion, p: usize, v: usize) {
    let (view, xs, ys) = setup::<N>(p, v);
    let mut g = c.benchmark_group(format!("field_{p}x{v}"));
    g.throughput(Throughput::Elements((p * v) as u64));
    g.sample_size(20);
    g.bench_with_input(BenchmarkId::from_parameter(N::NAME), &(), |b, _| {
        b.iter(|| {
            let mut acc = N::ZERO;
            for i in 0..xs.len() {
                let (vx, vy) = view.velocity_at(xs[i], ys[i], None);
                acc = acc.add(vx).add(vy);
            }
            acc
        })
    });
    // The particles' form: eight points at a time where the format has a vector kernel.
    let (mut vx, mut vy) = (vec![N::ZERO; xs.len()], vec![N::ZERO; xs.len()]);
    g.bench_with_input(BenchmarkId::new("block", N::NAME), &(), |b, _| {
        b.iter(|| {
            view.velocities(&xs, &ys, &mut vx, &mut vy);
            vx[0].add(vy[vy.len() - 1])
        })
    });
    // As the particle-field pass hands them over: dense (campfire_100k's 10^4 per unit
    // area), in the grid's cell order (rows of cells 0.04 high, x within a row), where the
    // AVX2 and NEON kernels plan each block of points by its bounding box.
    let (cx, cy) = in_cells::<N>(p);
    g.bench_with_input(BenchmarkId::new("cells", N::NAME), &(), |b, _| {
        b.iter(|| {
            view.velocities(&cx, &cy, &mut vx, &mut vy);
            vx[0].add(vy[vy.len() - 1])
        })
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    for (p, v) in [(10_000, 100), (10_000, 200)] {
        field::<I16F16>(c, p, v);
        field::<I32F32>(c, p, v);
        field::<f64>(c, p, v);
    }
}

criterion_group!(group, benches);
criterion_main!(group);
