//! Checkpoints and `kaen resume` (docs/outputs.md, "checkpoints/"): the world written to a
//! tape and read back is the same world; a run resumed from any of its checkpoints ends
//! with the same hash and the same CSVs, byte for byte, as one never stopped, in every
//! number format, on a scene with fuel and moving bodies; a checkpoint of another scene,
//! of other rules, of another format or damaged is refused with one line.

mod common;

use common::{engine, experiment};
use kaen::hash::StateHasher;
use kaen::num::{Real, I16F16, I24F8, I32F32, I48F16};
use kaen::state::World;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

/// Board (fuel that spreads fire) and a box on a path, `steps` steps, without frames.
fn fire_and_bodies(steps: u64) -> String {
    let s = experiment("board");
    let s = &s[..s.find("[render]").unwrap()];
    let s = s.replace("steps = 600", &format!("steps = {steps}"));
    s + "[[obstacle]]\nshape = \"box\"\nx_min = 2.0\ny_min = 1.5\nx_max = 2.6\ny_max = 1.8\n\
         path = [\n  { time = 0.0, x = 1.0, y = 1.6 },\n  { time = 1.2, x = 4.0, y = 2.0 },\n]\n\
         [[source]]\nshape = \"point\"\nx = 3.0\ny = 0.8\njitter = 0.3\nrate = 6\nT0 = 1.0\n"
}

/// The same for I24F8, whose step is 2^-8: a quarter-second step and cells, constants it
/// holds, and a stable eq. (14).
fn fire_and_bodies_coarse(steps: u64) -> String {
    let mut s = fire_and_bodies(steps);
    for (a, b) in [
        ("dt = 0.02", "dt = 0.25"),
        ("beta = 0.000244140625", "beta = 0.00390625"),
        ("cell = 0.05", "cell = 0.25"),
        ("y_max = 0.5\n", "y_max = 0.65\n"),
        ("C_s = 0.0012", "C_s = 0.0625"),
        ("h = 0.002 ", "h = 0.015625 "),
        ("lambda = 0.01 ", "lambda = 0.015625 "),
        ("D = 0.1", "D = 0.25"),
        ("x_max = 0.7, y_max = 0.5", "x_max = 0.75, y_max = 0.65"),
    ] {
        assert!(s.contains(a), "{a}");
        s = s.replacen(a, b, 1);
    }
    s
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-ckpt-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn kaen(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

fn ok(args: &[&str]) -> Output {
    let o = kaen(args);
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn read(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The CSVs a run wrote, by name.
fn csvs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "csv"))
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                read(&e.path()),
            )
        })
        .collect();
    v.sort();
    v
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&dir.join("summary.json"))).unwrap()
}

/// The tape is the hashed bytes, and reading it back gives the world again; every cut of
/// it, and every damaged length, is an error (never a panic).
fn tape_round_trip<N: Real>(src: &str, steps: u64) {
    let mut e = engine::<N>(src);
    for _ in 0..steps {
        e.step();
    }
    let w = &e.world;
    assert!(!w.particles.is_empty() && !w.vortices.is_empty() && !w.fuels.is_empty());
    let tape = w.to_tape();
    let mut h = StateHasher::new();
    h.write_bytes(&tape);
    assert_eq!(
        h.finish(),
        w.hash(),
        "{}: the tape is what the hash digests",
        N::NAME
    );
    let back = World::from_tape(&tape, &e.params).unwrap();
    assert_eq!(back.hash(), w.hash(), "{}", N::NAME);
    assert_eq!(back.to_tape(), tape);
    assert_eq!(back.particles.x, w.particles.x);
    assert_eq!(back.vortices.phase, w.vortices.phase);
    assert_eq!(back.fuels[0].fuel, w.fuels[0].fuel);
    for cut in (0..tape.len()).step_by(tape.len() / 97 + 1) {
        assert!(
            World::from_tape(&tape[..cut], &e.params).is_err(),
            "cut {cut}"
        );
    }
    let mut longer = tape.clone();
    longer.push(0);
    assert!(World::from_tape(&longer, &e.params).is_err());
    // The particle count (after step and the two id counters) claims more than there is.
    let mut lie = tape.clone();
    lie[24..32].copy_from_slice(&u64::MAX.to_le_bytes());
    assert!(World::from_tape(&lie, &e.params).is_err());
}

