//! Exact rational arithmetic for the constants a run derives from its scene: each is computed
//! from the scene's exact decimals without rounding and rounded once to the run's format
//! ([`Real::from_rational`]). Output code uses the same exact values to stay independent of
//! the simulation's format.

use super::{Decimal, Real};
use num_bigint::BigInt;
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// An exact rational number.
pub type Q = BigRational;

/// A decimal, exactly.
pub fn of_decimal(d: Decimal) -> Q {
    Q::new(BigInt::from(d.mant), BigInt::from(10).pow(d.scale))
}

/// An integer, exactly.
pub fn int(v: i64) -> Q {
    Q::from_integer(BigInt::from(v))
}

/// A decimal constant of the code, exactly (e.g. π/180 to 40 digits).
pub fn of_text(s: &str) -> Q {
    of_decimal(Decimal::parse(s).expect("a decimal constant"))
}

/// round(q · 2^frac) to the nearest integer, ties away from zero (as decimals are rounded to
/// the fixed formats); `None` beyond i128.
pub fn round_scaled(q: &Q, frac: u32) -> Option<i128> {
    let scaled = q * Q::from_integer(BigInt::one() << frac as usize);
    let (n, d) = (scaled.numer().abs(), scaled.denom().clone());
    let (quot, rem) = n.div_rem(&d);
    let up = rem * 2u32 >= d;
    let mag = if up { quot + 1u32 } else { quot };
    let v = mag.to_i128()?;
    Some(if q.is_negative() { -v } else { v })
}

/// The double nearest to q (ties to even, as the parsing of decimal text rounds).
pub fn round_f64(q: &Q) -> f64 {
    if q.is_zero() {
        return 0.0;
    }
    let (n, d) = (q.numer().abs(), q.denom().clone());
    // k such that 2^52 <= |q| 2^k < 2^53.
    let mut k = 52 - (n.bits() as i64 - d.bits() as i64);
    let scaled = |k: i64| -> (BigInt, BigInt) {
        if k >= 0 {
            (&n << k as usize, d.clone())
        } else {
            (n.clone(), &d << (-k) as usize)
        }
    };
    let (mut a, mut b) = scaled(k);
    while a.clone() / &b >= BigInt::one() << 53 {
        k -= 1;
        (a, b) = scaled(k);
    }
    while a.clone() / &b < BigInt::one() << 52 {
        k += 1;
        (a, b) = scaled(k);
    }
    let (m, rem) = a.div_rem(&b);
    let twice = rem * 2u32;
    let m = match twice.cmp(&b) {
        std::cmp::Ordering::Greater => m + 1u32,
        std::cmp::Ordering::Equal if m.is_odd() => m + 1u32,
        _ => m,
    };
    let v = m.to_f64().unwrap_or(f64::INFINITY) * 2f64.powi(-(k as i32));
    if q.is_negative() {
        -v
    } else {
        v
    }
}

/// 2^62, the scale of [`super::qmath`]'s Q62 values.
fn q62() -> BigInt {
    BigInt::one() << 62usize
}

/// ln q for q > 0, by the integer code of [`super::qmath`] to about 2^-60 absolute: how a
/// transcendental constant is made before its one rounding to the run's format.
pub fn ln(q: &Q) -> Option<Q> {
    let x = round_scaled(q, 62)?;
    Some(Q::new(BigInt::from(super::qmath::ln_q62(x)?), q62()))
}

/// exp q, by the integer code of [`super::qmath`] (below 2^-48 relative).
pub fn exp(q: &Q) -> Option<Q> {
    let y = round_scaled(q, 62)?;
    Some(Q::new(BigInt::from(super::qmath::exp_q62(y)?), q62()))
}

/// q^n for an integer n, exactly (q ≠ 0 when n < 0).
pub fn powi(q: &Q, n: i32) -> Q {
    let p = num_traits::pow(q.clone(), n.unsigned_abs() as usize);
    if n < 0 {
        p.recip()
    } else {
        p
    }
}

/// floor((a + b q) / c) for c > 0, saturating to the i64 range.
pub fn floor_affine(q: &Q, a: i128, b: i128, c: i128) -> i64 {
    let v = (Q::from_integer(BigInt::from(a)) + q * Q::from_integer(BigInt::from(b)))
        / Q::from_integer(BigInt::from(c));
    let f = v.floor().to_integer();
    f.to_i64()
        .unwrap_or(if f.is_negative() { i64::MIN } else { i64::MAX })
}

/// The relative difference |a - b| / |b| (0 when both are 0; infinite when only b is 0).
pub fn rel_err(a: &Q, b: &Q) -> f64 {
    if b.is_zero() {
        return if a.is_zero() { 0.0 } else { f64::INFINITY };
    }
    ((a - b) / b).abs().to_f64().unwrap_or(f64::INFINITY)
}

/// An exact value for messages and tables: the nearest double, printed.
pub fn show(q: &Q) -> String {
    format!("{:e}", round_f64(q))
}

/// The exact value a format holds.
pub fn of<N: Real>(v: N) -> Q {
    v.to_rational()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_to_nearest_in_fixed_and_f64() {
        let q = of_text("0.1");
        assert_eq!(round_scaled(&q, 16), Some(6554)); // 6553.6
        assert_eq!(round_scaled(&-q.clone(), 16), Some(-6554));
        assert_eq!(round_scaled(&of_text("0.5"), 0), Some(1)); // a tie, away from zero
        assert_eq!(round_scaled(&of_text("-2.5"), 0), Some(-3));
        for s in [
            "0.1",
            "0.02",
            "1e-9",
            "123456.789",
            "-7.25",
            "3.1415926535897932384626",
        ] {
            let want: f64 = s.parse().unwrap();
            let d = Decimal::parse(s).unwrap();
            assert_eq!(round_f64(&of_decimal(d)), want, "{s}");
        }
        // 1/3 and 2/3 against the division the hardware rounds correctly.
        assert_eq!(round_f64(&Q::new(1.into(), 3.into())), 1.0 / 3.0);
        assert_eq!(round_f64(&Q::new((-2).into(), 3.into())), -2.0 / 3.0);
    }
}
