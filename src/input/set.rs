//! `--set KEY=VALUE`: a scene key overridden from the command line, by its dotted path
//! (`particles.alpha=0.9`, `source[0].rate=500`), checked exactly as the file's keys are.
//!
//! Each override becomes one line `leaf = VALUE` appended to the scene's text, below the
//! file's last line, and its parsed value takes the place of the key in the file's tables
//! (or is added, with any table it needs). So the loaders read it like any other key, and a
//! message about it points at its line; [`locate`] turns that place into `--set KEY=VALUE`.

use super::SceneError;

/// One `--set` argument.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Set {
    /// As given: `source[0].rate=500`.
    pub arg: String,
    /// The path's parts: a key and, for an array of tables, an index.
    pub parts: Vec<(String, Option<usize>)>,
    /// The value as TOML (a bare word is taken as a string).
    pub value: String,
}

/// The scene's text with the overrides' lines, and where they are.
pub struct Combined {
    pub text: String,
    /// Bytes of the file's own text (with a final newline added if it had none).
    pub file_len: usize,
    /// The 1-based line of the first override.
    pub first_line: usize,
    /// For each override, the text parsed for it: its line with every byte before it a
    /// space, so the spans of what it parses are places in `text`.
    pub padded: Vec<String>,
}

fn bad(arg: &str, msg: impl Into<String>) -> String {
    format!("--set {arg}: {}", msg.into())
}

/// Reads `KEY=VALUE`; the error is the message (without the scene's name).
pub fn parse(arg: &str) -> Result<Set, String> {
    let Some((path, value)) = arg.split_once('=') else {
        return Err(bad(arg, "expected KEY=VALUE"));
    };
    if value.contains(['\n', '\r']) {
        return Err(bad(arg, "a value is one line"));
    }
    let mut parts = Vec::new();
    for seg in path.trim().split('.') {
        let (name, index) = match seg.split_once('[') {
            None => (seg, None),
            Some((name, rest)) => {
                let n = rest.strip_suffix(']').and_then(|n| n.parse::<usize>().ok());
                match n {
                    Some(n) => (name, Some(n)),
                    None => return Err(bad(arg, format!("`{seg}`: an index is [N]"))),
                }
            }
        };
        let bare = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
        if name.is_empty() || !name.chars().all(bare) {
            return Err(bad(arg, format!("`{seg}` is not a key")));
        }
        parts.push((name.to_string(), index));
    }
    if parts.last().is_some_and(|p| p.1.is_some()) {
        return Err(bad(arg, "the last part must be a key, not an index"));
    }
    Ok(Set {
        arg: arg.to_string(),
        parts,
        value: toml_value(value.trim()),
    })
}

/// The value as TOML: as written if it is a TOML value, else (a bare word such as
/// `I32F32` or `box`) as a string.
fn toml_value(v: &str) -> String {
    let probe = format!("v = {v}");
    let is_toml = toml::de::DeTable::parse(&probe).is_ok();
    let word = !v.is_empty() && v.chars().all(|c| c.is_alphanumeric() || "_-.".contains(c));
    match (is_toml, word) {
        (false, true) => format!("\"{v}\""),
        _ => v.to_string(),
    }
}

/// The scene's text with one line per override.
pub fn combine(src: &str, sets: &[Set]) -> Combined {
    let mut text = src.to_string();
    if !text.is_empty() && !text.ends_with('\n') {
        text.push('\n');
    }
    let file_len = text.len();
    let first_line = text.matches('\n').count() + 1;
    let mut padded = Vec::new();
    for s in sets {
        let start = text.len();
        let leaf = &s.parts.last().map(|p| p.0.clone()).unwrap_or_default();
        let line = format!("{leaf} = {}", s.value);
        padded.push(format!("{}{line}", " ".repeat(start)));
        text.push_str(&line);
        text.push('\n');
    }
    Combined {
        text,
        file_len,
        first_line,
        padded,
    }
}

/// A message about an override's line, placed at the override: `file: --set KEY=VALUE:
/// key ...`. Any other message is returned as it is.
pub fn locate(mut e: SceneError, first_line: usize, sets: &[String]) -> SceneError {
    if e.line >= first_line && e.line < first_line + sets.len() {
        e.file = format!("{}: --set {}", e.file, sets[e.line - first_line]);
        e.line = 0;
        e.col = 0;
    }
    e
}
