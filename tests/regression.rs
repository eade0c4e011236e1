//! The tools for regressions: the state hash by component (each covers its part of the
//! state and nothing else), `kaen hash --expect` and `kaen diff`.

mod common;
use common::*;
use kaen::num::{Real, I16F16};
use kaen::state::{ComponentHashes, World};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

fn kaen(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-reg-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Which components' hashes differ between two states.
fn parted(a: &ComponentHashes, b: &ComponentHashes) -> Vec<&'static str> {
    let (a, b) = (a.values(), b.values());
    (0..4)
        .filter(|&k| a[k] != b[k])
        .map(|k| ComponentHashes::NAMES[k])
        .collect()
}

/// A change to one part of a state.
type Change = Box<dyn Fn(&mut World<I16F16>)>;

/// One change to one part of a burning board's state changes that part's hash and the
/// state hash, and no other part's.
#[test]
fn each_component_hash_covers_its_part_only() {
    let mut e = engine::<I16F16>(&experiment("board"));
    for _ in 0..40 {
        e.step();
    }
    let w0: World<I16F16> = e.world.clone();
    let base = w0.component_hashes();
    assert_eq!(
        base,
        w0.clone().component_hashes(),
        "a hash is a function of the state"
    );
    const EPS: I16F16 = I16F16::EPS;
    let changes: [(&str, Change); 8] = [
        (
            "particles",
            Box::new(|w| w.particles.x[3] = w.particles.x[3].add(EPS)),
        ),
        (
            "particles",
            Box::new(|w| w.particles.temp[0] = w.particles.temp[0].add(EPS)),
        ),
        ("particles", Box::new(|w| w.next_particle_id += 1)),
        (
            "vortices",
            Box::new(|w| w.vortices.v_r[0] = w.vortices.v_r[0].add(EPS)),
        ),
        ("vortices", Box::new(|w| w.next_vortex_id += 1)),
        (
            "fuel",
            Box::new(|w| w.fuels[0].temp[2] = w.fuels[0].temp[2].add(EPS)),
        ),
        (
            "rng",
            Box::new(|w| {
                w.birth_rng.bits();
            }),
        ),
        (
            "rng",
            Box::new(|w| {
                w.fuel_rngs[0].bits();
            }),
        ),
    ];
    for (part, change) in changes {
        let mut w = w0.clone();
        change(&mut w);
        assert_eq!(parted(&base, &w.component_hashes()), [part]);
        assert_ne!(w.hash(), w0.hash(), "{part}: the state hash covers it too");
    }
}

fn run(scene: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec!["run", scene.to_str().unwrap(), "--quiet", "--out"];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    let o = kaen(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn hash_expect_passes_the_right_hash_and_fails_any_other() {
    let scene = "experiments/campfire.toml";
    let o = kaen(&["hash", scene, "--steps", "3"]);
    let h = String::from_utf8(o.stdout).unwrap().trim().to_string();
    assert_eq!(h.len(), 16);
    let ok = kaen(&["hash", scene, "--steps", "3", "--expect", &h.to_uppercase()]);
    assert_eq!(ok.status.code(), Some(0));
    // One bit off: exit status 1 and one line with both hashes.
    let v = u64::from_str_radix(&h, 16).unwrap() ^ 1;
    let wrong = format!("{v:016x}");
    let bad = kaen(&["hash", scene, "--steps", "3", "--expect", &wrong]);
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8(bad.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(&h) && err.contains(&wrong), "{err}");
    // Not a hash: bad input, exit status 2, before anything runs.
    for s in ["", "123", "0123456789abcdeg", "0123456789abcdef0"] {
        let o = kaen(&["hash", scene, "--expect", s]);
        assert_eq!(o.status.code(), Some(2), "{s:?}");
        let err = String::from_utf8(o.stderr).unwrap();
        assert!(
            err.contains("--expect") && err.lines().count() == 1,
            "{err}"
        );
    }
}

#[test]
fn diff_finds_the_first_step_and_the_parts_where_runs_part() {
    let d = tmp("diff");
    // The board scene at 40 steps, twice, then with another seed, then shorter.
    let scene = PathBuf::from("experiments/board.toml");
    let (a, b, c, short) = (d.join("a"), d.join("b"), d.join("c"), d.join("short"));
    run(&scene, &a, &["--steps", "40"]);
    run(&scene, &b, &["--steps", "40"]);
    run(&scene, &c, &["--steps", "40", "--seed", "77"]);
    run(&scene, &short, &["--steps", "25"]);
    let same = kaen(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    assert_eq!(same.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&same.stdout).starts_with("identical: 40 steps"));

    // Another seed: the random streams part at step 1 (vortex births and the sources
    // draw from them), and the report names them and the statistics that differ.
    let other = kaen(&["diff", a.to_str().unwrap(), c.to_str().unwrap()]);
    assert_eq!(other.status.code(), Some(1));
    let out = String::from_utf8_lossy(&other.stdout).into_owned();
    let step = first_differing_step(&a, &c);
    assert!(
        out.starts_with(&format!("the runs differ from step {step};")),
        "{out}"
    );
    assert!(out.contains("rng"), "{out}");
    assert!(out.lines().count() > 1, "the statistics that differ: {out}");

    let cut = kaen(&["diff", a.to_str().unwrap(), short.to_str().unwrap()]);
    assert_eq!(cut.status.code(), Some(1));
    let out = String::from_utf8_lossy(&cut.stdout).into_owned();
    assert!(
        out.starts_with("the runs differ from step 26:") && out.contains("ends after 25 rows"),
        "{out}"
    );

    // Not a run: one line, exit status 2.
    let none = kaen(&[
        "diff",
        a.to_str().unwrap(),
        d.join("nothing").to_str().unwrap(),
    ]);
    assert_eq!(none.status.code(), Some(2));
    let err = String::from_utf8_lossy(&none.stderr).into_owned();
    assert!(
        err.contains("nothing/stats.csv") && err.lines().count() == 1,
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// The first step at which two runs' stats.csv hash columns differ, read directly.
fn first_differing_step(a: &Path, b: &Path) -> String {
    let read = |p: &Path| std::fs::read_to_string(p.join("stats.csv")).unwrap();
    let (ta, tb) = (read(a), read(b));
    let pairs = ta.lines().zip(tb.lines()).skip(1);
    let (ra, _) = pairs.clone().find(|(x, y)| x != y).unwrap();
    ra.split(',').next().unwrap().to_string()
}
