//! Error bounds of every math function against f64 over its whole input range, and the
//! arithmetic's sign symmetry and saturation counting.

use kaen::num::{sat, Decimal, Real, I16F16, I24F8, I32F32, I48F16};

/// Walks the whole non-negative range of a format in `n` steps (plus the small end densely).
fn samples<N: Real>(hi: f64, n: i64) -> Vec<N> {
    let mut v: Vec<N> = (0..=n)
        .map(|k| ratio_of::<N>(hi * k as f64 / n as f64))
        .collect();
    for k in 0..2000 {
        v.push(N::EPS.mul_ratio(k, 1));
    }
    v
}

fn ratio_of<N: Real>(x: f64) -> N {
    N::from_decimal(Decimal::parse(&format!("{x:.9}")).unwrap()).unwrap_or(N::MAX)
}

fn ulp<N: Real>() -> f64 {
    N::EPS.to_f64()
}

fn exp_neg_bound<N: Real>(ulps: f64) {
    let max = N::MAX.to_f64().min(200.0);
    for x in samples::<N>(max, 200_000) {
        let got = x.exp_neg().to_f64();
        let want = (-x.to_f64()).exp();
        assert!(
            (got - want).abs() <= ulps * ulp::<N>(),
            "{} exp(-{}) = {got}, want {want}",
            N::NAME,
            x.to_f64()
        );
    }
    // The whole input range: beyond 64 it is exactly 0; the largest input too.
    assert_eq!(N::MAX.exp_neg(), N::ZERO);
    assert_eq!(N::ZERO.exp_neg(), N::ONE);
}

#[test]
fn exp_neg_error_bounds() {
    exp_neg_bound::<I16F16>(1.0);
    exp_neg_bound::<I48F16>(1.0);
    exp_neg_bound::<I24F8>(1.0);
    exp_neg_bound::<I32F32>(1.0);
}

fn sqrt_bound<N: Real>() {
    let max = N::MAX.to_f64();
    for x in samples::<N>(max.min(1e6), 100_000)
        .into_iter()
        .chain([N::MAX])
    {
        let got = x.sqrt().to_f64();
        let want = x.to_f64().sqrt();
        assert!(
            (got - want).abs() <= 0.5 * ulp::<N>() + 1e-9 * want,
            "{} sqrt({}) = {got}, want {want}",
            N::NAME,
            x.to_f64()
        );
    }
    assert_eq!(N::ONE.neg().sqrt(), N::ZERO);
}

#[test]
fn sqrt_error_bounds() {
    sqrt_bound::<I16F16>();
    sqrt_bound::<I48F16>();
    sqrt_bound::<I24F8>();
    sqrt_bound::<I32F32>();
}

fn ln_exp_bound<N: Real>(ln_ulps: f64) {
    let max = N::MAX.to_f64();
    for x in samples::<N>(max.min(1e6), 50_000) {
        if x <= N::ZERO {
            continue;
        }
        let got = x.ln().to_f64();
        let want = x.to_f64().ln();
        assert!(
            (got - want).abs() <= ln_ulps * ulp::<N>(),
            "{} ln({}) = {got}, want {want}",
            N::NAME,
            x.to_f64()
        );
    }
    // exp over [-20, ln(MAX)): relative error 2^-40 plus half an ulp.
    let top = max.ln().min(30.0);
    for k in 0..=20_000 {
        let y = -20.0 + (top + 20.0) * k as f64 / 20_000.0;
        let x = ratio_of::<N>(y);
        let got = x.exp().to_f64();
        let want = x.to_f64().exp();
        assert!(
            (got - want).abs() <= 0.5 * ulp::<N>() + want * 1e-12 + 1e-300,
            "{} exp({}) = {got}, want {want}",
            N::NAME,
            x.to_f64()
        );
    }
    let before = sat::total();
    assert_eq!(ratio_of::<N>(max.ln() + 1.0).exp(), N::MAX);
    assert!(sat::total() > before, "exp overflow is counted");
}

#[test]
fn ln_exp_error_bounds() {
    ln_exp_bound::<I16F16>(0.5);
    ln_exp_bound::<I32F32>(0.5);
    ln_exp_bound::<I48F16>(0.5);
    ln_exp_bound::<I24F8>(0.5);
}

