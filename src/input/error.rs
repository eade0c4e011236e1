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
        // Always one line, and nothing a terminal would act on: messages from the TOML
        // parser may carry newlines, and keys and messages may quote any byte of the file.
        let msg = clean(&self.msg.replace('\n', " "));
        let msg = msg.trim();
        let key = clean(&self.key);
        if self.line == 0 && key.is_empty() {
            // Not about a place in the file (it could not be read at all).
            write!(f, "{}: {}", self.file, msg)
        } else if self.line == 0 {
            // About a place outside the file (a `--set` of the command line).
            write!(f, "{}: key `{}`: {}", self.file, key, msg)
        } else if self.key.is_empty() {
            write!(f, "{}:{}:{}: {}", self.file, self.line, self.col, msg)
        } else {
            write!(
                f,
                "{}:{}:{}: key `{}`: {}",
                self.file, self.line, self.col, key, msg
            )
        }
    }
}

impl std::error::Error for SceneError {}

impl SceneError {
    /// A message about the file as a whole (it cannot be read, an argument about it is
    /// wrong): no line, no key.
    pub fn file_level(file: &str, msg: impl Into<String>) -> SceneError {
        SceneError {
            file: file.to_string(),
            line: 0,
            col: 0,
            key: String::new(),
            msg: msg.into(),
        }
    }
}

/// Control characters written as escapes (`\u{1b}`), everything else as it is.
fn clean(s: &str) -> String {
    s.chars()
        .map(|c| match c.is_control() {
            true => c.escape_default().to_string(),
            false => c.to_string(),
        })
        .collect()
}

/// Where a value sits in its file (1-based line and column).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Loc {
    pub line: usize,
    pub col: usize,
}

impl Loc {
    pub fn of_offset(src: &str, offset: usize) -> Loc {
        let mut offset = offset.min(src.len());
        while !src.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &src[..offset];
        let line = before.matches('\n').count() + 1;
        // Columns count characters, not bytes (a key after `é` or `火` is where it looks).
        let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
        let col = before[line_start..].chars().count() + 1;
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
    if line.trim_start().starts_with('#') {
        // A comment: the place is in the table, not at a key.
        return table_at(src, line_start);
    }
    if line.trim_start().starts_with('[') {
        // A table header: the key is the table it names.
        return line
            .trim()
            .trim_matches(|c| c == '[' || c == ']')
            .trim()
            .to_string();
    }
    // `key = value`, or a key whose `=` is missing (its first word).
    let key = match line.split_once('=') {
        Some((k, _)) => k.trim().to_string(),
        None => line.split_whitespace().next().unwrap_or("").to_string(),
    };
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
