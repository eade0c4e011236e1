//! The scene file's tables, with every value's span: what the sections' loaders read.
//!
//! A [`Doc`] is the parsed file; a [`Tab`] is one table of it with the key path that leads
//! there (`particles`, `source[0]`, `fuel[1].path[2]`), so every message names the full key.
//! Each key a loader asks for is recorded: [`Doc::finish`] refuses any key of the file that no
//! loader read (a misspelt key, or one that does not apply, such as `radius` on a box), and
//! [`Doc::keys_read`] lists every key the loaders know, for the test that each is documented.

use super::error::{key_at, Loc, SceneError};
use super::{Check, Rect, Val};
use crate::num::Decimal;
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// A parsed scene file.
pub struct Doc<'a> {
    pub file: &'a str,
    pub src: &'a str,
    root: DeTable<'a>,
    /// The span starts of the keys some loader read.
    read: RefCell<BTreeSet<usize>>,
    /// Per table path, the keys loaders asked for (for the unknown-key message).
    asked: RefCell<BTreeMap<String, BTreeSet<String>>>,
    /// Every key path asked for, indices written `[]`.
    paths: RefCell<BTreeSet<String>>,
    /// A probe: required keys that are absent read as placeholders.
    probe: bool,
    /// The table of the first missing required key.
    missing_in: RefCell<Option<String>>,
}

/// One table of the file.
#[derive(Clone)]
pub struct Tab<'d> {
    doc: &'d Doc<'d>,
    table: &'d DeTable<'d>,
    /// The key path of this table ("" at the top).
    path: String,
    /// Where it starts (for a missing key).
    at: usize,
}