fn mul_div_exact<N: Real>() {
    let vals: Vec<N> = [-3.7, -1.0, -0.013, 0.0, 0.0004, 0.5, 1.25, 7.9, 100.3]
        .iter()
        .map(|v| ratio_of::<N>(*v))
        .collect();
    for &a in &vals {
        for &b in &vals {
            // Sign symmetry: no floor bias.
            assert_eq!(a.neg().mul(b), a.mul(b).neg());
            let exact = a.to_f64() * b.to_f64();
            let p = a.mul(b).to_f64();
            if exact.abs() < N::MAX.to_f64() {
                assert!((p - exact).abs() <= 0.5 * ulp::<N>() + 1e-15);
            } else {
                assert_eq!(p.abs(), N::MAX.to_f64(), "saturates symmetrically");
            }
            if !b.is_zero() {
                assert_eq!(a.neg().div(b), a.div(b).neg());
                let exact = a.to_f64() / b.to_f64();
                let q = a.div(b).to_f64();
                if exact.abs() < N::MAX.to_f64() {
                    assert!((q - exact).abs() <= 0.5 * ulp::<N>() + 1e-15);
                } else {
                    assert_eq!(q.abs(), N::MAX.to_f64(), "saturates symmetrically");
                }
            }
        }
    }
}

#[test]
fn mul_div_round_to_nearest_and_are_sign_symmetric() {
    mul_div_exact::<I16F16>();
    mul_div_exact::<I32F32>();
    mul_div_exact::<I48F16>();
}

#[test]
fn saturations_are_counted_not_wrapped() {
    let (r, n) = sat::measure(|| {
        let big = I16F16::MAX;
        let a = big.add(I16F16::ONE);
        let b = big.mul(I16F16::from_int(2));
        let c = I16F16::ONE.div(I16F16::ZERO);
        let d = big.neg().sub(I16F16::from_int(10));
        (a, b, c, d)
    });
    assert_eq!(r.0, I16F16::MAX);
    assert_eq!(r.1, I16F16::MAX);
    assert_eq!(r.2, I16F16::MAX);
    assert_eq!(r.3, I16F16::MAX.neg());
    assert_eq!(n, 4);
    // The f64 reference saturates the same way at ±2^31.
    let (v, n) = sat::measure(|| 2.0e9f64.add(2.0e9));
    assert_eq!(v, 2147483648.0);
    assert_eq!(n, 1);
}

#[test]
fn reductions_are_exact_and_order_free() {
    let xs: Vec<I16F16> = (0..1000)
        .map(|k| I16F16::ratio(k * 7919 % 1000 - 500, 37))
        .collect();
    let fwd = xs
        .iter()
        .fold(I16F16::ACC_ZERO, |a, &x| I16F16::acc_add(a, x));
    let rev = xs
        .iter()
        .rev()
        .fold(I16F16::ACC_ZERO, |a, &x| I16F16::acc_add(a, x));
    assert_eq!(fwd, rev);
    // Intermediate sums beyond the format's range do not saturate: only the result does.
    let big = [I16F16::MAX, I16F16::MAX, I16F16::MIN, I16F16::MIN];
    let (s, n) = sat::measure(|| {
        I16F16::acc_finish(
            big.iter()
                .fold(I16F16::ACC_ZERO, |a, &x| I16F16::acc_add(a, x)),
        )
    });
    assert_eq!(n, 0);
    assert_eq!(s, I16F16::EPS.mul_ratio(-2, 1));
}

#[test]
fn norm2_and_tail_division_keep_short_range_precision() {
    // (dx² + dy²) / D² for dx = 0.003: rounding dx² first in I16F16 would give 9e-6 -> 1 ulp.
    let dx = I16F16::ratio(3, 1000);
    let s = I16F16::norm2_mul(dx, dx, I16F16::from_int(10_000)).to_f64();
    let want = 2.0 * dx.to_f64().powi(2) * 10_000.0;
    assert!((s - want).abs() <= 1.0 * ulp::<I16F16>(), "{s} vs {want}");
    let g = I16F16::ratio(1, 20);
    let k = I16F16::div_norm2(g, dx, dx).to_f64();
    let want = 0.05 / (2.0 * dx.to_f64().powi(2));
    assert!((k - want).abs() / want < 1e-4, "{k} vs {want}");
}