#[test]
fn the_tape_is_the_hashed_state_and_reads_back() {
    let src = fire_and_bodies(40);
    tape_round_trip::<I16F16>(&src, 40);
    tape_round_trip::<I32F32>(&src, 40);
    tape_round_trip::<I48F16>(&src, 40);
    tape_round_trip::<f64>(&src, 40);
    tape_round_trip::<I24F8>(&fire_and_bodies_coarse(40), 40);
}

/// Runs `src` once straight through and once with checkpoints every `k` steps, then
/// resumes a copy of the checkpointed run from each of its checkpoints: each ends with the
/// straight run's hash and CSVs.
fn resumes_to_the_same_bytes(tag: &str, src: &str, numeric: &str, k: u64) {
    let d = tmp(tag);
    let scene = d.join("scene.toml");
    std::fs::write(&scene, src).unwrap();
    let s = scene.to_str().unwrap();
    let straight = d.join("straight");
    let q = ["--quiet", "--numeric", numeric];
    ok(&[&["run", s, "--out", straight.to_str().unwrap()], &q[..]].concat());
    let ck = d.join("ck");
    let every = k.to_string();
    let args = [
        "run",
        s,
        "--out",
        ck.to_str().unwrap(),
        "--checkpoint-every",
        &every,
    ];
    ok(&[&args[..], &q[..]].concat());
    let want = summary(&straight)["final_hash"].clone();
    assert_eq!(summary(&ck)["final_hash"], want);
    let steps: Vec<u64> = summary(&ck)["checkpoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    let total = summary(&straight)["steps"].as_u64().unwrap();
    assert_eq!(steps, (1..=total / k).map(|i| i * k).collect::<Vec<_>>());
    for &from in &steps {
        let copy = d.join(format!("from{from}"));
        copy_dir(&ck, &copy);
        let o = ok(&[
            "resume",
            copy.to_str().unwrap(),
            "--from",
            &from.to_string(),
            "--quiet",
        ]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains(&format!("resumed at step {from}")), "{out}");
        let sum = summary(&copy);
        assert_eq!(sum["final_hash"], want, "{tag}: from {from}");
        assert_eq!(sum["resumed_from"], from);
        assert_eq!(csvs(&copy), csvs(&straight), "{tag}: from {from}: the CSVs");
    }
    let _ = std::fs::remove_dir_all(&d);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn resumed_runs_match_in_every_format() {
    let src = fire_and_bodies(48);
    for numeric in ["I16F16", "I32F32", "I48F16", "f64"] {
        resumes_to_the_same_bytes(numeric, &src, numeric, 16);
    }
    resumes_to_the_same_bytes("I24F8", &fire_and_bodies_coarse(48), "I24F8", 16);
}

#[test]
fn resumed_runs_match_for_several_intervals() {
    let src = fire_and_bodies(45);
    for k in [1, 7, 45] {
        resumes_to_the_same_bytes(&format!("k{k}"), &src, "I16F16", k);
    }
}

/// `kaen run SCENE --out OUT --checkpoint-every K --quiet`, which must succeed.
fn run_checkpointed(scene: &str, out: &str, k: u64) {
    let every = k.to_string();
    ok(&[
        "run",
        scene,
        "--out",
        out,
        "--checkpoint-every",
        &every,
        "--quiet",
    ]);
}

/// With frames: the PNGs and the GIF (made again from the frames before the checkpoint)
/// are the same bytes; and `--steps` extends a finished run to what a longer run writes.
#[test]
fn frames_and_gif_resume_and_steps_extend_a_run() {
    let d = tmp("frames");
    let mut src = experiment("board").replace("steps = 600", "steps = 60");
    src = src.replace("every = 30", "every = 20");
    let scene = d.join("board.toml");
    std::fs::write(&scene, &src).unwrap();
    let s = scene.to_str().unwrap();
    let long = d.join("long");
    ok(&[
        "run",
        s,
        "--steps",
        "90",
        "--out",
        long.to_str().unwrap(),
        "--quiet",
    ]);
    let ck = d.join("ck");
    let ck_s = ck.to_str().unwrap();
    run_checkpointed(s, ck_s, 25);
    // Resumed from 25 to the scene's 60 steps, then extended to 90 from the checkpoint at 50.
    ok(&["resume", ck_s, "--from", "25", "--quiet"]);
    ok(&["resume", ck_s, "--from", "50", "--steps", "90", "--quiet"]);
    assert_eq!(summary(&ck)["final_hash"], summary(&long)["final_hash"]);
    assert_eq!(csvs(&ck), csvs(&long));
    assert_eq!(
        read(&ck.join("animation.gif")),
        read(&long.join("animation.gif"))
    );
    for step in [20, 40, 60, 80] {
        let f = format!("frames/{step:05}.png");
        assert_eq!(read(&ck.join(&f)), read(&long.join(&f)), "{f}");
    }
    assert_eq!(summary(&ck)["frames"], summary(&long)["frames"]);
    let _ = std::fs::remove_dir_all(&d);
}

/// A run resumed from a checkpoint after its last frame draws no frame of its own, yet its
/// plots/ridge_profile.png (figure 7, from the last frame) is the straight run's, byte for
/// byte: the profile is in the checkpoint.
#[test]
fn the_ridge_profile_survives_a_resume_after_the_last_frame() {
    let d = tmp("profile");
    let src = experiment("board")
        .replace("steps = 600", "steps = 45")
        .replace("every = 30", "every = 20\nprofile = true");
    let scene = d.join("board.toml");
    std::fs::write(&scene, &src).unwrap();
    let s = scene.to_str().unwrap();
    let (straight, ck) = (d.join("straight"), d.join("ck"));
    ok(&["run", s, "--out", straight.to_str().unwrap(), "--quiet"]);
    let ck_s = ck.to_str().unwrap();
    run_checkpointed(s, ck_s, 42);
    let plot = "plots/ridge_profile.png";
    let want = read(&straight.join(plot));
    assert!(!want.is_empty());
    // Frames at 20 and 40; resuming from 42 removes the plots the first run drew after it.
    ok(&["resume", ck_s, "--from", "42", "--quiet"]);
    assert_eq!(summary(&ck)["final_hash"], summary(&straight)["final_hash"]);
    assert!(ck.join(plot).exists(), "the resumed run drew no {plot}");
    assert_eq!(read(&ck.join(plot)), want, "{plot}");
    let _ = std::fs::remove_dir_all(&d);
}

/// One line on stderr, exit status 2, naming the checkpoint and the reason.
fn refused(args: &[&str], words: &str) {
    let o = kaen(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(words), "want `{words}`: {err}");
}

/// A checkpoint with its header edited by `edit` and its digest made good again (what a
/// checkpoint of another binary or scene looks like).
fn rewrite_header(path: &Path, edit: impl Fn(&mut serde_json::Value)) {
    let b = read(path);
    let n = u64::from_le_bytes(b[14..22].try_into().unwrap()) as usize;
    let mut header: serde_json::Value = serde_json::from_slice(&b[22..22 + n]).unwrap();
    edit(&mut header);
    let json = serde_json::to_vec(&header).unwrap();
    let mut out = b[..14].to_vec();
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&b[22 + n..b.len() - 8]);
    let mut h = StateHasher::new();
    h.write_bytes(&out);
    out.extend_from_slice(&h.finish().to_le_bytes());
    std::fs::write(path, out).unwrap();
}

#[test]
fn foreign_and_damaged_checkpoints_are_refused() {
    let d = tmp("refuse");
    let scene = d.join("scene.toml");
    std::fs::write(&scene, fire_and_bodies(20)).unwrap();
    let s = scene.to_str().unwrap();
    let (a, b) = (d.join("a"), d.join("b"));
    let (a_s, b_s) = (a.to_str().unwrap(), b.to_str().unwrap());
    ok(&[
        "run",
        s,
        "--out",
        a_s,
        "--checkpoint-every",
        "10",
        "--quiet",
    ]);
    ok(&[
        "run",
        s,
        "--out",
        b_s,
        "--checkpoint-every",
        "10",
        "--quiet",
        "--seed",
        "9",
    ]);
    let a10 = a.join("checkpoints/step_00000010.ckpt");
    let good = read(&a10);
    // Another scene's checkpoint in this run's folder (here: another seed): refused.
    std::fs::copy(b.join("checkpoints/step_00000010.ckpt"), &a10).unwrap();
    refused(
        &["resume", a_s, "--from", "10"],
        "was written for another scene",
    );
    // A header that is not one.
    std::fs::write(&a10, &good).unwrap();
    rewrite_header(&a10, |h| h["step"] = "ten".into());
    refused(&["resume", a_s, "--from", "10"], "header kaen cannot read");
    // Other rules.
    std::fs::write(&a10, &good).unwrap();
    rewrite_header(&a10, |h| h["rules_hash"] = "0123456789abcdef".into());
    refused(
        &["resume", a_s, "--from", "10"],
        "rules hash 0123456789abcdef",
    );
    // Another layout version.
    let mut v = good.clone();
    v[10] = 9;
    std::fs::write(&a10, &v).unwrap();
    refused(&["resume", a_s, "--from", "10"], "format 9");
    // A flipped byte in the state.
    let mut v = good.clone();
    let at = v.len() - 100;
    v[at] ^= 1;
    std::fs::write(&a10, &v).unwrap();
    refused(&["resume", a_s, "--from", "10"], "damaged");
    // Not there; not a kaen folder; no checkpoints.
    std::fs::write(&a10, &good).unwrap();
    refused(
        &["resume", a_s, "--from", "15"],
        "no checkpoint at step 15 (it has 10, 20)",
    );
    refused(
        &["resume", d.to_str().unwrap()],
        "is not a folder kaen wrote",
    );
    let plain = d.join("plain");
    ok(&["run", s, "--out", plain.to_str().unwrap(), "--quiet"]);
    refused(&["resume", plain.to_str().unwrap()], "has no checkpoints");
    refused(
        &["resume", a_s, "--from", "20", "--steps", "15"],
        "before the checkpoint's step 20",
    );
    // A folder named like a checkpoint is not one; later checkpoints are kept when the
    // resume is refused.
    std::fs::create_dir(a.join("checkpoints/step_00000015.ckpt")).unwrap();
    refused(
        &["resume", a_s, "--from", "15"],
        "no checkpoint at step 15 (it has 10, 20)",
    );
    // A CSV shorter than at the checkpoint: refused before anything is cut.
    let stats = a.join("stats.csv");
    let full = read(&stats);
    std::fs::write(&stats, &full[..100]).unwrap();
    refused(&["resume", a_s, "--from", "10"], "is shorter");
    assert!(a.join("checkpoints/step_00000020.ckpt").is_file());
    assert!(
        a.join("summary.json").is_file(),
        "a refused resume removed the summary"
    );
    std::fs::write(&stats, &full).unwrap();
    // The good checkpoint still resumes after all that.
    ok(&["resume", a_s, "--from", "10", "--quiet"]);
    assert_eq!(summary(&a)["final_hash"], summary(&plain)["final_hash"]);
    let _ = std::fs::remove_dir_all(&d);
}

/// A long run of fire_and_bodies with checkpoints every 5 steps, started into `out` and
/// waited for until its partial folder holds two checkpoints; and the same scene run
/// straight through. (folder, scene path, straight, out, the running child, its partial)
fn checkpointing_run(
    tag: &str,
) -> (
    PathBuf,
    String,
    PathBuf,
    PathBuf,
    std::process::Child,
    PathBuf,
) {
    let d = tmp(tag);
    let scene = d.join("scene.toml");
    std::fs::write(&scene, fire_and_bodies(2000)).unwrap();
    let s = scene.to_string_lossy().into_owned();
    let straight = d.join("straight");
    ok(&["run", &s, "--out", straight.to_str().unwrap(), "--quiet"]);
    let out = d.join("out");
    let child = Command::new(BIN)
        .args(["run", &s, "--quiet", "--checkpoint-every", "5", "--out"])
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let partial = d.join(format!("out.partial-{}", child.id()));
    let start = std::time::Instant::now();
    while kaen::run::checkpoint::list(&partial).len() < 2 {
        assert!(start.elapsed().as_secs() < 120, "no checkpoint written");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    (d, s, straight, out, child, partial)
}

/// Ends every CSV directly in `dir` with the start of a row and no newline, as a write cut
/// short by SIGKILL leaves it (Linux may end a write at a page boundary).
fn tear_every_csv(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "csv") {
            let mut f = std::fs::OpenOptions::new().append(true).open(&p).unwrap();
            std::io::Write::write_all(&mut f, b"999999,0.12").unwrap();
        }
    }
}

