//! The scene file's values as the rules' sections read them: exact decimals with their keys
//! and places ([`Val`]), the checks made on them ([`Check`]), the one-line error
//! ([`SceneError`]), and the file's tables ([`Tab`]).
//!
//! Each rule declares its section once, in its own module, as one struct generic over the
//! value type, with [`section!`](crate::section): the same struct holds the checked decimals (`V = Val`) and,
//! converted once by the generated [`Convert`] implementation, the values in the run's number
//! type (`V = N`). Its loader is a short function that reads a [`Tab`]; the keys it reads are
//! the keys the file may have (any other key is refused at the end of loading).

pub mod error;
pub mod set;
mod table;

pub use error::{Loc, SceneError};
pub use table::{edit_distance, Doc, Tab};

use crate::num::exact::Q;
use crate::num::{Decimal, Real};
use num_traits::Zero;
use std::cell::RefCell;

/// A checked scene value: exact, with its key and place for messages.
#[derive(Clone, Debug, PartialEq)]
pub struct Val {
    pub d: Decimal,
    pub key: String,
    pub loc: Loc,
}

impl Val {
    /// A value the scene did not give (a default): its place is the top of the file.
    pub fn default_of(key: &str, d: Decimal) -> Val {
        Val {
            d,
            key: key.to_string(),
            loc: Loc { line: 1, col: 1 },
        }
    }

    pub fn is_zero(&self) -> bool {
        self.d.is_zero()
    }
}

/// What a number must satisfy.
#[derive(Clone, Copy, Debug)]
pub enum Check {
    Any,
    Positive,
    NonNegative,
    /// Inclusive range.
    Range(Decimal, Decimal),
}

impl Check {
    /// `Range` from decimal text (a constant of the code).
    pub fn range(lo: &str, hi: &str) -> Check {
        Check::Range(dec(lo), dec(hi))
    }

    /// `None` if `d` passes, else what it must be.
    pub fn fails(self, d: Decimal) -> Option<String> {
        use std::cmp::Ordering::*;
        match self {
            Check::Any => None,
            Check::Positive if d.cmp_exact(Decimal::ZERO) != Greater => {
                Some("must be greater than zero".into())
            }
            Check::NonNegative if d.is_negative() => Some("must not be negative".into()),
            Check::Range(lo, hi) if d.cmp_exact(lo) == Less || d.cmp_exact(hi) == Greater => {
                Some(format!("must lie in [{lo}, {hi}]"))
            }
            _ => None,
        }
    }
}

/// A decimal constant of the code.
pub fn dec(s: &str) -> Decimal {
    Decimal::parse(s).expect("a decimal constant")
}

/// Converts one checked value to `N`, or says at its line that `N` cannot hold it: outside
/// its range, or not zero but rounding to 0 (which would switch a rule off or make it
/// meaningless, as `D = 1e-7` or a domain 1e-9 wide would).
pub fn conv<N: Real>(file: &str, v: &Val) -> Result<N, SceneError> {
    let err = |msg: String| SceneError {
        file: file.to_string(),
        line: v.loc.line,
        col: v.loc.col,
        key: v.key.clone(),
        msg,
    };
    let n = N::from_decimal(v.d).ok_or_else(|| {
        err(format!(
            "{} is outside the range of the number format {}",
            v.d,
            N::NAME
        ))
    })?;
    if n.is_zero() && !v.d.is_zero() {
        return Err(err(rounds_to_zero::<N>(&v.d.to_string())));
    }
    Ok(n)
}

/// The message for a value that is not zero but that the format rounds to 0.
fn rounds_to_zero<N: Real>(what: &str) -> String {
    format!(
        "{what} is not zero but rounds to 0 in {} (whose smallest step is {:e}): use a larger value or a finer format",
        N::NAME,
        N::EPS.to_f64()
    )
}

