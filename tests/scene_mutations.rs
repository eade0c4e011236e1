//! The scene loader against a few thousand mutated scenes (issue 14 item 8; the stable
//! toolchain's counterpart of `fuzz/fuzz_targets/scene_load.rs`). Every scene of
//! experiments/ is mutated the ways a careless edit would (a line deleted, duplicated or
//! swapped; a number replaced by an extreme or malformed one; the file truncated; a byte
//! inserted; a key renamed; a table turned into an array of tables or back), one to three
//! mutations a case, from a fixed seed (ChaCha8), and loaded as `kaen run` loads it
//! (`scene::load_str`, then `Params::from_scene` in the scene's format). It must never
//! panic, and every refusal must be one line that starts with the file name and either
//! `:LINE:COL: ` (a place in the text: a line of it, a column within that line counted in
//! characters) or `: ` (the file-level form).
//!
//! `mutated_scenes_refused_in_clean_lines` asks more of each refusal: no control character of the scene (a bare carriage return moves a
//! terminal's cursor back over the line) and the column counted in characters.
//!
//! A failing case is written to `$TMPDIR/kaen-mutation-{form,clean}-<n>.toml` and named in the failure,
//! with the mutations that made it. `KAEN_MUTATIONS=N` sets the number of cases per scene.

use kaen::scene::{self, params::Params};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Mutated cases per scene (21 scenes: about 3000 in all).
const PER_SCENE: usize = 150;
const SEED: u64 = 0x6b61_656e_0014_0008;

/// Numbers a careless or hostile edit puts in place of a value: zero, negative, huge, tiny,
/// not a number, beyond every integer type, and forms TOML does not have.
const EXTREMES: &[&str] = &[
    "0",
    "-1",
    "0.0",
    "-0.0",
    "1e300",
    "-1e300",
    "1e-300",
    "1e400",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "99999999999999999999999",
    "-9223372036854775808",
    "9223372036854775807",
    "18446744073709551615",
    "4294967296",
    "2147483648",
    "65536",
    "32768",
    "-32769",
    "100000000",
    "100000001",
    "0.000000000000000000000000000001",
    "0.00001",
    "1_000",
    "0x10",
    "0b101",
    "1.",
    ".5",
    "1e",
    "--1",
    "1.5.5",
    "\"1.0\"",
    "true",
    "[]",
    "{}",
];

/// Characters inserted: the TOML syntax, control characters, a byte-order mark and
/// characters of more than one byte (columns are counted in characters).
const INSERTS: &[&str] = &[
    "\0", "\r", "\t", "\n", "\"", "'", "[", "]", "{", "}", "=", ",", "#", "\\", ".", "-", "é",
    "火", "\u{feff}", "\u{7f}", "\u{1b}", " ", "x", "0", "9",
];

struct Gen(ChaCha8Rng);

