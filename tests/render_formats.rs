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
            println!("skipped: {} refuses fig07_ridge's dt", f.name());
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
