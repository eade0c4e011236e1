//! Reading and checking a scene file. Every check names the file, the line, the column and
//! the key; nothing is written anywhere before a scene has passed all of them.

use super::error::{key_at, table_at, Loc, SceneError};
use super::raw;
use super::*;
use crate::num::{Decimal, Numeric};
use std::cmp::Ordering;

/// Counts above these are refused as absurd rather than attempted.
pub const MAX_STEPS: i64 = 100_000_000;
/// The most motion substeps a step may have.
pub const MAX_SUBSTEPS: i64 = 64;
pub const MAX_RATE_PER_STEP: i64 = 1_000_000;
const MAX_BINS: i64 = 1000;

pub fn load_file(path: &str) -> Result<Scene, SceneError> {
    let src = std::fs::read_to_string(path).map_err(|e| SceneError {
        file: path.to_string(),
        line: 0,
        col: 0,
        key: String::new(),
        msg: format!("cannot read scene file: {e}"),
    })?;
    load_str(path, &src)
}

pub fn load_str(file: &str, src: &str) -> Result<Scene, SceneError> {
    let cx = Cx { file, src };
    let raw: raw::Scene = toml::from_str(src).map_err(|e| cx.toml_error(&e))?;
    cx.scene(raw)
}

#[derive(Clone, Copy)]
enum Check {
    Any,
    Positive,
    NonNegative,
    /// Inclusive range.
    Range(Decimal, Decimal),
}

/// A scene name that can name an output folder: a non-empty word of letters, digits, '-'
/// and '_' (so never `.`, `..`, a path or a hidden name).
fn is_folder_word(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

struct Cx<'a> {
    file: &'a str,
    src: &'a str,
}

fn dec(s: &str) -> Decimal {
    Decimal::parse(s).expect("constant")
}

impl<'a> Cx<'a> {
    fn err_at(&self, offset: usize, key: &str, msg: impl Into<String>) -> SceneError {
        let loc = Loc::of_offset(self.src, offset);
        SceneError {
            file: self.file.to_string(),
            line: loc.line,
            col: loc.col,
            key: key.to_string(),
            msg: msg.into(),
        }
    }

    fn err_loc(&self, loc: Loc, key: &str, msg: impl Into<String>) -> SceneError {
        SceneError {
            file: self.file.to_string(),
            line: loc.line,
            col: loc.col,
            key: key.to_string(),
            msg: msg.into(),
        }
    }

    fn toml_error(&self, e: &toml::de::Error) -> SceneError {
        let offset = e.span().map(|s| s.start).unwrap_or(0);
        let msg = e.message().to_string();
        // Unknown and missing fields name the key in backticks; the table comes from the file.
        let named = msg
            .split('`')
            .nth(1)
            .filter(|_| msg.starts_with("unknown field") || msg.starts_with("missing field"));
        let key = match named {
            Some(k) => {
                let table = table_at(self.src, offset);
                if table.is_empty() || msg.starts_with("missing field") && offset == 0 {
                    k.to_string()
                } else {
                    format!("{table}.{k}")
                }
            }
            None => key_at(self.src, offset),
        };
        let msg = if msg.starts_with("unknown field") {
            format!("unknown key ({msg})")
        } else {
            msg
        };
        self.err_at(offset, &key, msg)
    }

    fn val(&self, f: &raw::F, key: &str, check: Check) -> Result<Val, SceneError> {
        let span = f.span();
        let v = *f.get_ref();
        if !v.is_finite() {
            return Err(self.err_at(span.start, key, "must be a finite number"));
        }
        let text = &self.src[span.clone()];
        let d = Decimal::parse(text)
            .or_else(|| Decimal::from_exact_int(v))
            .ok_or_else(|| {
                self.err_at(
                    span.start,
                    key,
                    format!("`{text}` is not a decimal number kaen can read exactly"),
                )
            })?;
        let ok = match check {
            Check::Any => true,
            Check::Positive => d.cmp_exact(Decimal::ZERO) == Ordering::Greater,
            Check::NonNegative => !d.is_negative(),
            Check::Range(lo, hi) => {
                d.cmp_exact(lo) != Ordering::Less && d.cmp_exact(hi) != Ordering::Greater
            }
        };
        if !ok {
            let want = match check {
                Check::Any => unreachable!(),
                Check::Positive => "must be greater than zero".to_string(),
                Check::NonNegative => "must not be negative".to_string(),
                Check::Range(lo, hi) => format!("must lie in [{lo}, {hi}]"),
            };
            return Err(self.err_at(span.start, key, format!("{text}: {want}")));
        }
        Ok(Val {
            d,
            key: key.to_string(),
            loc: Loc::of_offset(self.src, span.start),
        })
    }

    fn opt(
        &self,
        f: &Option<raw::F>,
        key: &str,
        default: &str,
        check: Check,
    ) -> Result<Val, SceneError> {
        match f {
            Some(f) => self.val(f, key, check),
            None => Ok(Val::default_of(key, dec(default))),
        }
    }

