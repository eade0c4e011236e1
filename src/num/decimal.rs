//! Exact decimal numbers as written in a scene file.
//!
//! A scene's values are converted to the simulation's number type once, at load time, from
//! the literal text, so `0.1` becomes the nearest `I16F16` to one tenth (not to the binary
//! double nearest one tenth). A `Decimal` is `mant / 10^scale`, exactly.

use std::fmt;

/// At most this many significant digits: keeps every conversion inside `i128`.
const MAX_DIGITS: usize = 24;
const MAX_SCALE: u32 = 30;

#[derive(Clone, Copy, PartialEq, Eq)]
pub struct Decimal {
    pub mant: i128,
    pub scale: u32,
}

impl fmt::Debug for Decimal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self)
    }
}

/// As its exact decimal text (a JSON number would be read back as a binary float).
impl serde::Serialize for Decimal {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl fmt::Display for Decimal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.scale == 0 {
            return write!(f, "{}", self.mant);
        }
        let p = 10i128.pow(self.scale);
        let sign = if self.mant < 0 { "-" } else { "" };
        let a = self.mant.unsigned_abs();
        write!(
            f,
            "{sign}{}.{:0w$}",
            a / p as u128,
            a % p as u128,
            w = self.scale as usize
        )
    }
}

impl Decimal {
    pub const ZERO: Decimal = Decimal { mant: 0, scale: 0 };

    pub const fn int(v: i64) -> Decimal {
        Decimal {
            mant: v as i128,
            scale: 0,
        }
    }

    /// Parses a TOML number literal: sign, digits with `_`, optional fraction and exponent.
    /// Returns `None` for anything else (inf, nan, hex, too many digits).
    pub fn parse(text: &str) -> Option<Decimal> {
        let t = text.trim().replace('_', "");
        let (neg, body) = match t.as_bytes().first()? {
            b'-' => (true, &t[1..]),
            b'+' => (false, &t[1..]),
            _ => (false, &t[..]),
        };
        let (num, exp) = match body.find(['e', 'E']) {
            Some(i) => (&body[..i], body[i + 1..].parse::<i32>().ok()?),
            None => (body, 0),
        };
        let (ip, fp) = match num.find('.') {
            Some(i) => (&num[..i], &num[i + 1..]),
            None => (num, ""),
        };
        if ip.is_empty() || !ip.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        if !fp.bytes().all(|b| b.is_ascii_digit()) || (num.contains('.') && fp.is_empty()) {
            return None;
        }
        let digits = format!("{ip}{fp}");
        let digits = digits.trim_start_matches('0');
        if digits.len() > MAX_DIGITS {
            return None;
        }
        let mut mant: i128 = if digits.is_empty() {
            0
        } else {
            digits.parse().ok()?
        };
        let mut scale = fp.len() as i64 - exp as i64;
        while scale < 0 {
            mant = mant.checked_mul(10)?;
            scale += 1;
        }
        if scale > MAX_SCALE as i64 {
            // Drop digits below 10^-30 with rounding: far below any format's resolution.
            while scale > MAX_SCALE as i64 {
                mant = (mant + 5) / 10;
                scale -= 1;
            }
        }
        if neg {
            mant = -mant;
        }
        Some(Decimal {
            mant,
            scale: scale as u32,
        })
    }

    /// An integer-valued decimal from a double that holds an integer exactly (TOML hex/oct
    /// integer literals), else `None`.
    pub fn from_exact_int(v: f64) -> Option<Decimal> {
        if v.fract() == 0.0 && v.abs() < 9.0e15 {
            Some(Decimal::int(v as i64))
        } else {
            None
        }
    }

    /// round(self * 2^frac) as an integer, ties away from zero; `None` if it overflows i128.
    pub fn to_scaled(self, frac: u32) -> Option<i128> {
        let p = 10i128.checked_pow(self.scale)?;
        let num = self.mant.checked_mul(1i128.checked_shl(frac)?)?;
        let q = num.abs() / p;
        let r = num.abs() % p;
        let q = if 2 * r >= p { q + 1 } else { q };
        Some(if num < 0 { -q } else { q })
    }

    /// round(self / other) to the nearest integer (ties away from zero); None if other is 0.
    pub fn div_round(self, other: Decimal) -> Option<i128> {
        if other.mant == 0 {
            return None;
        }
        // a/10^sa / (b/10^sb) = a*10^sb / (b*10^sa)
        let n = self.mant.checked_mul(10i128.checked_pow(other.scale)?)?;
        let d = other.mant.checked_mul(10i128.checked_pow(self.scale)?)?;
        let (n, d) = if d < 0 { (-n, -d) } else { (n, d) };
        let q = n.abs() / d;
        let r = n.abs() % d;
        let q = if 2 * r >= d { q + 1 } else { q };
        Some(if n < 0 { -q } else { q })
    }

    /// self - other, exactly.
    pub fn minus(self, other: Decimal) -> Decimal {
        let s = self.scale.max(other.scale);
        Decimal {
            mant: self.mant * 10i128.pow(s - self.scale) - other.mant * 10i128.pow(s - other.scale),
            scale: s,
        }
    }

    pub fn is_zero(self) -> bool {
        self.mant == 0
    }

    pub fn is_negative(self) -> bool {
        self.mant < 0
    }

    /// Exact comparison.
    pub fn cmp_exact(self, other: Decimal) -> std::cmp::Ordering {
        let s = self.scale.max(other.scale);
        let a = self.mant * 10i128.pow(s - self.scale);
        let b = other.mant * 10i128.pow(s - other.scale);
        a.cmp(&b)
    }

    /// The nearest double: for output, validation messages and the f64 reference backend.
    pub fn to_f64(self) -> f64 {
        format!("{self}").parse().unwrap_or(f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_toml_number_forms() {
        let d = |s| Decimal::parse(s).unwrap();
        assert_eq!(d("0.1"), Decimal { mant: 1, scale: 1 });
        assert_eq!(
            d("-2.50"),
            Decimal {
                mant: -250,
                scale: 2
            }
        );
        assert_eq!(d("1e-3"), Decimal { mant: 1, scale: 3 });
        assert_eq!(
            d("1_000"),
            Decimal {
                mant: 1000,
                scale: 0
            }
        );
        assert_eq!(
            d("+3.5E2"),
            Decimal {
                mant: 350,
                scale: 0
            }
        );
        assert_eq!(format!("{}", d("-0.05")), "-0.05");
        for bad in ["inf", "nan", "-inf", "0x10", "", "1.", ".5", "1e", "--1"] {
            assert!(Decimal::parse(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn converts_with_exact_rounding() {
        // 0.1 * 2^16 = 6553.6 -> 6554; -0.1 -> -6554 (sign-symmetric).
        assert_eq!(Decimal::parse("0.1").unwrap().to_scaled(16), Some(6554));
        assert_eq!(Decimal::parse("-0.1").unwrap().to_scaled(16), Some(-6554));
        // A tie rounds away from zero: 2^-17 * 2^16 = 0.5 -> 1.
        assert_eq!(
            Decimal::parse("0.00000762939453125").unwrap().to_scaled(16),
            Some(1)
        );
        assert_eq!(
            Decimal::parse("1.0")
                .unwrap()
                .div_round(Decimal::parse("0.3").unwrap()),
            Some(3)
        );
        assert_eq!(
            Decimal::parse("0.5")
                .unwrap()
                .div_round(Decimal::parse("0.02").unwrap()),
            Some(25)
        );
    }
}