/// A run killed by SIGKILL leaves its partial folder with checkpoints: the next run into
/// the same place keeps it (and says so), and `kaen resume` of it, torn last rows and all,
/// finishes the run and moves it into place, with the bytes of a run never stopped.
#[test]
fn a_killed_run_resumes_from_its_partial_folder() {
    let (d, s, straight, out, child, partial) = checkpointing_run("killed");
    let s = s.as_str();
    // While the run goes on, its folder is not resumed.
    refused(
        &["resume", partial.to_str().unwrap()],
        "is still writing it",
    );
    let mut child = child;
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.exists(), "the killed run published its folder");
    // A copy under another name, of a process that has ended: resumed, then moved into
    // place (its target is free).
    let (copy, target) = (d.join("out2.partial-999999999"), d.join("out2"));
    copy_dir(&partial, &copy);
    tear_every_csv(&copy);
    let o = ok(&["resume", copy.to_str().unwrap(), "--quiet"]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains(&format!("outputs in {}", target.display())),
        "{said}"
    );
    assert!(!copy.exists(), "the partial folder was moved into place");
    assert_eq!(
        summary(&target)["final_hash"],
        summary(&straight)["final_hash"]
    );
    assert_eq!(csvs(&target), csvs(&straight));
    // Another run into the same place keeps the resumable folder; resumed, it then stays
    // where it is rather than replace that newer run.
    let o = ok(&[
        "run",
        s,
        "--steps",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("kept") && err.contains("kaen resume"), "{err}");
    assert!(partial.is_dir());
    let newer = read(&out.join("stats.csv"));
    let o = ok(&["resume", partial.to_str().unwrap(), "--quiet"]);
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains(&format!("outputs in {}", partial.display())),
        "{said}"
    );
    assert_eq!(
        read(&out.join("stats.csv")),
        newer,
        "the newer run was replaced"
    );
    assert_eq!(csvs(&partial), csvs(&straight));
    let _ = std::fs::remove_dir_all(&d);
}

/// A run stopped by SIGINT is published with `"interrupted": true`; `kaen resume` of that
/// folder finishes it, to the bytes of a run never stopped.
#[test]
fn an_interrupted_run_resumes_in_place() {
    let (d, _, straight, out, mut child, _) = checkpointing_run("sigint");
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    assert_eq!(child.wait().unwrap().code(), Some(130));
    assert_eq!(summary(&out)["interrupted"], true);
    let o = ok(&["resume", out.to_str().unwrap(), "--quiet"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("finished at step 2000"));
    assert_eq!(summary(&out)["interrupted"], false);
    assert_eq!(
        summary(&out)["final_hash"],
        summary(&straight)["final_hash"]
    );
    assert_eq!(csvs(&out), csvs(&straight));
    let _ = std::fs::remove_dir_all(&d);
}