/// A number the run uses, as the scene gives it or derived from it: its exact value and the
/// value its format holds (for `--explain` and summary.json).
#[derive(Clone, Debug)]
pub struct Constant {
    /// The key, or the derived constant's name.
    pub name: String,
    /// The scene keys it is derived from (empty for a scene value).
    pub keys: Vec<String>,
    /// How it is derived (empty for a scene value).
    pub formula: &'static str,
    pub exact: Q,
    pub value: Q,
}

impl Constant {
    /// |value - exact| / |exact|.
    pub fn rel_err(&self) -> f64 {
        crate::num::exact::rel_err(&self.value, &self.exact)
    }
}

/// A section (or a part of one) that converts from checked decimals to the run's number
/// type: `Val` becomes `N`; everything else is kept as it is.
pub trait Convert {
    type In<N: Real>;
    fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<Self::In<N>, SceneError>;
}

/// The conversion's context: the file, for messages, and the table of every value
/// converted and every constant derived.
pub struct Conv<'a> {
    pub file: &'a str,
    pub table: RefCell<Vec<Constant>>,
}

impl<'a> Conv<'a> {
    pub fn new(file: &'a str) -> Conv<'a> {
        Conv {
            file,
            table: RefCell::new(Vec::new()),
        }
    }

    /// A derived constant: `exact` (computed from the scene's decimals without rounding)
    /// rounded once to `N`. Refused at the first of `from` if the format cannot hold it, or
    /// if it is not zero but rounds to 0.
    pub fn derive<N: Real>(
        &self,
        name: &str,
        formula: &'static str,
        from: &[&Val],
        exact: Q,
    ) -> Result<N, SceneError> {
        let at = from.first().copied();
        let err = |msg: String| SceneError {
            file: self.file.to_string(),
            line: at.map_or(1, |v| v.loc.line),
            col: at.map_or(1, |v| v.loc.col),
            key: at.map(|v| v.key.clone()).unwrap_or_default(),
            msg,
        };
        // Named in its section: `fuel[0].kappa` for `kappa` derived from `fuel[0].lambda`.
        let section = at.and_then(|v| v.key.rsplit_once('.')).map(|(s, _)| s);
        let name = match section {
            Some(s) => format!("{s}.{name}"),
            None => name.to_string(),
        };
        let what = format!("{name} = {formula} = {}", crate::num::exact::show(&exact));
        let n = N::from_rational(&exact)
            .ok_or_else(|| err(format!("{what} is outside the range of {}", N::NAME)))?;
        if n.is_zero() && !exact.is_zero() {
            return Err(err(rounds_to_zero::<N>(&what)));
        }
        self.table.borrow_mut().push(Constant {
            name,
            keys: from.iter().map(|v| v.key.clone()).collect(),
            formula,
            exact,
            value: n.to_rational(),
        });
        Ok(n)
    }
}

impl Convert for Val {
    type In<N: Real> = N;
    fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<N, SceneError> {
        let n: N = conv(cv.file, self)?;
        cv.table.borrow_mut().push(Constant {
            name: self.key.clone(),
            keys: Vec::new(),
            formula: "",
            exact: self.exact(),
            value: n.to_rational(),
        });
        Ok(n)
    }
}

/// A scene value in summary.json's resolved scene: its exact decimal (defaults included).
impl serde::Serialize for Val {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.d.serialize(s)
    }
}

impl Val {
    /// The value, exactly.
    pub fn exact(&self) -> Q {
        crate::num::exact::of_decimal(self.d)
    }
}

/// A scene value that only enters derived constants: kept exact in every stage (so no rule
/// reads it rounded).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Exact(pub Val);

impl Convert for Exact {
    type In<N: Real> = Exact;
    fn convert<N: Real>(&self, _: &Conv<'_>) -> Result<Exact, SceneError> {
        Ok(self.clone())
    }
}

impl<T: Convert> Convert for Option<T> {
    type In<N: Real> = Option<T::In<N>>;
    fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<Self::In<N>, SceneError> {
        self.as_ref().map(|v| v.convert(cv)).transpose()
    }
}

