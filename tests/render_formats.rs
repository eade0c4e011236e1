//! The picture depends on the simulation's state, not on the format it was run in: the
//! renderer maps positions and temperatures to pixels and intensities from their exact
//! values in integer arithmetic of its own.

mod common;
use common::*;
use kaen::num::{Numeric, Real};
use kaen::render::composite::Frame;
use kaen::run::frames::Exposure;
use kaen::step::Engine;

/// The frame at `steps` and the height of the last step's longest streamline.
fn frame<N: Real>(name: &str, steps: u64) -> Option<(Frame, u32)> {
    let sc = experiment_scene(name);
    let p = kaen::scene::params::Params::<N>::from_scene(&sc).ok()?;
    let opts = sc.render.clone().expect("the scene has [render]");
    let mut eng = Engine::new(p);
    let mut ex = Exposure::new(opts, &eng);
    for _ in 0..steps {
        ex.before_step(&eng.world);
        eng.step();
        ex.after_step(&eng.world);
    }
    let (f, _, _, seg) = ex.layers(&eng);
    Some((f, seg.map_or(0, |s| s.ic)))
}

/// Peak signal-to-noise ratio of two frames, in dB (infinite when equal).
fn psnr(a: &Frame, b: &Frame) -> f64 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    let mse: f64 = a
        .rgb
        .iter()
        .zip(&b.rgb)
        .map(|(x, y)| (*x as f64 - *y as f64).powi(2))
        .sum::<f64>()
        / a.rgb.len() as f64;
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    }
}

/// Figure 7's steady stream: a streamline of T = t_ref and length 16 px with l_ref = 64 px
/// has the ridge height 65535 * 64 / (64 + 16) = 52428, in every format that holds the
/// scene (I16F16 capped it at half scale, 26212, before the renderer had its own integers).
/// Each end point is floored to 1/256 px, which moves the length by up to 1/256 px and the
/// height by up to 3 levels.
#[test]
fn the_ridge_peak_is_the_formula_in_every_format() {
    let mut formats = 0;
    for f in Numeric::ALL {
        let Some((_, peak)) = kaen::with_numeric!(f, N => frame::<N>("fig07_ridge", 12)) else {
            kaen::skip::skipped(format_args!("{} refuses fig07_ridge's dt", f.name()));
            continue;
        };
        assert!((52424..=52432).contains(&peak), "{}: peak {peak}", f.name());
        formats += 1;
    }
    assert!(formats >= 4);
}

/// The same scene in I16F16 and in f64: the states differ by rounding only, and so do the
/// frames, by a fraction of a level (a short campfire, before the runs part ways).
#[test]
fn frames_of_i16f16_and_f64_agree() {
    let (a, _) = frame::<kaen::num::I16F16>("fig07_ridge", 12).unwrap();
    let (b, _) = frame::<f64>("fig07_ridge", 12).unwrap();
    let p = psnr(&a, &b);
    println!("fig07_ridge: PSNR I16F16 against f64 {p:.1} dB");
    assert!(p > 45.0, "{p} dB");
    let (a, _) = frame::<kaen::num::I16F16>("campfire", 20).unwrap();
    let (b, _) = frame::<f64>("campfire", 20).unwrap();
    let p = psnr(&a, &b);
    println!("campfire, step 20: PSNR I16F16 against f64 {p:.1} dB");
    assert!(p > 30.0, "{p} dB");
}

/// Pixels at the flame's brightest colours (the top of the flame ramp) in the lower third
/// of a frame.
fn white_at_base(f: &Frame) -> usize {
    let (w, h) = (f.width as usize, f.height as usize);
    (2 * h / 3..h)
        .flat_map(|y| (0..w).map(move |x| (y * w + x) * 3))
        .filter(|&k| f.rgb[k] >= 250 && f.rgb[k + 1] >= 235 && f.rgb[k + 2] >= 140)
        .count()
}

/// The campfire at step 300: as many white pixels at the flame's base in I16F16 as in
/// I32F32, within a few per cent (before the renderer had its own integers, I16F16 had none).
#[test]
fn white_flame_base_in_i16f16_as_in_i32f32() {
    let (a, _) = frame::<kaen::num::I16F16>("campfire", 300).unwrap();
    let (b, _) = frame::<kaen::num::I32F32>("campfire", 300).unwrap();
    let (wa, wb) = (white_at_base(&a), white_at_base(&b));
    println!("campfire, step 300: white pixels at the base: I16F16 {wa}, I32F32 {wb}");
    assert!(wb > 500, "the flame's base must be white in I32F32: {wb}");
    let rel = (wa as f64 - wb as f64).abs() / wb as f64;
    assert!(rel < 0.05, "I16F16 {wa} against I32F32 {wb}");
}
