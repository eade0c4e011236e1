//! The scene loader on arbitrary bytes: `scene::load_str` (as UTF-8, or read lossily when
//! the bytes are not), then `Params::from_scene` in the scene's format, as `kaen run` loads
//! a scene. It must return a scene or one refusal line, never panic; a refusal is one line
//! starting with the file name, then `:LINE:COL: ` or (file-level) `: `.
//!
//! `scripts/fuzz.sh [SECONDS]` runs it from the shipped scenes as the seed corpus.

#![no_main]

use kaen::scene::{self, params::Params};
use libfuzzer_sys::fuzz_target;

const FILE: &str = "fuzz.toml";

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match scene::load_str(FILE, &text) {
        Ok(sc) => {
            let params = kaen::with_numeric!(sc.numeric, N => {
                Params::<N>::from_scene(&sc).map(|_| ())
            });
            if let Err(e) = params {
                check_line(&e.to_string());
            }
        }
        Err(e) => check_line(&e.to_string()),
    }
});

/// A refusal is one line: `fuzz.toml:LINE:COL: message` or `fuzz.toml: message`.
fn check_line(msg: &str) {
    assert!(
        !msg.contains('\n'),
        "a refusal of more than one line: {msg:?}"
    );
    let rest = msg
        .strip_prefix(FILE)
        .and_then(|r| r.strip_prefix(':'))
        .unwrap_or_else(|| panic!("a refusal without the file name: {msg:?}"));
    if rest.starts_with(' ') {
        return;
    }
    let mut parts = rest.splitn(3, ':');
    let line = parts.next().and_then(|l| l.parse::<usize>().ok());
    let col = parts.next().and_then(|c| c.parse::<usize>().ok());
    let tail = parts.next().unwrap_or("");
    assert!(
        line.is_some_and(|l| l > 0) && col.is_some_and(|c| c > 0) && tail.starts_with(' '),
        "a refusal without :LINE:COL: {msg:?}"
    );
}