impl<'a> Doc<'a> {
    /// Parses the file; a TOML error is one line at its place.
    pub fn parse(file: &'a str, src: &'a str) -> Result<Doc<'a>, SceneError> {
        let root = DeTable::parse(src).map_err(|e| {
            let at = e.span().map(|s| s.start).unwrap_or(0);
            Self::error_at(file, src, at, &key_at(src, at), e.message().to_string())
        })?;
        Ok(Doc {
            file,
            src,
            root: root.into_inner(),
            read: RefCell::default(),
            asked: RefCell::default(),
            paths: RefCell::default(),
            probe: false,
            missing_in: RefCell::default(),
        })
    }

    /// The file's text followed by the lines of `--set` overrides ([`super::set::combine`]):
    /// the file's tables, with each override's value in place of its key (or added, with
    /// the tables it needs). A path that leads through something that is not a table, or to
    /// an entry an array does not have, is an error at the override's line.
    pub fn parse_with(
        file: &'a str,
        c: &'a super::set::Combined,
        sets: &[super::set::Set],
    ) -> Result<Doc<'a>, SceneError> {
        let mut doc = Self::parse(file, &c.text[..c.file_len])?;
        doc.src = &c.text;
        for (s, padded) in sets.iter().zip(&c.padded) {
            let at = padded.len() - padded.trim_start().len();
            let path = s.arg.split_once('=').map_or("", |p| p.0).trim().to_string();
            let parsed = DeTable::parse(padded).map_err(|e| {
                let off = e.span().map_or(at, |sp| sp.start);
                doc.err_at(off, &path, e.message().to_string())
            })?;
            let Some((k, v)) = parsed.into_inner().into_iter().next() else {
                return Err(doc.err_at(at, &path, "expected KEY=VALUE"));
            };
            let (parents, leaf) = s.parts.split_at(s.parts.len() - 1);
            let mut t = &mut doc.root;
            let mut walked = String::new();
            for (name, index) in parents {
                walked = join(&walked, name);
                let entries = walked.clone();
                if let Some(i) = index {
                    walked = format!("{walked}[{i}]");
                }
                let absent = !t.contains_key(name.as_str());
                if absent {
                    let span = k.span();
                    t.insert(
                        Spanned::new(span.clone(), name.clone().into()),
                        Spanned::new(span, DeValue::Table(DeTable::new())),
                    );
                }
                let here = &mut t.get_mut(name.as_str()).map(|v| v.get_mut());
                let next = match (here.take(), index) {
                    (Some(DeValue::Table(sub)), None) => Some(sub),
                    (Some(DeValue::Array(a)), Some(i)) => {
                        let n = a.len();
                        match a.get_mut(*i).map(|e| e.get_mut()) {
                            Some(DeValue::Table(sub)) => Some(sub),
                            _ => {
                                let msg = format!("`{entries}` has {n} entries (numbered from 0)");
                                return Err(Self::error_at(file, &c.text, at, &path, msg));
                            }
                        }
                    }
                    _ => None,
                };
                let Some(next) = next else {
                    let msg = if absent && index.is_some() {
                        format!("the scene has no `[[{entries}]]`: --set changes an entry, it cannot add one")
                    } else {
                        format!("`{walked}` is not a table here (or needs an index [N])")
                    };
                    return Err(Self::error_at(file, &c.text, at, &path, msg));
                };
                t = next;
            }
            t.remove(leaf[0].0.as_str());
            t.insert(k, v);
        }
        Ok(doc)
    }

    /// The same file read as a probe: a required key that is absent reads as a placeholder
    /// instead of failing, so that every loader asks for all the keys it knows. After a
    /// "missing key", a probe tells whether the table has a key no loader knows, which is
    /// then most likely the missing key misspelt.
    pub fn probe(mut self) -> Self {
        self.probe = true;
        self
    }

    /// The table whose required key was missing, if one was.
    pub fn missing_in(&self) -> Option<String> {
        self.missing_in.borrow().clone()
    }

    /// The first key of table `path` (in file order) that no loader read.
    pub fn unread_in(&self, path: &str) -> Option<SceneError> {
        let mut found: Vec<(usize, String, String)> = Vec::new();
        self.unread_all(&self.root, "", &mut found);
        let (at, key, table) = found
            .into_iter()
            .filter(|f| f.2 == path)
            .min_by_key(|f| f.0)?;
        Some(self.unknown(at, &key, &table))
    }

    fn unread_all(&self, t: &DeTable<'_>, path: &str, out: &mut Vec<(usize, String, String)>) {
        for (k, v) in t.iter() {
            let key = join(path, k.get_ref());
            if !self.read.borrow().contains(&k.span().start) {
                out.push((k.span().start, key, path.to_string()));
                continue;
            }
            match v.get_ref() {
                DeValue::Table(sub) => self.unread_all(sub, &key, out),
                DeValue::Array(a) => {
                    for (i, e) in a.iter().enumerate() {
                        if let DeValue::Table(sub) = e.get_ref() {
                            self.unread_all(sub, &format!("{key}[{i}]"), out);
                        }
                    }
                }
                _ => {}
            }
        }
    }

    /// The top-level table.
    pub fn root(&'a self) -> Tab<'a> {
        Tab {
            doc: self,
            table: &self.root,
            path: String::new(),
            at: 0,
        }
    }

    fn error_at(file: &str, src: &str, offset: usize, key: &str, msg: String) -> SceneError {
        let loc = Loc::of_offset(src, offset);
        SceneError {
            file: file.to_string(),
            line: loc.line,
            col: loc.col,
            key: key.to_string(),
            msg,
        }
    }

    pub fn err_at(&self, offset: usize, key: &str, msg: impl Into<String>) -> SceneError {
        Self::error_at(self.file, self.src, offset, key, msg.into())
    }

    pub fn err_loc(&self, loc: Loc, key: &str, msg: impl Into<String>) -> SceneError {
        SceneError {
            file: self.file.to_string(),
            line: loc.line,
            col: loc.col,
            key: key.to_string(),
            msg: msg.into(),
        }
    }

    /// x_max > x_min and y_max > y_min.
    pub fn check_rect(&self, r: &Rect<Val>) -> Result<(), SceneError> {
        use std::cmp::Ordering::Greater;
        if r.x_max.d.cmp_exact(r.x_min.d) != Greater {
            return Err(self.err_loc(r.x_max.loc, &r.x_max.key, "must be greater than x_min"));
        }
        if r.y_max.d.cmp_exact(r.y_min.d) != Greater {
            return Err(self.err_loc(r.y_max.loc, &r.y_max.key, "must be greater than y_min"));
        }
        Ok(())
    }

    /// `lo <= hi`, or an error at `hi`.
    pub fn less_eq(&self, lo: &Val, hi: &Val) -> Result<(), SceneError> {
        if lo.d.cmp_exact(hi.d) == std::cmp::Ordering::Greater {
            return Err(self.err_loc(
                hi.loc,
                &hi.key,
                format!("must not be less than `{}` ({})", lo.key, lo.d),
            ));
        }
        Ok(())
    }

    /// A duration in whole steps: round(t / dt), in [min, MAX_STEPS].
    pub fn steps_of(&self, t: &Val, dt: &Val, min: u64) -> Result<u64, SceneError> {
        let max = crate::scene::MAX_STEPS;
        let n = t.d.div_round(dt.d);
        let bound = match n {
            Some(n) if n < min as i128 => format!("at least {min} step(s)"),
            Some(n) if n <= max as i128 => return Ok(n as u64),
            _ => format!("at most {max} steps"),
        };
        let steps = n.map_or("too many".to_string(), |n| n.to_string());
        let msg = format!("{} is {steps} steps of dt = {}: must be {bound}", t.d, dt.d);
        Err(self.err_loc(t.loc, &t.key, msg))
    }

    /// Refuses the first key of the file (in file order) that no loader read.
    pub fn finish(&self) -> Result<(), SceneError> {
        let mut found: Vec<(usize, String, String)> = Vec::new();
        self.unread_all(&self.root, "", &mut found);
        match found.into_iter().min_by_key(|f| f.0) {
            Some((at, key, table)) => Err(self.unknown(at, &key, &table)),
            None => Ok(()),
        }
    }

    /// "unknown key", with the keys its table takes.
    fn unknown(&self, at: usize, key: &str, table: &str) -> SceneError {
        let asked = self.asked.borrow();
        let known: Vec<&str> = asked
            .get(table)
            .map(|s| s.iter().map(String::as_str).collect())
            .unwrap_or_default();
        let msg = if known.is_empty() {
            "unknown key".to_string()
        } else {
            let place = if table.is_empty() {
                "the top level".to_string()
            } else {
                format!("`{table}`")
            };
            format!("unknown key ({place} takes: {})", known.join(", "))
        };
        self.err_at(at, key, msg)
    }

    /// Every key path the loaders asked for (present in the file or not), with array
    /// indices written `[]`: `source[].rate`.
    pub fn keys_read(&self) -> Vec<String> {
        self.paths.borrow().iter().cloned().collect()
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// `a[3].b[0].c` as `a[].b[].c`.
fn generic(path: &str) -> String {
    let mut out = String::with_capacity(path.len());
    let mut in_index = false;
    for ch in path.chars() {
        match ch {
            '[' => {
                in_index = true;
                out.push('[');
            }
            ']' => {
                in_index = false;
                out.push(']');
            }
            _ if in_index => {}
            _ => out.push(ch),
        }
    }
    out
}

/// The Levenshtein distance between two short names.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + (ca != cb) as usize).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// What a TOML value is, for "invalid type" messages.
fn kind(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("string \"{s}\""),
        DeValue::Integer(i) => format!("integer `{i}`"),
        DeValue::Float(f) => format!("float `{f}`"),
        DeValue::Boolean(b) => format!("boolean `{b}`"),
        DeValue::Datetime(_) => "datetime".into(),
        DeValue::Array(_) => "array".into(),
        DeValue::Table(_) => "table".into(),
    }
}

impl<'d> Tab<'d> {
    /// Refuses a table that gives both `a` and `b`, which say the same thing two ways (at
    /// the second, in file order).
    pub fn exclusive(&self, a: &str, b: &str) -> Result<(), SceneError> {
        let at = |k: &str| {
            self.table
                .iter()
                .find(|(key, _)| key.get_ref() == k)
                .map(|(key, _)| key.span().start)
        };
        let (Some(x), Some(y)) = (at(a), at(b)) else {
            return Ok(());
        };
        let (first, second, later) = if x < y { (a, b, y) } else { (b, a, x) };
        let msg = format!(
            "contradicts `{}`: give one of `{first}` and `{second}`, not both",
            self.key(first)
        );
        Err(self.doc.err_at(later, &self.key(second), msg))
    }

    pub fn doc(&self) -> &'d Doc<'d> {
        self.doc
    }

    /// The full key path of `key` in this table.
    pub fn key(&self, key: &str) -> String {
        join(&self.path, key)
    }

    /// This table's key path (`fuel[0]`; empty at the top).
    pub fn path(&self) -> &str {
        &self.path
    }

    /// Where the table starts (its header, or its first key).
    pub fn offset(&self) -> usize {
        self.at
    }

    /// An error at this table.
    pub fn err_here(&self, msg: impl Into<String>) -> SceneError {
        self.doc.err_at(self.at, &self.path, msg)
    }

    /// Looks `key` up, recording that a loader reads it.
    fn get(&self, key: &str) -> Option<&'d Spanned<DeValue<'d>>> {
        self.doc
            .asked
            .borrow_mut()
            .entry(self.path.clone())
            .or_default()
            .insert(key.to_string());
        self.doc.paths.borrow_mut().insert(generic(&self.key(key)));
        let (k, v) = self.table.iter().find(|(k, _)| k.get_ref() == key)?;
        self.doc.read.borrow_mut().insert(k.span().start);
        Some(v)
    }

    /// Where `key`'s value is (the table's start when it is absent).
    pub fn loc_of(&self, key: &str) -> Loc {
        let at = self
            .table
            .iter()
            .find(|(k, _)| k.get_ref() == key)
            .map_or(self.at, |(_, v)| v.span().start);
        Loc::of_offset(self.doc.src, at)
    }

    /// The table's keys, in file order.
    pub fn keys(&self) -> Vec<String> {
        let mut k: Vec<(usize, String)> = self
            .table
            .iter()
            .map(|(k, _)| (k.span().start, k.get_ref().to_string()))
            .collect();
        k.sort();
        k.into_iter().map(|k| k.1).collect()
    }

    /// The source text of `key`'s value, or of each element when it is an array (a value as
    /// written, to be handed on as TOML), each with where it is in the file.
    pub fn raw_list_at(&self, key: &str) -> Option<Vec<(String, Loc)>> {
        let v = self.get(key)?;
        Some(match v.get_ref() {
            DeValue::Array(a) => a.iter().map(|e| self.written(e)).collect(),
            _ => vec![self.written(v)],
        })
    }

    /// The source text of `key`'s value, whole, with where it is in the file.
    pub fn raw_at(&self, key: &str) -> Option<(String, Loc)> {
        self.get(key).map(|v| self.written(v))
    }

    /// A value's source text and where it starts.
    fn written(&self, v: &Spanned<DeValue<'_>>) -> (String, Loc) {
        let text = self.doc.src[v.span()].trim().to_string();
        (text, Loc::of_offset(self.doc.src, v.span().start))
    }

    pub fn has(&self, key: &str) -> bool {
        self.table.iter().any(|(k, _)| k.get_ref() == key)
    }

    /// A required key is absent. In a probe (see [`Doc::probe`]) it reads as a placeholder,
    /// so that the loader goes on and asks for every other key of its table.
    fn missing(&self, key: &str) -> SceneError {
        *self.doc.missing_in.borrow_mut() = Some(self.path.clone());
        self.doc.err_at(self.at, &self.key(key), "missing key")
    }

    fn invalid(&self, key: &str, v: &Spanned<DeValue<'_>>, want: &str) -> SceneError {
        self.doc.err_at(
            v.span().start,
            &self.key(key),
            format!("invalid type: {}, expected {want}", kind(v.get_ref())),
        )
    }

    /// A required number.
    pub fn num(&self, key: &str, check: Check) -> Result<Val, SceneError> {
        match self.get(key) {
            Some(v) => self.to_val(&self.key(key), v, check),
            None if self.doc.probe => Ok(Val::default_of(&self.key(key), Decimal::int(1))),
            None => Err(self.missing(key)),
        }
    }

    /// A number, or `default` (a decimal constant) when absent.
    pub fn num_or(&self, key: &str, default: &str, check: Check) -> Result<Val, SceneError> {
        Ok(self
            .opt_num(key, check)?
            .unwrap_or_else(|| Val::default_of(&self.key(key), super::dec(default))))
    }

    /// A number, or `None` when absent.
    pub fn opt_num(&self, key: &str, check: Check) -> Result<Option<Val>, SceneError> {
        self.get(key)
            .map(|v| self.to_val(&self.key(key), v, check))
            .transpose()
    }

    /// A list of numbers (`key[i]` in messages), or `None` when absent.
    pub fn nums(&self, key: &str, check: Check) -> Result<Option<Vec<Val>>, SceneError> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Array(a) = v.get_ref() else {
            return Err(self.invalid(key, v, "an array of numbers"));
        };
        let vals = a
            .iter()
            .enumerate()
            .map(|(i, e)| self.to_val(&format!("{}[{i}]", self.key(key)), e, check));
        vals.collect::<Result<Vec<_>, _>>().map(Some)
    }

    fn to_val(&self, key: &str, v: &Spanned<DeValue<'_>>, check: Check) -> Result<Val, SceneError> {
        let at = v.span().start;
        let text = match v.get_ref() {
            DeValue::Float(f) => f.as_str().to_string(),
            DeValue::Integer(i) if i.radix() == 10 => i.as_str().to_string(),
            DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
                Ok(n) => n.to_string(),
                Err(_) => return Err(self.doc.err_at(at, key, format!("`{i}` is too large"))),
            },
            _ => {
                let msg = format!("invalid type: {}, expected a number", kind(v.get_ref()));
                return Err(self.doc.err_at(at, key, msg));
            }
        };
        let finite = !text.contains("inf") && !text.contains("nan");
        if !finite {
            return Err(self.doc.err_at(at, key, "must be a finite number"));
        }
        let d = Decimal::parse(&text).ok_or_else(|| {
            let msg = format!("`{text}` is not a decimal number kaen can read exactly");
            self.doc.err_at(at, key, msg)
        })?;
        if let Some(want) = check.fails(d) {
            return Err(self.doc.err_at(at, key, format!("{text}: {want}")));
        }
        Ok(Val {
            d,
            key: key.to_string(),
            loc: Loc::of_offset(self.doc.src, at),
        })
    }

    /// A required integer in [lo, hi].
    pub fn int(&self, key: &str, lo: i64, hi: i64) -> Result<i64, SceneError> {
        match self.opt_int(key, lo, hi)? {
            Some(v) => Ok(v),
            None if self.doc.probe => Ok(lo.max(1).min(hi)),
            None => Err(self.missing(key)),
        }
    }

    /// An integer in [lo, hi], or `default` when absent.
    pub fn int_or(&self, key: &str, default: i64, lo: i64, hi: i64) -> Result<i64, SceneError> {
        Ok(self.opt_int(key, lo, hi)?.unwrap_or(default))
    }

    /// An integer in [lo, hi], or `None` when absent.
    pub fn opt_int(&self, key: &str, lo: i64, hi: i64) -> Result<Option<i64>, SceneError> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let DeValue::Integer(i) = v.get_ref() else {
            return Err(self.invalid(key, v, "an integer"));
        };
        let n = i128::from_str_radix(i.as_str(), i.radix()).unwrap_or(i128::MAX);
        if n < lo as i128 || n > hi as i128 {
            let msg = format!("{i} must lie in [{lo}, {hi}]");
            return Err(self.doc.err_at(v.span().start, &self.key(key), msg));
        }
        Ok(Some(n as i64))
    }

    /// A boolean, or `default` when absent.
    pub fn bool_or(&self, key: &str, default: bool) -> Result<bool, SceneError> {
        match self.get(key) {
            None => Ok(default),
            Some(v) => match v.get_ref() {
                DeValue::Boolean(b) => Ok(*b),
                _ => Err(self.invalid(key, v, "a boolean")),
            },
        }
    }

    /// A string and its offset, or `None` when absent.
    pub fn opt_str(&self, key: &str) -> Result<Option<(String, usize)>, SceneError> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::String(s) => Ok(Some((s.to_string(), v.span().start))),
            _ => Err(self.invalid(key, v, "a string")),
        }
    }

    /// A required string and its offset.
    pub fn str(&self, key: &str) -> Result<(String, usize), SceneError> {
        match self.opt_str(key)? {
            Some(v) => Ok(v),
            None if self.doc.probe => Ok((String::new(), self.at)),
            None => Err(self.missing(key)),
        }
    }

    /// A list of strings, or `None` when absent.
    pub fn strs(&self, key: &str) -> Result<Option<Vec<String>>, SceneError> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        let want = "an array of strings";
        let DeValue::Array(a) = v.get_ref() else {
            return Err(self.invalid(key, v, want));
        };
        a.iter()
            .map(|e| match e.get_ref() {
                DeValue::String(s) => Ok(s.to_string()),
                _ => Err(self.invalid(key, e, want)),
            })
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    }

    /// `"all"` (`Ok(None)`) or a list of non-negative integers (`Ok(Some)`), or `Err(())`
    /// for anything else; the outer `None` when absent.
    #[allow(clippy::type_complexity)]
    pub fn all_or_ids(&self, key: &str) -> Option<(Result<Option<Vec<u64>>, ()>, usize)> {
        let v = self.get(key)?;
        let r = match v.get_ref() {
            DeValue::String(s) if s == "all" => Ok(None),
            DeValue::Array(a) => a
                .iter()
                .map(|e| match e.get_ref() {
                    DeValue::Integer(i) => i.as_str().parse::<u64>().map_err(|_| ()),
                    _ => Err(()),
                })
                .collect::<Result<Vec<u64>, ()>>()
                .map(Some),
            _ => Err(()),
        };
        Some((r, v.span().start))
    }

    /// A sub-table, or `None` when absent.
    pub fn table(&self, key: &str) -> Result<Option<Tab<'d>>, SceneError> {
        let Some(v) = self.get(key) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::Table(t) => Ok(Some(Tab {
                doc: self.doc,
                table: t,
                path: self.key(key),
                at: v.span().start,
            })),
            DeValue::Array(a) if a.iter().all(|e| matches!(e.get_ref(), DeValue::Table(_))) => {
                let full = self.key(key);
                let msg = format!("[[{full}]] must be [{full}]: it is one table, not a list");
                Err(self.doc.err_at(v.span().start, &full, msg))
            }
            _ => Err(self.invalid(key, v, "a table")),
        }
    }

    /// An array of tables (`[[key]]` headers, or a list of inline tables); empty when absent.
    pub fn tables(&self, key: &str) -> Result<Vec<Tab<'d>>, SceneError> {
        let Some(v) = self.get(key) else {
            return Ok(Vec::new());
        };
        let full = self.key(key);
        let a = match v.get_ref() {
            DeValue::Array(a) => a,
            DeValue::Table(_) => {
                return Err(self.doc.err_at(
                    v.span().start,
                    &full,
                    format!(
                    "[{full}] must be [[{full}]]: it is a list, one [[{full}]] header per entry"
                ),
                ))
            }
            _ => return Err(self.invalid(key, v, "an array of tables")),
        };
        a.iter()
            .enumerate()
            .map(|(i, e)| match e.get_ref() {
                DeValue::Table(t) => Ok(Tab {
                    doc: self.doc,
                    table: t,
                    path: format!("{full}[{i}]"),
                    at: e.span().start,
                }),
                _ => Err(self.invalid(&format!("{key}[{i}]"), e, "a table")),
            })
            .collect()
    }
}