impl Gen {
    fn below(&mut self, n: usize) -> usize {
        (self.0.next_u64() % n.max(1) as u64) as usize
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

/// Splits into lines keeping each line's end, so that joining gives the text back.
fn lines(text: &str) -> Vec<String> {
    text.split_inclusive('\n').map(str::to_string).collect()
}

/// Byte ranges of the number tokens of a line's value (after its `=`, outside strings and
/// comments).
fn numbers(line: &str) -> Vec<(usize, usize)> {
    let Some(eq) = line.find('=') else {
        return Vec::new();
    };
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut i = eq + 1;
    let mut in_str = false;
    while i < b.len() {
        let c = b[i];
        if c == b'"' {
            in_str = !in_str;
        }
        if in_str {
            i += 1;
            continue;
        }
        if c == b'#' {
            break;
        }
        let starts = c.is_ascii_digit()
            || ((c == b'-' || c == b'+') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let prev_ok = i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && prev_ok {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b[i] == b'.'
                    || b[i] == b'_'
                    || b[i] == b'e'
                    || b[i] == b'E'
                    || ((b[i] == b'-' || b[i] == b'+') && matches!(b[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// The key of a `key = value` line (its byte range), if it is one.
fn key_of(line: &str) -> Option<(usize, usize)> {
    let eq = line.find('=')?;
    let head = &line[..eq];
    let s = head.len() - head.trim_start().len();
    let e = head.trim_end().len();
    (e > s && !head.trim_start().starts_with(['#', '['])).then_some((s, e))
}

/// The nearest char boundary at or below `i`.
fn floor_char(s: &str, mut i: usize) -> usize {
    i = i.min(s.len());
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Applies one random mutation; returns its description.
fn mutate(g: &mut Gen, text: &mut String) -> String {
    let mut ls = lines(text);
    let n = ls.len();
    let what = match g.below(10) {
        0 if n > 1 => {
            let i = g.below(n);
            ls.remove(i);
            format!("deleted line {}", i + 1)
        }
        1 if n > 0 => {
            let i = g.below(n);
            let l = ls[i].clone();
            ls.insert(i, l);
            format!("duplicated line {}", i + 1)
        }
        2 if n > 1 => {
            let (i, j) = (g.below(n), g.below(n));
            ls.swap(i, j);
            format!("swapped lines {} and {}", i + 1, j + 1)
        }
        3 | 4 => {
            // A number replaced: the most useful mutation, so twice as likely.
            let spots: Vec<(usize, (usize, usize))> = (0..n)
                .flat_map(|i| numbers(&ls[i]).into_iter().map(move |r| (i, r)))
                .collect();
            if spots.is_empty() {
                return "no number to replace".into();
            }
            let (i, (s, e)) = *g.pick(&spots);
            let by = *g.pick(EXTREMES);
            let old = ls[i][s..e].to_string();
            ls[i].replace_range(s..e, by);
            format!("line {}: {old} -> {by}", i + 1)
        }
        5 => {
            let at = floor_char(text, g.below(text.len() + 1));
            text.truncate(at);
            return format!("truncated at byte {at}");
        }
        6 => {
            let at = floor_char(text, g.below(text.len() + 1));
            let ins = if g.below(5) == 0 {
                // Any byte; those that are not UTF-8 on their own read as U+FFFD, as a
                // lossy reader would (the loader takes text).
                String::from_utf8_lossy(&[g.below(256) as u8]).into_owned()
            } else {
                g.pick(INSERTS).to_string()
            };
            text.insert_str(at, &ins);
            return format!("inserted {ins:?} at byte {at}");
        }
        7 => {
            let spots: Vec<(usize, (usize, usize))> = (0..n)
                .filter_map(|i| key_of(&ls[i]).map(|r| (i, r)))
                .collect();
            if spots.is_empty() {
                return "no key to rename".into();
            }
            let (i, (s, e)) = *g.pick(&spots);
            let key = ls[i][s..e].to_string();
            let new = match g.below(6) {
                0 => format!("{key}x"),
                1 => key[..floor_char(&key, key.len().saturating_sub(1))].to_string(),
                2 => key.to_uppercase(),
                3 => {
                    // Another key of the file.
                    let (j, (s2, e2)) = *g.pick(&spots);
                    ls[j][s2..e2].to_string()
                }
                4 => format!("{key}.{key}"),
                _ => {
                    let mut c: Vec<char> = key.chars().collect();
                    if c.len() > 1 {
                        let k = g.below(c.len() - 1);
                        c.swap(k, k + 1);
                    }
                    c.into_iter().collect()
                }
            };
            ls[i].replace_range(s..e, &new);
            format!("line {}: key {key} -> {new}", i + 1)
        }
        8 => {
            let heads: Vec<usize> = (0..n)
                .filter(|&i| ls[i].trim_start().starts_with('['))
                .collect();
            if heads.is_empty() {
                return "no table header".into();
            }
            let i = *g.pick(&heads);
            let l = ls[i].trim().to_string();
            let new = if let Some(inner) = l.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
                format!("[{inner}]")
            } else if let Some(inner) = l.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
                format!("[[{inner}]]")
            } else {
                format!("{l}]")
            };
            ls[i] = format!("{new}\n");
            format!("line {}: {l} -> {new}", i + 1)
        }
        _ => {
            // A value replaced by another line's value (a wrong type, mostly).
            let spots: Vec<usize> = (0..n).filter(|&i| key_of(&ls[i]).is_some()).collect();
            if spots.len() < 2 {
                return "no values".into();
            }
            let (i, j) = (*g.pick(&spots), *g.pick(&spots));
            let vj = ls[j][ls[j].find('=').unwrap() + 1..].to_string();
            let eq = ls[i].find('=').unwrap();
            ls[i].replace_range(eq + 1.., &vj);
            format!("line {}: value of line {}", i + 1, j + 1)
        }
    };
    *text = ls.concat();
    what
}

/// Loads as `kaen run` does: the file, then the parameters in the scene's format.
fn load(file: &str, text: &str) -> Result<(), scene::SceneError> {
    let sc = scene::load_str(file, text)?;
    kaen::with_numeric!(sc.numeric, N => Params::<N>::from_scene(&sc).map(|_| ()))
}

/// How much a refusal's line must satisfy.
#[derive(Clone, Copy, PartialEq)]
enum Demand {
    /// The documented form: one line, `file:LINE:COL: message` (LINE a line of the text) or
    /// `file: message`.
    Form,
    /// Also no control characters, and COL within its line counted in characters.
    Clean,
}

/// Why a refusal's line is not of the form asked for, if it is not.
/// Returns its kind (failures are summed by it) and the reason.
fn bad_line(file: &str, text: &str, msg: &str, demand: Demand) -> Option<(&'static str, String)> {
    if msg.contains('\n') {
        return Some(("lines", "more than one line".into()));
    }
    if demand == Demand::Clean && msg.chars().any(|c| c.is_control() && c != '\t') {
        return Some((
            "control characters",
            "a control character (the scene's own, unescaped)".into(),
        ));
    }
    let Some(rest) = msg.strip_prefix(file).and_then(|r| r.strip_prefix(':')) else {
        return Some((
            "file",
            "does not start with the file name and a colon".into(),
        ));
    };
    if rest.starts_with(' ') {
        return None; // file-level
    }
    let mut parts = rest.splitn(3, ':');
    let (line, col, tail) = (parts.next()?, parts.next(), parts.next());
    let (Ok(line), Some(Ok(col)), Some(tail)) =
        (line.parse::<usize>(), col.map(str::parse::<usize>), tail)
    else {
        return Some(("place", "no :LINE:COL: after the file name".into()));
    };
    if !tail.starts_with(' ') || tail.trim().is_empty() {
        return Some(("message", "no message after :LINE:COL:".into()));
    }
    // The place is in the text: a line it has (or the one after its end), a column within
    // that line's characters (or just after them).
    let rows: Vec<&str> = text.split('\n').collect();
    if line == 0 || line > rows.len() {
        let why = format!("line {line} is not in the text ({} lines)", rows.len());
        return Some(("line", why));
    }
    let chars = rows[line - 1].chars().count();
    if col == 0 || (demand == Demand::Clean && col > chars + 1) {
        let why = format!("column {col} is not in line {line} ({chars} characters)");
        return Some(("column", why));
    }
    None
}

struct Failure {
    scene: String,
    what: Vec<String>,
    text: String,
    /// What went wrong, in a word (failures are summed by it).
    kind: String,
    why: String,
}

thread_local! {
    /// Whether this thread's panics are caught and collected (not printed one by one).
    static QUIET: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Installs, once, a panic hook that is silent on the threads that collect their panics
/// (the hook is global; the tests run on several threads).
fn quiet_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let default = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(|q| q.get()) {
                default(info);
            }
        }));
    });
}

fn scenes() -> Vec<(String, String)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments");
    let mut v: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            let stem = p.file_stem()?.to_string_lossy().into_owned();
            // accuracy.toml and scaling.toml are the studies' ladders, not scenes.
            (p.extension()? == "toml" && stem != "accuracy" && stem != "scaling").then(|| {
                let text = std::fs::read_to_string(&p).unwrap();
                (p.to_string_lossy().into_owned(), text)
            })
        })
        .collect();
    v.sort();
    v
}

