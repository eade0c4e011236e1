//! One clear line for every bad scene: `file:line:column: key: message`.

use std::fmt;

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneError {
    pub file: String,
    pub line: usize,
    pub col: usize,
    pub key: String,
    pub msg: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Always one line: messages from the TOML parser may carry newlines.
        let msg = self.msg.replace('\n', " ");
        let msg = msg.trim();
        if self.line == 0 {
            // Not about a place in the file (it could not be read at all).
            write!(f, "{}: {}", self.file, msg)
        } else if self.key.is_empty() {
            write!(f, "{}:{}:{}: {}", self.file, self.line, self.col, msg)
        } else {
            write!(
                f,
                "{}:{}:{}: key `{}`: {}",
                self.file, self.line, self.col, self.key, msg
            )
        }
    }
}

impl std::error::Error for SceneError {}

/// Where a value sits in its file (1-based line and column).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Loc {
    pub line: usize,
    pub col: usize,
}

impl Loc {
    pub fn of_offset(src: &str, offset: usize) -> Loc {
        let offset = offset.min(src.len());
        let before = &src[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
        Loc { line, col }
    }
}

/// The dotted key at a byte offset: the nearest table header above it and the key on its
/// line (used for the parser's own errors, which carry a span but no key).
pub fn key_at(src: &str, offset: usize) -> String {
    let offset = offset.min(src.len());
    let line_start = src[..offset].rfind('\n').map(|i| i + 1).unwrap_or(0);
    let line_end = src[offset..]
        .find('\n')
        .map(|i| offset + i)
        .unwrap_or(src.len());
    let line = &src[line_start..line_end];
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().to_string())
        .filter(|k| !k.starts_with('['))
        .unwrap_or_default();
    let header = table_at(src, line_start);
    match (header.is_empty(), key.is_empty()) {
        (_, true) => header,
        (true, false) => key,
        (false, false) => format!("{header}.{key}"),
    }
}

/// The table header (`[a.b]` or `[[a]]`) in force at a byte offset.
pub fn table_at(src: &str, offset: usize) -> String {
    src[..offset.min(src.len())]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| {
            l.trim_start_matches('[')
                .split(']')
                .next()
                .unwrap_or("")
                .trim()
                .to_string()
        })
        .unwrap_or_default()
}