    fn need<'b>(
        &self,
        f: &'b Option<raw::F>,
        at: usize,
        key: &str,
    ) -> Result<&'b raw::F, SceneError> {
        f.as_ref()
            .ok_or_else(|| self.err_at(at, key, "missing key"))
    }

    fn int(&self, i: &raw::I, key: &str, lo: i64, hi: i64) -> Result<i64, SceneError> {
        let v = *i.get_ref();
        if v < lo || v > hi {
            return Err(self.err_at(i.span().start, key, format!("{v} must lie in [{lo}, {hi}]")));
        }
        Ok(v)
    }

    /// A duration in whole steps: round(t / dt), at least `min`.
    fn steps_of(&self, t: &Val, dt: &Val, min: u64) -> Result<u64, SceneError> {
        let n = t.d.div_round(dt.d).unwrap_or(0);
        if n < min as i128 || n > MAX_STEPS as i128 {
            return Err(self.err_loc(
                t.loc,
                &t.key,
                format!(
                    "{} is {} steps of dt = {}: must be at least {min} step(s)",
                    t.d, n, dt.d
                ),
            ));
        }
        Ok(n as u64)
    }

    fn rect(&self, r: &raw::Rect, key: &str) -> Result<Rect, SceneError> {
        let rect = Rect {
            x_min: self.val(&r.x_min, &format!("{key}.x_min"), Check::Any)?,
            y_min: self.val(&r.y_min, &format!("{key}.y_min"), Check::Any)?,
            x_max: self.val(&r.x_max, &format!("{key}.x_max"), Check::Any)?,
            y_max: self.val(&r.y_max, &format!("{key}.y_max"), Check::Any)?,
        };
        self.check_rect(&rect)?;
        Ok(rect)
    }

    fn check_rect(&self, r: &Rect) -> Result<(), SceneError> {
        if r.x_max.d.cmp_exact(r.x_min.d) != Ordering::Greater {
            return Err(self.err_loc(r.x_max.loc, &r.x_max.key, "must be greater than x_min"));
        }
        if r.y_max.d.cmp_exact(r.y_min.d) != Ordering::Greater {
            return Err(self.err_loc(r.y_max.loc, &r.y_max.key, "must be greater than y_min"));
        }
        Ok(())
    }

    fn less_eq(&self, lo: &Val, hi: &Val) -> Result<(), SceneError> {
        if lo.d.cmp_exact(hi.d) == Ordering::Greater {
            return Err(self.err_loc(
                hi.loc,
                &hi.key,
                format!("must not be less than `{}` ({})", lo.key, lo.d),
            ));
        }
        Ok(())
    }

    fn keys(
        &self,
        keys: &[(&raw::F, &raw::F, &raw::F)],
        key: &str,
        dt: &Val,
        check: Check,
    ) -> Result<Vec<(u64, Val, Val)>, SceneError> {
        let mut out: Vec<(u64, Val, Val)> = Vec::new();
        for (i, (t, a, b)) in keys.iter().enumerate() {
            let k = format!("{key}[{i}]");
            let t = self.val(t, &format!("{k}.time"), Check::NonNegative)?;
            let step = self.steps_of(&t, dt, 0)?;
            if let Some(prev) = out.last() {
                if step <= prev.0 {
                    return Err(self.err_loc(
                        t.loc,
                        &t.key,
                        "keyframe times must increase (by at least one step)",
                    ));
                }
            }
            let (an, bn) = if key.ends_with("path") {
                ("x", "y")
            } else {
                ("vx", "vy")
            };
            out.push((
                step,
                self.val(a, &format!("{k}.{an}"), check)?,
                self.val(b, &format!("{k}.{bn}"), check)?,
            ));
        }
        Ok(out)
    }

    fn trace(
        &self,
        v: &Option<toml::Spanned<toml::Value>>,
        key: &str,
    ) -> Result<Trace, SceneError> {
        let Some(v) = v else { return Ok(Trace::None) };
        let at = v.span().start;
        match v.get_ref() {
            toml::Value::String(s) if s == "all" => Ok(Trace::All),
            toml::Value::Array(a) => {
                let mut ids = Vec::with_capacity(a.len());
                for x in a {
                    match x {
                        toml::Value::Integer(i) if *i >= 0 => ids.push(*i as u64),
                        _ => {
                            return Err(self.err_at(
                                at,
                                key,
                                "must be \"all\" or a list of non-negative ids",
                            ))
                        }
                    }
                }
                ids.sort_unstable();
                ids.dedup();
                Ok(Trace::Ids(ids))
            }
            _ => Err(self.err_at(at, key, "must be \"all\" or a list of non-negative ids")),
        }
    }

    fn scene(&self, r: raw::Scene) -> Result<Scene, SceneError> {
        let name = match &r.name {
            Some(n) => {
                let s = n.get_ref().trim().to_string();
                if !is_folder_word(&s) {
                    return Err(self.err_at(
                        n.span().start,
                        "name",
                        "must be a non-empty word of letters, digits, '-' and '_' (it names the output folder)",
                    ));
                }
                s
            }
            // Without a `name`, the file's stem names the output folder: checked the same way,
            // so that `..toml` cannot name `runs/.` (every earlier run) or `runs/..`.
            None => {
                let stem = std::path::Path::new(self.file)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                if !is_folder_word(&stem) {
                    return Err(self.err_at(
                        0,
                        "name",
                        format!("the scene has no `name`, and its file stem `{stem}` is not a word of letters, digits, '-' and '_' (it would name the output folder): add a `name`"),
                    ));
                }
                stem
            }
        };
        let seed = match &r.seed {
            Some(s) => self.int(s, "seed", 0, i64::MAX)? as u64,
            None => 0,
        };
        let numeric = match &r.numeric {
            Some(n) => Numeric::parse(n.get_ref()).ok_or_else(|| {
                self.err_at(
                    n.span().start,
                    "numeric",
                    format!(
                        "unknown number format `{}` (one of I16F16, I32F32, I24F8, I48F16, f64)",
                        n.get_ref()
                    ),
                )
            })?,
            None => Numeric::I16F16,
        };
        let steps = self.int(&r.steps, "steps", 1, MAX_STEPS)? as u64;
        // The range of dt that a format represents meaningfully is checked with the format,
        // in `params`; here only its sign and an absolute upper bound.
        let dt = self.val(&r.dt, "dt", Check::Range(dec("0.000000001"), dec("1")))?;
        if dt.d.is_zero() {
            return Err(self.err_loc(dt.loc, "dt", "must be greater than zero"));
        }
        let substeps = match &r.substeps {
            Some(k) => self.int(k, "substeps", 1, MAX_SUBSTEPS)? as u32,
            None => 1,
        };
        let width = self.val(&r.domain.width, "domain.width", Check::Positive)?;
        let height = self.val(&r.domain.height, "domain.height", Check::Positive)?;

        let wind = match &r.wind {
            Some(w) => {
                let keys: Vec<_> = w.keys.iter().map(|k| (&k.time, &k.vx, &k.vy)).collect();
                Some(Wind {
                    vx: self.opt(&w.vx, "wind.vx", "0", Check::Any)?,
                    vy: self.opt(&w.vy, "wind.vy", "0", Check::Any)?,
                    keys: self.keys(&keys, "wind.keys", &dt, Check::Any)?,
                })
            }
            None => None,
        };

        let mut random_vortices = None;
        let mut scripted_vortices = Vec::new();
        let mut vortex_buoyancy = true;
        if let Some(v) = &r.vortices {
            if let Some(b) = &v.self_buoyancy {
                vortex_buoyancy = *b.get_ref();
            }
            if let Some(rv) = &v.random {
                let k = |s: &str| format!("vortices.random.{s}");
                let rv2 = RandomVortices {
                    rate: self.val(&rv.rate, &k("rate"), Check::Range(dec("0"), dec("1000000")))?,
                    radius_min: self.val(&rv.radius_min, &k("radius_min"), Check::Positive)?,
                    radius_max: self.val(&rv.radius_max, &k("radius_max"), Check::Positive)?,
                    size_exponent: self.opt(
                        &rv.size_exponent,
                        &k("size_exponent"),
                        "-2",
                        Check::Range(dec("-8"), dec("8")),
                    )?,
                    v_max_min: self.val(&rv.v_max_min, &k("v_max_min"), Check::Positive)?,
                    v_max_max: self.val(&rv.v_max_max, &k("v_max_max"), Check::Positive)?,
                    growth_steps: {
                        let t = self.val(&rv.growth_time, &k("growth_time"), Check::Positive)?;
                        self.steps_of(&t, &dt, 1)?
                    },
                    decay_speed: self.val(&rv.decay_speed, &k("decay_speed"), Check::Positive)?,
                    death_speed: self.val(&rv.death_speed, &k("death_speed"), Check::Positive)?,
                    region: match &rv.region {
                        Some(rg) => self.rect(rg, &k("region"))?,
                        None => Rect {
                            x_min: Val::default_of(&k("region.x_min"), Decimal::ZERO),
                            y_min: Val::default_of(&k("region.y_min"), Decimal::ZERO),
                            x_max: width.clone(),
                            y_max: height.clone(),
                        },
                    },
                };
                self.less_eq(&rv2.radius_min, &rv2.radius_max)?;
                self.less_eq(&rv2.v_max_min, &rv2.v_max_max)?;
                random_vortices = Some(rv2);
            }
            for (i, sv) in v.scripted.iter().enumerate() {
                let k = |s: &str| format!("vortices.scripted[{i}].{s}");
                let at = sv.x.span().start;
                let sign = match &sv.sign {
                    Some(s) => match *s.get_ref() {
                        1 => 1,
                        -1 => -1,
                        _ => {
                            return Err(self.err_at(s.span().start, &k("sign"), "must be 1 or -1"))
                        }
                    },
                    None => 1,
                };
                let mode = match (&sv.v_r, &sv.v_max) {
                    (Some(vr), None) => VortexMode::Fixed {
                        v_r: self.val(vr, &k("v_r"), Check::NonNegative)?,
                    },
                    (None, Some(vm)) => VortexMode::Life {
                        v_max: self.val(vm, &k("v_max"), Check::Positive)?,
                        growth_steps: {
                            let t = self.val(
                                self.need(&sv.growth_time, at, &k("growth_time"))?,
                                &k("growth_time"),
                                Check::Positive,
                            )?;
                            self.steps_of(&t, &dt, 1)?
                        },
                        decay_speed: self.val(
                            self.need(&sv.decay_speed, at, &k("decay_speed"))?,
                            &k("decay_speed"),
                            Check::Positive,
                        )?,
                        death_speed: self.val(
                            self.need(&sv.death_speed, at, &k("death_speed"))?,
                            &k("death_speed"),
                            Check::Positive,
                        )?,
                    },
                    _ => return Err(self.err_at(
                        at,
                        &format!("vortices.scripted[{i}]"),
                        "give exactly one of `v_r` (fixed for ever) or `v_max` (with a life cycle)",
                    )),
                };
                let start_step = match &sv.start_time {
                    Some(t) => {
                        let t = self.val(t, &k("start_time"), Check::NonNegative)?;
                        self.steps_of(&t, &dt, 0)?
                    }
                    None => 0,
                };
                scripted_vortices.push(ScriptedVortex {
                    x: self.val(&sv.x, &k("x"), Check::Any)?,
                    y: self.val(&sv.y, &k("y"), Check::Any)?,
                    radius: self.val(&sv.radius, &k("radius"), Check::Positive)?,
                    sign,
                    mode,
                    start_step,
                });
            }
        }

        let particles = match &r.particles {
            Some(p) => {
                let k = |s: &str| format!("particles.{s}");
                let d = self.opt(&p.d, &k("D"), "0", Check::NonNegative)?;
                let consts = ParticleConsts {
                    alpha: self.val(&p.alpha, &k("alpha"), Check::Range(dec("0"), dec("16")))?,
                    beta: self.opt(
                        &p.beta,
                        &k("beta"),
                        "0",
                        Check::Range(dec("-16"), dec("16")),
                    )?,
                    d1: match &p.d1 {
                        Some(f) => self.val(f, &k("D1"), Check::NonNegative)?,
                        None => Val {
                            key: k("D1"),
                            ..d.clone()
                        },
                    },
                    d,
                    h: self.opt(&p.h, &k("H"), "0", Check::Any)?,
                    s: self.opt(&p.s, &k("S"), "0", Check::Any)?,
                    flame_death_temp: match &p.flame_death_temp {
                        Some(f) => Some(self.val(f, &k("flame_death_temp"), Check::NonNegative)?),
                        None => None,
                    },
                    smoke_temp: match &p.smoke_temp {
                        Some(f) => Some(self.val(f, &k("smoke_temp"), Check::NonNegative)?),
                        None => None,
                    },
                    flame_lifetime_steps: match &p.flame_lifetime {
                        Some(f) => {
                            let t = self.val(f, &k("flame_lifetime"), Check::Positive)?;
                            Some(self.steps_of(&t, &dt, 1)?)
                        }
                        None => None,
                    },
                };
                if !consts.beta.is_zero() && consts.d.is_zero() {
                    return Err(self.err_loc(
                        consts.beta.loc,
                        &k("D"),
                        "beta is not zero, so D (the range of eq. (9)) must be greater than zero",
                    ));
                }
                if !consts.s.is_zero() && consts.d1.is_zero() {
                    return Err(self.err_loc(
                        consts.s.loc,
                        &k("D1"),
                        "S is not zero, so D1 (the range of eq. (12)) must be greater than zero",
                    ));
                }
                consts
            }
            None => ParticleConsts {
                alpha: Val::default_of("particles.alpha", Decimal::int(1)),
                beta: Val::default_of("particles.beta", Decimal::ZERO),
                d: Val::default_of("particles.D", Decimal::ZERO),
                h: Val::default_of("particles.H", Decimal::ZERO),
                s: Val::default_of("particles.S", Decimal::ZERO),
                d1: Val::default_of("particles.D1", Decimal::ZERO),
                flame_death_temp: None,
                flame_lifetime_steps: None,
                smoke_temp: None,
            },
        };

        let mut sources = Vec::new();
        for (i, s) in r.sources.iter().enumerate() {
            let k = |x: &str| format!("source[{i}].{x}");
            let at = s.shape.span().start;
            let kind = match s
                .kind
                .as_ref()
                .map(|k| (k.get_ref().as_str(), k.span().start))
            {
                None | Some(("flame", _)) => Kind::Flame,
                Some(("smoke", _)) => Kind::Smoke,
                Some((other, at)) => {
                    return Err(self.err_at(
                        at,
                        &k("kind"),
                        format!("unknown particle kind `{other}` (flame or smoke)"),
                    ))
                }
            };
            let shape = match s.shape.get_ref().as_str() {
                "point" => SourceShape::Point {
                    x: self.val(self.need(&s.x, at, &k("x"))?, &k("x"), Check::Any)?,
                    y: self.val(self.need(&s.y, at, &k("y"))?, &k("y"), Check::Any)?,
                    jitter: self.opt(&s.jitter, &k("jitter"), "0", Check::NonNegative)?,
                },
                "box" => {
                    let g = |f: &Option<raw::F>, n: &str| -> Result<Val, SceneError> {
                        self.val(self.need(f, at, &k(n))?, &k(n), Check::Any)
                    };
                    let rect = Rect {
                        x_min: g(&s.x_min, "x_min")?,
                        y_min: g(&s.y_min, "y_min")?,
                        x_max: g(&s.x_max, "x_max")?,
                        y_max: g(&s.y_max, "y_max")?,
                    };
                    self.check_rect(&rect)?;
                    SourceShape::Box(rect)
                }
                other => {
                    return Err(self.err_at(
                        at,
                        &k("shape"),
                        format!("unknown source shape `{other}` (point or box)"),
                    ))
                }
            };
            let keys: Vec<_> = s.path.iter().map(|p| (&p.time, &p.x, &p.y)).collect();
            let name = match &s.name {
                Some(n) => n.get_ref().clone(),
                None => format!("source{i}"),
            };
            if sources.iter().any(|o: &Source| o.name == name) {
                return Err(self.err_at(
                    at,
                    &k("name"),
                    format!("two sources are named `{name}`: each needs its own random stream"),
                ));
            }
            sources.push(Source {
                name,
                kind,
                rate: self.int(&s.rate, &k("rate"), 0, MAX_RATE_PER_STEP)? as u32,
                t0: self.val(&s.t0, &k("T0"), Check::NonNegative)?,
                shape,
                path: self.keys(&keys, &k("path"), &dt, Check::Any)?,
            });
        }

        let mut obstacles = Vec::new();
        let mut obstacle_paths = Vec::new();
        for (i, o) in r.obstacles.iter().enumerate() {
            let keys: Vec<_> = o.path.iter().map(|p| (&p.time, &p.x, &p.y)).collect();
            obstacle_paths.push(self.keys(
                &keys,
                &format!("obstacle[{i}].path"),
                &dt,
                Check::Any,
            )?);
            let k = |x: &str| format!("obstacle[{i}].{x}");
            let at = o.shape.span().start;
            let g = |f: &Option<raw::F>, n: &str, c: Check| -> Result<Val, SceneError> {
                self.val(self.need(f, at, &k(n))?, &k(n), c)
            };
            obstacles.push(match o.shape.get_ref().as_str() {
                "box" => {
                    let rect = Rect {
                        x_min: g(&o.x_min, "x_min", Check::Any)?,
                        y_min: g(&o.y_min, "y_min", Check::Any)?,
                        x_max: g(&o.x_max, "x_max", Check::Any)?,
                        y_max: g(&o.y_max, "y_max", Check::Any)?,
                    };
                    self.check_rect(&rect)?;
                    Obstacle::Box(rect)
                }
                "circle" => Obstacle::Circle {
                    x: g(&o.x, "x", Check::Any)?,
                    y: g(&o.y, "y", Check::Any)?,
                    radius: g(&o.radius, "radius", Check::Positive)?,
                },
                other => {
                    return Err(self.err_at(
                        at,
                        &k("shape"),
                        format!("unknown obstacle shape `{other}` (box or circle)"),
                    ))
                }
            });
        }

        let approx = match &r.approximations {
            None => Approximations::default(),
            Some(a) => {
                let opt = |v: &Option<raw::I>, key: &str, lo: i64, hi: i64| match v {
                    Some(i) => self
                        .int(i, &format!("approximations.{key}"), lo, hi)
                        .map(Some),
                    None => Ok(None),
                };
                Approximations {
                    tail_cutoff: opt(&a.tail_cutoff, "tail_cutoff", 1, 1000)?,
                    kernel_table_bits: opt(
                        &a.kernel_table_bits,
                        "kernel_table_bits",
                        1,
                        crate::particle::kernel_table::MAX_BITS as i64,
                    )?
                    .map(|b| b as u32),
                    field_grid: opt(&a.field_grid, "field_grid", 1, 1000)?,
                }
            }
        };
        let output = match &r.output {
            Some(o) => OutputOpts {
                radius_bins: match &o.radius_bins {
                    Some(b) => self.int(b, "output.radius_bins", 1, MAX_BINS)? as u32,
                    None => 12,
                },
                radius_edges: match &o.radius_edges {
                    Some(edges) => {
                        let mut out: Vec<Val> = Vec::new();
                        for (i, e) in edges.iter().enumerate() {
                            let v =
                                self.val(e, &format!("output.radius_edges[{i}]"), Check::Positive)?;
                            if let Some(p) = out.last() {
                                if v.d.cmp_exact(p.d) != Ordering::Greater {
                                    return Err(self.err_loc(v.loc, &v.key, "edges must increase"));
                                }
                            }
                            out.push(v);
                        }
                        if out.len() < 2 {
                            return Err(self.err_at(
                                0,
                                "output.radius_edges",
                                "needs at least two edges",
                            ));
                        }
                        Some(out)
                    }
                    None => None,
                },
                trace_particles: self.trace(&o.trace_particles, "output.trace_particles")?,
                trace_vortices: self.trace(&o.trace_vortices, "output.trace_vortices")?,
                temp_bins: match &o.temp_bins {
                    Some(b) => self.int(b, "output.temp_bins", 1, MAX_BINS)? as u32,
                    None => 40,
                },
                fuel_every: match &o.fuel_every {
                    Some(b) => self.int(b, "output.fuel_every", 1, MAX_STEPS)? as u32,
                    None => 10,
                },
            },
            None => OutputOpts {
                radius_bins: 12,
                radius_edges: None,
                trace_particles: Trace::None,
                trace_vortices: Trace::None,
                temp_bins: 40,
                fuel_every: 10,
            },
        };
        let mut fuels: Vec<FuelRegion> = Vec::new();
        for (i, f) in r.fuels.iter().enumerate() {
            let region = self.fuel_region(f, i, &dt)?;
            if fuels.iter().any(|o| o.name == region.name) {
                return Err(self.err_loc(
                    region.loc,
                    &format!("fuel[{i}].name"),
                    format!("two fuel regions are named `{}`", region.name),
                ));
            }
            fuels.push(region);
        }

        let render = match &r.render {
            Some(rd) => Some(self.render(rd, &width, &height)?),
            None => None,
        };
        if let (Some(k), true) = (&r.substeps, substeps > 1) {
            // Moving bodies and fuel cells are placed and heated once per step; on a finer
            // motion clock they would need positions between steps (not built).
            if !fuels.is_empty() || obstacle_paths.iter().any(|p| !p.is_empty()) {
                return Err(self.err_at(
                    k.span().start,
                    "substeps",
                    "substeps > 1 is not supported with fuel regions or moving obstacles",
                ));
            }
        }
        Ok(Scene {
            file: self.file.to_string(),
            name,
            seed,
            numeric,
            steps,
            dt,
            substeps,
            width,
            height,
            wind,
            random_vortices,
            scripted_vortices,
            vortex_buoyancy,
            particles,
            sources,
            obstacles,
            obstacle_paths,
            fuels,
            output,
            approx,
            render,
        })
    }

    fn render(
        &self,
        r: &raw::Render,
        width: &Val,
        height: &Val,
    ) -> Result<crate::render::RenderOpts, SceneError> {
        use crate::render::{ramp, RenderOpts, SUB};
        let k = |s: &str| format!("render.{s}");
        let px = match &r.width {
            Some(w) => self.int(w, &k("width"), 16, 4096)?,
            None => 640,
        };
        let ph = Decimal {
            mant: height.d.mant * px as i128 * 10i128.pow(width.d.scale),
            scale: height.d.scale,
        }
        .div_round(Decimal {
            mant: width.d.mant,
            scale: 0,
        })
        .unwrap_or(0)
        .clamp(16, 4096) as u32;
        let q8 = |v: &Val| -> i64 { v.d.to_scaled(8).unwrap_or(0) as i64 };
        let ramp_of = |s: &Option<raw::S>,
                       key: &str,
                       default: ramp::Ramp|
         -> Result<ramp::Ramp, SceneError> {
            match s {
                None => Ok(default),
                Some(n) => ramp::by_name(n.get_ref()).ok_or_else(|| {
                    self.err_at(
                        n.span().start,
                        key,
                        format!(
                            "unknown colour ramp `{}` (flame, cigarette, chimney)",
                            n.get_ref()
                        ),
                    )
                }),
            }
        };
        let w = self.opt(&r.w, &k("w"), "2", Check::Range(dec("0.25"), dec("64")))?;
        let l_ref = self.opt(
            &r.l_ref,
            &k("l_ref"),
            "4",
            Check::Range(dec("0.01"), dec("4096")),
        )?;
        let kk = self.opt(&r.k, &k("k"), "1", Check::Range(dec("0"), dec("1000")))?;
        let t_ref = self.opt(&r.t_ref, &k("t_ref"), "1", Check::Positive)?;
        Ok(RenderOpts {
            every: self.int(&r.every, &k("every"), 1, MAX_STEPS)? as u64,
            width: px as u32,
            height: ph,
            exposure: match &r.exposure {
                Some(e) => self.int(e, &k("exposure"), 1, 64)? as u32,
                None => 3,
            },
            w: q8(&w).max(SUB / 4),
            t_ref: t_ref.d,
            smoke_t_ref: match &r.smoke_t_ref {
                Some(f) => self.val(f, &k("smoke_t_ref"), Check::Positive)?.d,
                None => t_ref.d,
            },
            l_ref: q8(&l_ref).max(1),
            k_q16: kk.d.to_scaled(16).unwrap_or(0) as i64,
            flame_ramp: ramp_of(&r.flame_ramp, &k("flame_ramp"), ramp::FLAME)?,
            smoke_ramp: ramp_of(&r.smoke_ramp, &k("smoke_ramp"), ramp::CHIMNEY)?,
            vortices: r.vortices.as_ref().is_some_and(|b| *b.get_ref()),
            gif: r.gif.as_ref().is_none_or(|b| *b.get_ref()),
            profile: r.profile.as_ref().is_some_and(|b| *b.get_ref()),
            arrows: r.arrows.as_ref().is_some_and(|b| *b.get_ref()),
        })
    }

    fn fuel_region(&self, f: &raw::Fuel, i: usize, dt: &Val) -> Result<FuelRegion, SceneError> {
        let key = format!("fuel[{i}]");
        let k = |s: &str| format!("{key}.{s}");
        let at = f.cell.span().start;
        let cell = self.val(&f.cell, &k("cell"), Check::Positive)?;
        let name = match &f.name {
            Some(n) => n.get_ref().clone(),
            None => format!("fuel{i}"),
        };
        // The shape: a box, rows of characters, or an image; as grid cells.
        let given = [f.x_min.is_some(), f.mask.is_some(), f.image.is_some()];
        if given.iter().filter(|g| **g).count() != 1 {
            return Err(self.err_at(at, &key, "give exactly one shape: a box (x_min, y_min, x_max, y_max), `mask` rows, or an `image`"));
        }
        let (origin, nx, ny, cells) = if f.x_min.is_some() {
            let g = |o: &Option<raw::F>, n: &str| -> Result<Val, SceneError> {
                self.val(self.need(o, at, &k(n))?, &k(n), Check::Any)
            };
            let rect = Rect {
                x_min: g(&f.x_min, "x_min")?,
                y_min: g(&f.y_min, "y_min")?,
                x_max: g(&f.x_max, "x_max")?,
                y_max: g(&f.y_max, "y_max")?,
            };
            self.check_rect(&rect)?;
            let span = |lo: &Val, hi: &Val| -> Result<u32, SceneError> {
                let w = hi.d.minus(lo.d);
                let n = w.div_round(cell.d).unwrap_or(0);
                if !(1..=4096).contains(&n) {
                    return Err(self.err_loc(
                        hi.loc,
                        &hi.key,
                        format!(
                            "the box is {n} cells of {} across: must be 1 to 4096",
                            cell.d
                        ),
                    ));
                }
                Ok(n as u32)
            };
            let nx = span(&rect.x_min, &rect.x_max)?;
            let ny = span(&rect.y_min, &rect.y_max)?;
            let cells = (0..ny).flat_map(|y| (0..nx).map(move |x| (x, y))).collect();
            ((rect.x_min, rect.y_min), nx, ny, cells)
        } else {
            let rows: Vec<String> = if let Some(m) = &f.mask {
                m.iter().map(|r| r.get_ref().clone()).collect()
            } else {
                let img = f.image.as_ref().expect("checked");
                self.image_rows(img, &k("image"))?
            };
            let ny = rows.len() as u32;
            let nx = rows.iter().map(|r| r.chars().count()).max().unwrap_or(0) as u32;
            if ny == 0 || nx == 0 || nx > 4096 || ny > 4096 {
                return Err(self.err_at(
                    at,
                    &k("mask"),
                    "the shape must have 1 to 4096 rows and columns",
                ));
            }
            let mut cells = Vec::new();
            // The first row is the top one.
            for (r, row) in rows.iter().enumerate().rev() {
                let y = ny - 1 - r as u32;
                for (x, ch) in row.chars().enumerate() {
                    match ch {
                        '#' => cells.push((x as u32, y)),
                        '.' | ' ' => {}
                        other => {
                            return Err(self.err_at(
                                at,
                                &k("mask"),
                                format!(
                                "unknown mask character `{other}` (`#` fuel, `.` or space empty)"
                            ),
                            ))
                        }
                    }
                }
            }
            let x = self.val(self.need(&f.x, at, &k("x"))?, &k("x"), Check::Any)?;
            let y = self.val(self.need(&f.y, at, &k("y"))?, &k("y"), Check::Any)?;
            cells.sort_by_key(|&(x, y)| (y, x));
            ((x, y), nx, ny, cells)
        };
        let hot = match &f.hot {
            Some(h) => {
                let rect = Rect {
                    x_min: self.val(&h.x_min, &k("hot.x_min"), Check::Any)?,
                    y_min: self.val(&h.y_min, &k("hot.y_min"), Check::Any)?,
                    x_max: self.val(&h.x_max, &k("hot.x_max"), Check::Any)?,
                    y_max: self.val(&h.y_max, &k("hot.y_max"), Check::Any)?,
                };
                self.check_rect(&rect)?;
                Some((rect, self.val(&h.temp, &k("hot.temp"), Check::NonNegative)?))
            }
            None => None,
        };
        let mut path: Vec<(u64, Val, Val, Val)> = Vec::new();
        for (j, p) in f.path.iter().enumerate() {
            let pk = format!("{key}.path[{j}]");
            let t = self.val(&p.time, &format!("{pk}.time"), Check::NonNegative)?;
            let step = self.steps_of(&t, dt, 0)?;
            if path.last().is_some_and(|l| step <= l.0) {
                return Err(self.err_loc(
                    t.loc,
                    &t.key,
                    "keyframe times must increase (by at least one step)",
                ));
            }
            path.push((
                step,
                self.val(&p.x, &format!("{pk}.x"), Check::Any)?,
                self.val(&p.y, &format!("{pk}.y"), Check::Any)?,
                self.opt(
                    &p.angle,
                    &format!("{pk}.angle"),
                    "0",
                    Check::Range(dec("-36000"), dec("36000")),
                )?,
            ));
        }
        Ok(FuelRegion {
            name,
            key: key.clone(),
            loc: Loc::of_offset(self.src, at),
            fuel: self.int(&f.fuel, &k("fuel"), 0, 1_000_000_000)? as u32,
            temp: self.opt(&f.temp, &k("temp"), "0", Check::NonNegative)?,
            ignition: self.val(&f.ignition, &k("ignition"), Check::Positive)?,
            c_s: self.val(&f.c_s, &k("C_s"), Check::NonNegative)?,
            h: self.val(&f.h, &k("h"), Check::NonNegative)?,
            lambda: self.val(&f.lambda, &k("lambda"), Check::NonNegative)?,
            c_v: self.val(&f.c_v, &k("c_v"), Check::Positive)?,
            emit: match &f.emit {
                Some(e) => self.int(e, &k("emit"), 0, 10_000)? as u32,
                None => 1,
            },
            t0: self.opt(&f.t0, &k("T0"), "1", Check::NonNegative)?,
            solid_when_extinguished: f
                .solid_when_extinguished
                .as_ref()
                .is_some_and(|b| *b.get_ref()),
            cell,
            origin,
            nx,
            ny,
            cells,
            hot,
            path,
        })
    }

    /// Rows of a fuel mask from a PNG (dark pixels, luma below one half, are fuel), looked
    /// up beside the scene file first, then from the working directory.
    fn image_rows(&self, img: &raw::S, key: &str) -> Result<Vec<String>, SceneError> {
        let at = img.span().start;
        let rel = std::path::Path::new(img.get_ref());
        let beside = std::path::Path::new(self.file)
            .parent()
            .map(|d| d.join(rel));
        let path = beside
            .filter(|p| p.exists())
            .unwrap_or_else(|| rel.to_path_buf());
        let fail = |m: String| self.err_at(at, key, m);
        let file =
            std::fs::File::open(&path).map_err(|e| fail(format!("{}: {e}", path.display())))?;
        let mut dec = png::Decoder::new(std::io::BufReader::new(file));
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = dec
            .read_info()
            .map_err(|e| fail(format!("{}: {e}", path.display())))?;
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| fail(format!("{}: {e}", path.display())))?;
        let (w, h) = (info.width as usize, info.height as usize);
        if w > 4096 || h > 4096 {
            return Err(fail(format!(
                "{}: {w}x{h} is larger than 4096 cells",
                path.display()
            )));
        }
        let ch = info.color_type.samples();
        Ok((0..h)
            .map(|y| {
                (0..w)
                    .map(|x| {
                        let p = &buf[(y * w + x) * ch..];
                        let luma = if ch >= 3 {
                            (p[0] as u32 * 3 + p[1] as u32 * 6 + p[2] as u32) / 10
                        } else {
                            p[0] as u32
                        };
                        let opaque =
                            ch == 2 && p[1] >= 128 || ch == 4 && p[3] >= 128 || ch == 1 || ch == 3;
                        if opaque && luma < 128 {
                            '#'
                        } else {
                            '.'
                        }
                    })
                    .collect()
            })
            .collect())
    }
}
