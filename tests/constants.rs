//! Every constant a run derives from its scene equals the correctly rounded value of its
//! exact formula, in every format, for every scene in experiments/. The expected values are
//! recomputed here, independently of the library: exact rationals from the scene's decimals
//! (num-rational), rounded by this file's own code (fixed formats: to nearest, ties away from
//! zero, as decimals are; f64: to nearest, through a 40-digit decimal that Rust parses
//! correctly rounded).

mod common;
use common::*;
use kaen::input::Val;
use kaen::num::{Numeric, Real};
use kaen::scene::params::Params;
use kaen::scene::Scene;
use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational as Q;
use num_traits::{One, Signed, ToPrimitive, Zero};

fn q(v: &Val) -> Q {
    Q::new(BigInt::from(v.d.mant), BigInt::from(10).pow(v.d.scale))
}

fn text(s: &str) -> Q {
    let (int, frac) = s.split_once('.').unwrap_or((s, ""));
    let digits: BigInt = format!("{int}{frac}").parse().unwrap();
    Q::new(digits, BigInt::from(10).pow(frac.len() as u32))
}

/// The value of format N nearest to `x`, as an exact rational.
fn rounded<N: Real>(x: &Q) -> Q {
    if N::NAME == "f64" {
        // 40 significant digits, then Rust's correctly rounded parse.
        let neg = x.is_negative();
        let a = x.abs();
        if a.is_zero() {
            return Q::zero();
        }
        let mut e = 0i32;
        let ten = Q::from_integer(BigInt::from(10));
        let mut m = a.clone();
        while m >= ten {
            m /= &ten;
            e += 1;
        }
        while m < Q::one() {
            m *= &ten;
            e -= 1;
        }
        let digits = (m * Q::from_integer(BigInt::from(10).pow(39))).to_integer();
        let s = format!("{}{}e{}", if neg { "-" } else { "" }, digits, e - 39);
        return Q::from_float(s.parse::<f64>().unwrap()).unwrap();
    }
    let scale = BigInt::one() << N::FRAC_BITS as usize;
    let n = x.numer() * &scale;
    let (quot, rem) = n.abs().div_rem(x.denom());
    let mag = if rem * 2 >= *x.denom() {
        quot + 1
    } else {
        quot
    };
    let raw = if n.is_negative() { -mag } else { mag };
    Q::new(raw, scale)
}

/// ln x for x >= 1 to far beyond any format: k ln 2 + 2 atanh((m - 1)/(m + 1)).
fn ln(x: &Q) -> Q {
    let atanh = |z: Q| {
        let (mut term, mut sum) = (z.clone(), Q::zero());
        let z2 = &z * &z;
        for k in 0..120u32 {
            sum += &term / Q::from_integer(BigInt::from(2 * k + 1));
            term *= &z2;
        }
        sum * Q::from_integer(BigInt::from(2))
    };
    let two = Q::from_integer(BigInt::from(2));
    let ln2 = atanh(Q::new(1.into(), 3.into()));
    let (mut m, mut k) = (x.clone(), 0i64);
    while m >= two {
        m /= &two;
        k += 1;
    }
    let z = (&m - Q::one()) / (&m + Q::one());
    ln2 * Q::from_integer(BigInt::from(k)) + atanh(z)
}

/// Asserts that `got` is the format's nearest value to `exact`.
fn check<N: Real>(scene: &str, what: &str, got: N, exact: &Q, checked: &mut usize) {
    let want = rounded::<N>(exact);
    assert_eq!(
        got.to_rational(),
        want,
        "{scene} in {}: {what} = {} is not the nearest value to {}",
        N::NAME,
        got.to_f64(),
        exact.to_f64().unwrap()
    );
    *checked += 1;
}

