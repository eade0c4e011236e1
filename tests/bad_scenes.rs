//! The corpus of bad scenes (tests/bad_scenes/*.toml): each file says why it is bad (`# why:`)
//! and the one line kaen must print for it (`# expect:`), exactly. For each, `kaen run`
//! exits with status 2, prints that line and nothing else, does not panic and writes no
//! output. `KAEN_BLESS=1 cargo test --test bad_scenes` rewrites the expected lines (after a
//! change of wording, on purpose; read the diff).

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_kaen");
const DIR: &str = "tests/bad_scenes";

fn scenes() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join(DIR))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_bad_scene_gives_its_one_line() {
    let root = env!("CARGO_MANIFEST_DIR");
    let bless = std::env::var_os("KAEN_BLESS").is_some();
    let out = std::env::temp_dir().join(format!("kaen-bad-scenes-{}", std::process::id()));
    let names = scenes();
    assert!(names.len() >= 60, "the corpus has {} scenes", names.len());
    let mut failures = Vec::new();
    for name in &names {
        let rel = format!("{DIR}/{name}");
        let text = std::fs::read_to_string(Path::new(root).join(&rel)).unwrap();
        let mut lines = text.lines();
        let why = lines.next().and_then(|l| l.strip_prefix("# why: "));
        let expect = lines.next().and_then(|l| l.strip_prefix("# expect: "));
        let (Some(_), Some(expect)) = (why, expect) else {
            failures.push(format!(
                "{rel}: the first two lines must be `# why:` and `# expect:`"
            ));
            continue;
        };
        let o = Command::new(BIN)
            .current_dir(root)
            .args(["run", &rel, "--quiet", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let got = err.trim_end_matches('\n');
        if o.status.code() != Some(2) || got.lines().count() != 1 || err.contains("panicked") {
            failures.push(format!(
                "{rel}: status {:?}, stderr:\n{err}",
                o.status.code()
            ));
        } else if out.exists() {
            failures.push(format!("{rel}: an output was written"));
        } else if bless {
            let rest: Vec<&str> = text.lines().skip(2).collect();
            let new = format!(
                "{}\n# expect: {got}\n{}\n",
                text.lines().next().unwrap(),
                rest.join("\n")
            );
            std::fs::write(Path::new(root).join(&rel), new).unwrap();
        } else if got != expect {
            failures.push(format!("{rel}:\n  want {expect}\n  got  {got}"));
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
