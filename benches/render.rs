//! One 1024x768 frame from 10^5 streamlines (3 steps' exposure of about 33,000 particles),
//! and the filter and the compositing alone. `cargo bench --bench render`.

use criterion::{criterion_group, criterion_main, Criterion};
use kaen::render::composite::{compose, BACKGROUND};
use kaen::render::filter::low_pass;
use kaen::render::{RenderOpts, ZBuffer, SUB};
use kaen::rng::Stream;

const W: usize = 1024;
const H: usize = 768;

fn opts() -> RenderOpts {
    RenderOpts {
        gif: false,
        ..RenderOpts::with_size(W as u32, H as u32)
    }
}

/// (from, to, intensity, is smoke)
type Seg = ((i64, i64), (i64, i64), u32, bool);

/// 10^5 segments of 2 to 10 pixels, a third of them smoke.
fn segments() -> Vec<Seg> {
    let mut r = Stream::new(3, 3);
    (0..100_000)
        .map(|k| {
            let a = (
                (r.below(W as u64) as i64) * SUB,
                (r.below(H as u64) as i64) * SUB,
            );
            let b = (
                a.0 + r.below(8 * SUB as u64) as i64 - 4 * SUB,
                a.1 - r.below(10 * SUB as u64) as i64,
            );
            (a, b, r.below(65536) as u32, k % 3 == 0)
        })
        .collect()
}

fn frame(c: &mut Criterion) {
    let segs = segments();
    let o = opts();
    let bg = vec![BACKGROUND; W * H];
    let mut g = c.benchmark_group("render_1024x768");
    g.sample_size(10);
    g.bench_function("frame_1e5_streamlines", |b| {
        b.iter(|| {
            let mut flame = ZBuffer::new(W, H);
            let mut smoke = ZBuffer::new(W, H);
            for &(a, e, ic, s) in &segs {
                if s { &mut smoke } else { &mut flame }.segment(a, e, ic, o.w);
            }
            let (mut f, mut sm) = (Vec::new(), Vec::new());
            low_pass(&flame.data, W, H, &mut f);
            low_pass(&smoke.data, W, H, &mut sm);
            compose(&bg, &f, &sm, &o)
        })
    });
    let mut z = ZBuffer::new(W, H);
    for &(a, e, ic, _) in &segs {
        z.segment(a, e, ic, o.w);
    }
    let mut out = Vec::new();
    g.bench_function("filter", |b| b.iter(|| low_pass(&z.data, W, H, &mut out)));
    let (mut f, mut sm) = (Vec::new(), Vec::new());
    low_pass(&z.data, W, H, &mut f);
    low_pass(&z.data, W, H, &mut sm);
    g.bench_function("composite", |b| b.iter(|| compose(&bg, &f, &sm, &o)));
    g.finish();
}

criterion_group!(benches, frame);
criterion_main!(benches);
