//! Sources (docs/method.md §3.1) tested directly: how many particles a step, their ids,
//! kind and temperature, and where they are born: a point's square jitter and a box, by
//! their bounds and their first two moments, and a box carried by a path.

mod common;
use common::*;
use kaen::num::{Real, I16F16, I32F32};
use kaen::scene::Kind;
use kaen::step::Engine;

/// A still world (nothing moves, nothing cools) with the given `[[source]]` tables.
fn still(sources: &str) -> String {
    format!("{}[particles]\nalpha = 1.0\n{sources}", header(10))
}

/// The positions of the particles born in the last step (ids from `first` on).
fn born_since<N: Real>(e: &Engine<N>, first: u64) -> Vec<(f64, f64)> {
    let ps = &e.world.particles;
    (0..ps.len())
        .filter(|&i| ps.id[i] >= first)
        .map(|i| (ps.x[i].to_f64(), ps.y[i].to_f64()))
        .collect()
}

/// Mean and variance.
fn moments(v: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = v.clone().count() as f64;
    let mean = v.clone().sum::<f64>() / n;
    (mean, v.map(|x| (x - mean).powi(2)).sum::<f64>() / n)
}

/// A uniform variable on an interval of width `w` sampled `n` times: its mean within 5
/// standard errors of the centre and its variance within 10 % of w²/12.
fn uniform(sample: &[f64], centre: f64, w: f64, what: &str) {
    let n = sample.len() as f64;
    let (mean, var) = moments(sample.iter().copied());
    let se = (w * w / 12.0 / n).sqrt();
    assert!(
        (mean - centre).abs() < 5.0 * se,
        "{what}: mean {mean}, want {centre}"
    );
    assert!(
        (var / (w * w / 12.0) - 1.0).abs() < 0.1,
        "{what}: variance {var}, want {}",
        w * w / 12.0
    );
}

fn counts_and_ids<N: Real>() {
    let src = still(
        "[[source]]\nshape = \"point\"\nx = 1.0\ny = 1.0\nrate = 3\nT0 = 1.5\n\
         [[source]]\nshape = \"point\"\nkind = \"smoke\"\nx = 3.0\ny = 1.0\nrate = 2\nT0 = 0.25\n",
    );
    let mut e = engine::<N>(&src);
    for step in 1..=5u64 {
        let r = e.step();
        assert_eq!(r.particle_births, 5, "{}", N::NAME);
        let ps = &e.world.particles;
        assert_eq!(ps.len() as u64, 5 * step);
        assert_eq!(e.world.next_particle_id, 5 * step);
        // Ids are 0, 1, 2, ... in the order of birth: the sources' order within a step.
        assert_eq!(ps.id, (0..5 * step).collect::<Vec<_>>(), "{}", N::NAME);
        for i in 0..ps.len() {
            let first = i % 5 < 3;
            let (kind, t0, x) = if first {
                (Kind::Flame, 1.5, 1.0)
            } else {
                (Kind::Smoke, 0.25, 3.0)
            };
            assert_eq!(ps.kind[i], kind);
            assert_eq!((ps.temp[i].to_f64(), ps.x[i].to_f64()), (t0, x));
        }
    }
}

#[test]
fn sources_emit_their_rate_with_ids_in_order_i16f16() {
    counts_and_ids::<I16F16>();
}

#[test]
fn sources_emit_their_rate_with_ids_in_order_i32f32() {
    counts_and_ids::<I32F32>();
}

fn jitter<N: Real>() {
    let src = still(
        "[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.5\njitter = 0.25\nrate = 4000\nT0 = 1.0\n",
    );
    let mut e = engine::<N>(&src);
    e.step();
    let p = born_since(&e, 0);
    assert_eq!(p.len(), 4000);
    for &(x, y) in &p {
        assert!(
            (1.75..2.25).contains(&x) && (1.25..1.75).contains(&y),
            "{}: ({x}, {y}) outside the jitter square",
            N::NAME
        );
    }
    let xs: Vec<f64> = p.iter().map(|q| q.0).collect();
    let ys: Vec<f64> = p.iter().map(|q| q.1).collect();
    uniform(&xs, 2.0, 0.5, "jitter x");
    uniform(&ys, 1.5, 0.5, "jitter y");
    // x and y are drawn separately: uncorrelated.
    let (mx, my) = (moments(xs.iter().copied()).0, moments(ys.iter().copied()).0);
    let cov = p.iter().map(|&(x, y)| (x - mx) * (y - my)).sum::<f64>() / 4000.0;
    assert!(
        cov.abs() < 5.0 * (0.5f64.powi(2) / 12.0) / 4000f64.sqrt(),
        "cov {cov}"
    );
}

#[test]
fn a_point_source_jitters_uniformly_in_its_square_i16f16() {
    jitter::<I16F16>();
}

#[test]
fn a_point_source_jitters_uniformly_in_its_square_i32f32() {
    jitter::<I32F32>();
}

fn boxed<N: Real>(path: &str, centre: (f64, f64)) {
    let src = still(&format!(
        "[[source]]\nshape = \"box\"\nx_min = 1.0\nx_max = 3.0\ny_min = 0.5\ny_max = 1.0\nrate = 4000\nT0 = 1.0\n{path}"
    ));
    let mut e = engine::<N>(&src);
    e.step();
    let p = born_since(&e, 0);
    let (hw, hh) = (1.0, 0.25);
    for &(x, y) in &p {
        assert!(
            x >= centre.0 - hw && x < centre.0 + hw && y >= centre.1 - hh && y < centre.1 + hh,
            "{}: ({x}, {y}) outside the box at {centre:?}",
            N::NAME
        );
    }
    let xs: Vec<f64> = p.iter().map(|q| q.0).collect();
    let ys: Vec<f64> = p.iter().map(|q| q.1).collect();
    uniform(&xs, centre.0, 2.0 * hw, "box x");
    uniform(&ys, centre.1, 2.0 * hh, "box y");
}

#[test]
fn a_box_source_fills_its_box_uniformly() {
    boxed::<I16F16>("", (2.0, 0.75));
    boxed::<I32F32>("", (2.0, 0.75));
}

/// A box on a path keeps its size and puts its centre where the path is.
#[test]
fn a_box_source_on_a_path_is_centred_on_the_path() {
    let path = "path = [{ time = 0.0, x = 1.5, y = 2.5 }, { time = 1.0, x = 1.5, y = 2.5 }]\n";
    boxed::<I16F16>(path, (1.5, 2.5));
    boxed::<I32F32>(path, (1.5, 2.5));
}