fn constants_of<N: Real>(name: &str, sc: &Scene) -> usize {
    let Ok(p) = Params::<N>::from_scene(sc) else {
        // The format cannot hold the scene (I24F8 and the scenes' dt): nothing to check.
        kaen::skip::skipped(format_args!(
            "{name} in {} (the format refuses the scene)",
            N::NAME
        ));
        return 0;
    };
    let mut n = 0;
    let dt = q(&sc.dt);
    // [particles]: the kernels' ranges.
    let (d, d1) = (q(&sc.particles.d), q(&sc.particles.d1));
    check(name, "D²", p.p.k.d2, &(&d * &d), &mut n);
    check(name, "D1²", p.p.k.d1_2, &(&d1 * &d1), &mut n);
    if !d.is_zero() {
        check(name, "1/D²", p.p.k.inv_d2, &(Q::one() / (&d * &d)), &mut n);
    }
    if !d1.is_zero() {
        check(
            name,
            "1/D1²",
            p.p.k.inv_d1_2,
            &(Q::one() / (&d1 * &d1)),
            &mut n,
        );
    }
    // [vortices.random]: births and decay per step, the inverse-CDF constants.
    if let (Some(e), Some(r)) = (&sc.vortices.random, &p.random) {
        check(name, "rate dt", r.d.per_step, &(q(&e.rate.0) * &dt), &mut n);
        let vs = q(&e.decay_speed.0);
        check(name, "v_s dt", r.d.decay_step, &(vs * &dt), &mut n);
        let qq = q(&e.size_exponent) + Q::one();
        check(name, "q", r.d.q, &qq, &mut n);
        if !qq.is_zero() {
            check(name, "1/q", r.d.inv_q, &qq.recip(), &mut n);
        }
        let ratio = q(&e.radius_max) / q(&e.radius_min);
        check(name, "ln ratio", r.d.ln_ratio, &ln(&ratio), &mut n);
        if qq.is_integer() {
            let k = qq.to_integer().to_i32().unwrap();
            let base = if k < 0 { ratio.clone() } else { ratio.recip() };
            // q < 0: (R_max/R_min)^q; q > 0: (R_min/R_max)^q; both in (0, 1].
            let pow = num_traits::pow(base, k.unsigned_abs() as usize);
            let want = if k < 0 { pow.recip() } else { pow };
            check(name, "ratio^q", r.d.ratio_pow, &want, &mut n);
        }
    }
    for (e, s) in sc.vortices.scripted.iter().zip(&p.scripted) {
        if let kaen::vortex::life::VortexMode::Life { decay_speed, .. } = &e.mode {
            check(
                name,
                "scripted v_s dt",
                s.decay_step,
                &(q(&decay_speed.0) * &dt),
                &mut n,
            );
        }
    }
    // [[obstacle]]: a circle's r².
    for (e, s) in sc.obstacles.iter().zip(&p.obstacles) {
        if let (
            kaen::obstacle::Body::Circle { radius, .. },
            kaen::obstacle::Shape::Circle { r2, .. },
        ) = (&e.body, s)
        {
            check(name, "r²", *r2, &(q(radius) * q(radius)), &mut n);
        }
    }
    // [[fuel]]: eq. (14)'s constants, the grid's centre and rest pose, path angles.
    let deg = text("0.0174532925199432957692369076848861271344");
    for (e, f) in sc.fuels.iter().zip(&p.fuels) {
        let (l, cv) = (q(&e.cell), q(&e.c_v.0));
        let cap = &cv * &l * &l;
        check(
            name,
            "kappa",
            f.kappa,
            &(q(&e.lambda.0) * &dt / &cap),
            &mut n,
        );
        check(name, "eta", f.eta, &(q(&e.h.0) * &dt / (&cv * &l)), &mut n);
        check(name, "sigma", f.sigma, &(q(&e.c_s.0) / &cap), &mut n);
        let half = |k: u32| &l * Q::new(BigInt::from(k), BigInt::from(2));
        check(name, "grid centre x", f.g_ref.0, &half(e.nx), &mut n);
        check(name, "grid centre y", f.g_ref.1, &half(e.ny), &mut n);
        if f.path.is_empty() {
            check(
                name,
                "rest x",
                f.rest.x,
                &(q(&e.origin.0) + half(e.nx)),
                &mut n,
            );
            check(
                name,
                "rest y",
                f.rest.y,
                &(q(&e.origin.1) + half(e.ny)),
                &mut n,
            );
        }
        for ((_, _, _, a), (_, _, _, got)) in e.path.iter().zip(&f.path) {
            check(name, "angle in radians", *got, &(q(a) * &deg), &mut n);
        }
    }
    // The motion clock of 4 substeps (the accuracy study's dt ladder).
    let mut sub = p.clone();
    if sub.set_substeps(4).is_ok() {
        let (a, b) = (q(&sc.particles.alpha), q(&sc.particles.beta));
        let four = Q::from_integer(BigInt::from(4));
        check(name, "dt/4", sub.motion.dt, &(&dt / &four), &mut n);
        let alpha = Q::one() - (Q::one() - a) / &four;
        check(name, "1 - (1 - alpha)/4", sub.motion.alpha, &alpha, &mut n);
        check(name, "beta/4", sub.motion.beta, &(b / &four), &mut n);
    }
    n
}

#[test]
fn every_derived_constant_is_its_exact_value_rounded_once() {
    let mut checked = 0;
    for name in experiment_names() {
        let sc = experiment_scene(&name);
        for f in Numeric::ALL {
            checked += kaen::with_numeric!(f, N => constants_of::<N>(&name, &sc));
        }
    }
    // Every scene in the four formats that hold it: hundreds of constants.
    assert!(checked > 300, "only {checked} constants checked");
}

/// The table of `--explain` and summary.json holds the same values: each constant's value is
/// the nearest of the format to its exact value.
#[test]
fn the_constants_table_holds_nearest_values() {
    for name in ["board", "campfire", "torch"] {
        let sc = experiment_scene(name);
        let p = Params::<kaen::num::I16F16>::from_scene(&sc).unwrap();
        assert!(p.constants.len() > 20, "{name}");
        for c in &p.constants {
            assert_eq!(
                c.value,
                rounded::<kaen::num::I16F16>(&c.exact),
                "{name}: {}",
                c.name
            );
        }
        assert!(p.constants.iter().any(|c| c.name.ends_with("inv_D2")));
    }
}