#[test]
fn mutated_scenes_never_panic_and_every_refusal_is_one_located_line() {
    run_mutations(Demand::Form);
}

/// The same cases, asking each refusal for a clean line. What it found (2026-12-17, since
/// fixed; tests/bad_scenes has the first two), each the smallest case:
///
/// - `d\x1bt = 0.02` gives ``2:2: key `d\x1bt`: invalid unquoted key``: the scene's
///   control characters (ESC, NUL, DEL, a bare CR) come back raw inside the key of the
///   parser's refusals (a terminal acts on them);
/// - `# a\rb = 1` gives ``2:5: key `# a\rb`: carriage return must be followed by
///   newline``: `input::key_at` takes a comment line for a key;
/// - `name = "éé" x` gives `1:15:` for the `x` at character 13: the parser's columns are
///   bytes (`Loc::of_offset`), not characters.
#[test]
fn mutated_scenes_refused_in_clean_lines() {
    run_mutations(Demand::Clean);
}

fn run_mutations(demand: Demand) {
    let per_scene = std::env::var("KAEN_MUTATIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(PER_SCENE);
    let scenes = scenes();
    assert!(scenes.len() >= 20, "{} scenes", scenes.len());
    let mut g = Gen(ChaCha8Rng::seed_from_u64(SEED));
    let mut failures: Vec<Failure> = Vec::new();
    let (mut cases, mut refused) = (0usize, 0usize);
    quiet_panics();
    QUIET.with(|q| q.set(true));
    for (file, original) in &scenes {
        if let Err(e) = load(file, original) {
            failures.push(Failure {
                scene: file.clone(),
                what: vec!["(unchanged)".into()],
                text: original.clone(),
                kind: "a shipped scene refused".into(),
                why: format!("the shipped scene is refused: {e}"),
            });
            continue;
        }
        for _ in 0..per_scene {
            let mut text = original.clone();
            let what: Vec<String> = (0..1 + g.below(3) / 2 + g.below(3) / 2)
                .map(|_| mutate(&mut g, &mut text))
                .collect();
            cases += 1;
            match catch_unwind(AssertUnwindSafe(|| load(file, &text))) {
                Ok(Ok(())) => {}
                Ok(Err(e)) => {
                    refused += 1;
                    let msg = e.to_string();
                    if let Some((kind, why)) = bad_line(file, &text, &msg, demand) {
                        failures.push(Failure {
                            scene: file.clone(),
                            what,
                            text,
                            kind: kind.into(),
                            why: format!("refusal `{msg}`: {why}"),
                        });
                    }
                }
                Err(p) => {
                    let msg = p
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default();
                    failures.push(Failure {
                        scene: file.clone(),
                        what,
                        text,
                        kind: "panic".into(),
                        why: format!("the loader panicked: {msg}"),
                    });
                }
            }
        }
    }
    QUIET.with(|q| q.set(false));
    eprintln!(
        "{cases} mutated scenes, {refused} refused, {} failures",
        failures.len()
    );
    if failures.is_empty() {
        assert!(cases >= 2000 || per_scene < PER_SCENE, "only {cases} cases");
        return;
    }
    // By kind, and the first cases of each kind first.
    let mut kinds: Vec<(String, usize)> = Vec::new();
    for f in &failures {
        match kinds.iter_mut().find(|k| k.0 == f.kind) {
            Some(k) => k.1 += 1,
            None => kinds.push((f.kind.clone(), 1)),
        }
    }
    let mut order: Vec<usize> = (0..failures.len()).collect();
    order.sort_by_key(|&i| {
        let f = &failures[i];
        let nth = failures[..i].iter().filter(|g| g.kind == f.kind).count();
        (nth, i)
    });
    let mut report = format!("\nby kind: {kinds:?}");
    for (k, f) in order.iter().map(|&i| &failures[i]).enumerate().take(10) {
        let tag = if demand == Demand::Form {
            "form"
        } else {
            "clean"
        };
        let path = std::env::temp_dir().join(format!("kaen-mutation-{tag}-{k}.toml"));
        std::fs::write(&path, &f.text).unwrap();
        report += &format!(
            "\n{}: {} ({}), written to {}",
            f.scene,
            f.why.escape_debug(),
            f.what.join("; ").escape_debug(),
            path.display()
        );
    }
    panic!(
        "{} of {cases} mutated scenes failed (the first 10, each kind first):{report}",
        failures.len()
    );
}

/// The mutations themselves: each kind changes the text, and the number finder finds the
/// values (and nothing in keys, strings or comments).
#[test]
fn the_mutations_do_what_they_say() {
    assert_eq!(numbers("x = 1.5  # 2"), vec![(4, 7)]);
    assert_eq!(numbers("name = \"I16F16\""), Vec::<(usize, usize)>::new());
    assert_eq!(numbers("a = [-1, 2e-3]"), vec![(5, 7), (9, 13)]);
    assert_eq!(numbers("region = { x_min = 0.8 }"), vec![(19, 22)]);
    assert_eq!(key_of("  rate = 40\n"), Some((2, 6)));
    assert_eq!(key_of("[source]\n"), None);
    let text = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    let original = std::fs::read_to_string(text).unwrap();
    let mut g = Gen(ChaCha8Rng::seed_from_u64(1));
    let mut changed = 0;
    for _ in 0..200 {
        let mut t = original.clone();
        let what = mutate(&mut g, &mut t);
        changed += (t != original) as usize;
        assert!(!what.is_empty());
    }
    // A few mutations can leave the text as it was (a line swapped with itself, a number
    // replaced by itself, a key renamed to itself).
    assert!(changed > 180, "{changed} of 200 changed the text");
}