impl<T: Convert> Convert for Vec<T> {
    type In<N: Real> = Vec<T::In<N>>;
    fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<Self::In<N>, SceneError> {
        self.iter().map(|v| v.convert(cv)).collect()
    }
}

macro_rules! convert_tuple {
    ($($t:ident $i:tt),*) => {
        impl<$($t: Convert),*> Convert for ($($t,)*) {
            type In<N: Real> = ($($t::In<N>,)*);
            fn convert<N: Real>(&self, cv: &Conv<'_>) -> Result<Self::In<N>, SceneError> {
                Ok(($(self.$i.convert(cv)?,)*))
            }
        }
    };
}
convert_tuple!(A 0, B 1);
convert_tuple!(A 0, B 1, C 2);
convert_tuple!(A 0, B 1, C 2, D 3);

/// Values that are the same in every format (counts, flags, names).
macro_rules! convert_as_is {
    ($($t:ty),*) => {$(
        impl Convert for $t {
            type In<N: Real> = $t;
            fn convert<N: Real>(&self, _: &Conv<'_>) -> Result<$t, SceneError> {
                Ok(self.clone())
            }
        }
    )*};
}
convert_as_is!(u64, u32, i64, i8, bool, String, Loc);

/// Declares a section struct generic over its value type `V`, with its [`Convert`]
/// implementation (field by field: `V` to `N`, the rest as it is).
#[macro_export]
macro_rules! section {
    ($(#[$m:meta])* pub struct $name:ident<V> {
        $( $(#[$fm:meta])* pub $f:ident : $t:ty ),* $(,)?
    }) => {
        $(#[$m])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize)]
        pub struct $name<V> { $( $(#[$fm])* pub $f: $t ),* }

        impl $crate::input::Convert for $name<$crate::input::Val> {
            type In<N: $crate::num::Real> = $name<N>;
            fn convert<N: $crate::num::Real>(
                &self,
                cv: &$crate::input::Conv<'_>,
            ) -> Result<$name<N>, $crate::input::SceneError> {
                Ok($name { $( $f: $crate::input::Convert::convert::<N>(&self.$f, cv)? ),* })
            }
        }
    };
}

section! {
    /// An axis-aligned box.
    pub struct Rect<V> {
        pub x_min: V,
        pub y_min: V,
        pub x_max: V,
        pub y_max: V,
    }
}

impl<'a> Tab<'a> {
    /// A box of four required keys, with x_max > x_min and y_max > y_min.
    pub fn rect(&self) -> Result<Rect<Val>, SceneError> {
        let r = Rect {
            x_min: self.num("x_min", Check::Any)?,
            y_min: self.num("y_min", Check::Any)?,
            x_max: self.num("x_max", Check::Any)?,
            y_max: self.num("y_max", Check::Any)?,
        };
        self.doc().check_rect(&r)?;
        Ok(r)
    }

    /// Keyframes `[{time, a, b}, ...]` under `key`: times to whole steps of `dt`, strictly
    /// increasing; the two values named `a` and `b` checked with `check`.
    pub fn keyframes(
        &self,
        key: &str,
        (a, b): (&str, &str),
        dt: &Val,
        check: Check,
    ) -> Result<Vec<(u64, Val, Val)>, SceneError> {
        let mut out: Vec<(u64, Val, Val)> = Vec::new();
        for k in self.tables(key)? {
            let step = k.time_step(dt, out.last().map(|l| l.0))?;
            out.push((step, k.num(a, check)?, k.num(b, check)?));
        }
        Ok(out)
    }

    /// A keyframe's `time` as a whole step of `dt`, later than the step before (`prev`).
    pub fn time_step(&self, dt: &Val, prev: Option<u64>) -> Result<u64, SceneError> {
        let t = self.num("time", Check::NonNegative)?;
        let step = self.doc().steps_of(&t, dt, 0)?;
        if prev.is_some_and(|p| step <= p) {
            return Err(self.doc().err_loc(
                t.loc,
                &t.key,
                "keyframe times must increase (by at least one step)",
            ));
        }
        Ok(step)
    }
}
