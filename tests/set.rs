//! `--set KEY=VALUE` (issue 16 item 1): the same run as the scene file edited by hand, for a
//! key the file has, a key it lacks, a table it lacks and an entry of an array of tables;
//! refusals are one line naming the `--set` as their place; checkpoints keep the overrides.

use std::path::PathBuf;
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-set-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn kaen(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn hash(args: &[&str]) -> String {
    let o = kaen(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

fn campfire() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/experiments/campfire.toml"
    ))
    .unwrap()
}

#[test]
fn set_equals_the_file_edited() {
    let d = tmp("same");
    let src = campfire();
    let write = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let base = write("campfire.toml", &src);
    let cases: Vec<(&str, String)> = vec![
        // A key the file has (the first `alpha = ` is in [particles]).
        ("particles.alpha=0.9", {
            let at = src.find("\nalpha = ").unwrap() + 1;
            let end = at + src[at..].find('\n').unwrap();
            format!("{}alpha = 0.9{}", &src[..at], &src[end..])
        }),
        // A key of the second source; a table the file lacks; a bare word as a string.
        ("source[1].rate=3", {
            let second = src.match_indices("[[source]]").nth(1).unwrap().0;
            let at = second + src[second..].find("\nrate = ").unwrap() + 1;
            let end = at + src[at..].find('\n').unwrap();
            format!("{}rate = 3{}", &src[..at], &src[end..])
        }),
        (
            "approximations.tail_cutoff=8",
            format!("{src}\n[approximations]\ntail_cutoff = 8\n"),
        ),
        (
            "numeric=I32F32",
            src.replace("numeric = \"I16F16\"", "numeric = \"I32F32\""),
        ),
    ];
    for (i, (set, edited)) in cases.iter().enumerate() {
        let edited = write(&format!("edited{i}.toml"), edited);
        let by_set = hash(&["hash", &base, "--steps", "25", "--set", set]);
        let by_file = hash(&["hash", &edited, "--steps", "25"]);
        assert_eq!(by_set, by_file, "--set {set}");
        let plain = hash(&["hash", &base, "--steps", "25"]);
        assert_ne!(by_set, plain, "--set {set} changed nothing");
    }
    // Two overrides, the later of one key winning.
    let two = hash(&[
        "hash",
        &base,
        "--steps",
        "25",
        "--set",
        "particles.alpha=0.5",
        "--set",
        "particles.alpha=0.9",
    ]);
    assert_eq!(
        two,
        hash(&[
            "hash",
            &base,
            "--steps",
            "25",
            "--set",
            "particles.alpha=0.9"
        ])
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_sets_are_one_line_naming_the_set() {
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    for (set, words) in [
        ("source[0].rate=-1", "--set source[0].rate=-1: key `source[0].rate`: -1 must lie in [0, 1000000]"),
        ("source[5].rate=3", "--set source[5].rate=3: key `source[5].rate`: `source` has 4 entries (numbered from 0)"),
        ("obstacle[0].x=1", "key `obstacle[0].x`: the scene has no `[[obstacle]]`: --set changes an entry, it cannot add one"),
        ("domain[0].width=1", "key `domain[0].width`: `domain[0]` is not a table here"),
        ("particles.alpah=0.9", "--set particles.alpah=0.9: key `particles.alpah`: unknown key"),
        ("particles.H=100000", "key `particles.H`: 100000 is outside the range of the number format I16F16"),
        ("domain=3", "--set domain=3: key `domain`: invalid type: integer `3`, expected a table"),
        ("steps", "--set steps: expected KEY=VALUE"),
        ("a..b=1", "--set a..b=1: `` is not a key"),
        ("source[x].rate=1", "an index is [N]"),
        ("dt=0.0001", "--set dt=0.0001: key `dt`: 0.0001 is below the smallest step"),
    ] {
        let o = kaen(&["hash", scene, "--set", set]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{set}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.starts_with(&format!("{scene}: --set ")), "{err}");
        assert!(err.contains(words), "want `{words}`: {err}");
    }
}

/// `kaen figures` and `kaen render` take --set too, checked before anything runs.
#[test]
fn figures_and_render_take_set() {
    let d = tmp("figures");
    let out = d.join("figs");
    let o = kaen(&[
        "figures",
        "--only",
        "fig02",
        "--quick",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
        "--set",
        "steps=0",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("fig02_rankine.toml: --set steps=0: key `steps`: 0 must lie in"),
        "{err}"
    );
    assert!(!out.exists());
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    let png = d.join("f.png");
    let r = |set: &str| {
        let o = kaen(&[
            "render",
            scene,
            "--step",
            "5",
            "--out",
            png.to_str().unwrap(),
            "--set",
            set,
            "--force",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let hash_of = |s: String| {
        s.split("hash ")
            .nth(1)
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .to_string()
    };
    assert_ne!(hash_of(r("render.width=64")), hash_of(r("render.width=80")));
    let _ = std::fs::remove_dir_all(&d);
}

/// A run with --set and checkpoints resumes to the same bits (the overrides are kept).
#[test]
fn resume_keeps_the_overrides() {
    let d = tmp("resume");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/experiments/campfire.toml");
    let (a, b) = (d.join("a"), d.join("b"));
    let set = ["--set", "particles.alpha=0.9", "--steps", "30", "--quiet"];
    let o = kaen(&[&["run", scene, "--out", a.to_str().unwrap()], &set[..]].concat());
    assert!(o.status.success());
    let ck = ["--checkpoint-every", "10"];
    let o = kaen(
        &[
            &["run", scene, "--out", b.to_str().unwrap()],
            &set[..],
            &ck[..],
        ]
        .concat(),
    );
    assert!(o.status.success());
    let o = kaen(&["resume", b.to_str().unwrap(), "--from", "10", "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: PathBuf| std::fs::read(p).unwrap();
    assert_eq!(read(a.join("stats.csv")), read(b.join("stats.csv")));
    let _ = std::fs::remove_dir_all(&d);
}
