//! `kaen run` killed at random steps (issue 14 item 8), SIGINT and SIGKILL, and what is left
//! (README "Interrupted runs", docs/outputs.md):
//!
//! - after SIGINT: exit status 130, the outputs in the final folder as for a finished run
//!   (every CSV whole rows, stats.csv one row per step 1..=last_step, summary.json with
//!   `"interrupted": true`, `last_step` and the last row's hash, frames and the GIF whole),
//!   no partial folder left;
//! - after SIGKILL: the final folder untouched (absent, or the earlier run as it was), every
//!   CSV of the partial folder whole rows up to the last step written, then at most a torn
//!   row (Linux may end a write at a page boundary on SIGKILL); the next run into the same place
//!   succeeds and removes the partial folders of the killed runs;
//! - a run killed either way and run again into the same `--out` writes the same stats.csv,
//!   byte for byte, as a run never interrupted.
//!
//! The moments are drawn from a fixed seed (ChaCha8): a number of rows of stats.csv to wait
//! for, then a pause of up to 25 ms, so the signal lands anywhere in a step.

mod common;

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

/// A scene that runs until stopped (`--steps` shortens it), with every kind of CSV (stats,
/// saturations, radius, fuel, both traces) and frames.
const SCENE: &str = r#"name = "kill"
steps = 10000000
dt = 0.02
seed = 5
[domain]
width = 4.0
height = 4.0
[vortices.random]
rate = 30.0
radius_min = 0.05
radius_max = 0.5
v_max_min = 0.2
v_max_max = 0.8
growth_time = 0.1
decay_speed = 0.3
death_speed = 0.05
[particles]
alpha = 0.95
beta = 0.000244140625
D = 0.1
H = 20.0
flame_death_temp = 0.3
flame_lifetime = 2.0
[[source]]
shape = "point"
x = 2.0
y = 1.0
jitter = 0.05
rate = 30
T0 = 1.0
[[fuel]]
cell = 0.1
x_min = 0.5
x_max = 1.5
y_min = 0.3
y_max = 0.5
fuel = 50
ignition = 0.5
C_s = 0.001
h = 0.001220703125
lambda = 0.005
c_v = 1.0
hot = { x_min = 0.5, y_min = 0.3, x_max = 0.7, y_max = 0.5, temp = 1.0 }
[output]
trace_particles = [0, 3, 7]
trace_vortices = "all"
fuel_every = 5
[render]
every = 40
width = 64
gif = true
"#;

/// The seed of the moments.
const SEED: u64 = 0x6b69_6c6c_0014_0008;

struct Moments(ChaCha8Rng);

impl Moments {
    fn new(salt: u64) -> Moments {
        Moments(ChaCha8Rng::seed_from_u64(SEED ^ salt))
    }
    /// In lo..=hi.
    fn between(&mut self, lo: u64, hi: u64) -> u64 {
        lo + self.0.next_u64() % (hi - lo + 1)
    }
}

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-kill-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("kill.toml"), SCENE).unwrap();
    d
}

/// Starts `kaen run` on the scene into `out` (`steps`: shortened).
fn start(dir: &Path, out: &Path, steps: Option<u64>) -> Child {
    let mut c = Command::new(BIN);
    c.args([
        "run",
        dir.join("kill.toml").to_str().unwrap(),
        "--quiet",
        "--out",
    ])
    .arg(out);
    if let Some(n) = steps {
        c.args(["--steps", &n.to_string()]);
    }
    c.stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// Runs to the end; returns stderr.
fn run_to_end(dir: &Path, out: &Path, steps: u64) -> String {
    let o = start(dir, out, Some(steps)).wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    err
}

/// The run's partial folder.
fn partial_of(out: &Path, child: &Child) -> PathBuf {
    let name = out.file_name().unwrap().to_string_lossy();
    out.with_file_name(format!("{name}.partial-{}", child.id()))
}

/// Waits until the run's stats.csv holds `rows` rows, then `pause` more.
fn wait_for_rows(out: &Path, child: &mut Child, rows: u64, pause: Duration) {
    let stats = partial_of(out, child).join("stats.csv");
    let start = Instant::now();
    loop {
        let text = std::fs::read(&stats).unwrap_or_default();
        if text.iter().filter(|&&b| b == b'\n').count() as u64 > rows {
            break;
        }
        if let Some(s) = child.try_wait().unwrap() {
            let mut err = String::new();
            if let Some(mut e) = child.stderr.take() {
                let _ = std::io::Read::read_to_string(&mut e, &mut err);
            }
            panic!("the run ended ({s}) before {rows} rows: {err}");
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no {rows} rows in 2 minutes"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(pause);
}

fn signal(child: &Child, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

/// Every CSV in `dir` holds whole rows: every row as many fields as the header, and a final
/// newline, except that after SIGKILL (`killed`) a torn last row may follow the whole ones.
/// Returns the whole rows of each file by name.
fn whole_rows(dir: &Path, killed: bool) -> BTreeMap<String, Vec<String>> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "csv") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let text = common::whole_part(&p, &text, killed);
        let mut lines = text.lines();
        let fields = lines.next().unwrap().split(',').count();
        let rows: Vec<String> = lines.map(str::to_string).collect();
        for (i, l) in rows.iter().enumerate() {
            assert_eq!(
                l.split(',').count(),
                fields,
                "{} line {}: {l}",
                p.display(),
                i + 2
            );
        }
        out.insert(p.file_name().unwrap().to_string_lossy().into_owned(), rows);
    }
    for want in [
        "stats.csv",
        "saturations.csv",
        "radius.csv",
        "fuel.csv",
        "trace_particles.csv",
        "trace_vortices.csv",
    ] {
        assert!(out.contains_key(want), "no {want} in {}", dir.display());
    }
    out
}

/// The steps of stats.csv: 1, 2, ..., one row each.
fn stats_steps(rows: &[String]) -> u64 {
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(
            r.split(',').next(),
            Some((i + 1).to_string().as_str()),
            "{r}"
        );
    }
    rows.len() as u64
}

/// Every other CSV's steps (its first column) are steps the run did.
fn no_row_beyond(files: &BTreeMap<String, Vec<String>>, last: u64) {
    for (name, rows) in files {
        for r in rows {
            let step: u64 = r.split(',').next().unwrap().parse().unwrap();
            assert!(
                step <= last,
                "{name}: a row of step {step} after step {last}"
            );
        }
    }
}

fn partials(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-"))
        .collect()
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut m = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                todo.push(p);
            } else {
                m.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    m
}

/// Frames every `render.every` = 40 steps to the last, each ending with PNG's IEND chunk,
/// and the GIF (once there is a frame) with its trailer.
fn pictures_whole(dir: &Path, last: u64) {
    let iend = [0, 0, 0, 0, b'I', b'E', b'N', b'D', 0xAE, 0x42, 0x60, 0x82];
    let mut frames = 0;
    for e in std::fs::read_dir(dir.join("frames")).unwrap() {
        let p = e.unwrap().path();
        let b = std::fs::read(&p).unwrap();
        assert!(b.ends_with(&iend), "{} is cut short", p.display());
        frames += 1;
    }
    assert_eq!(
        frames,
        last / 40,
        "frames in {} after step {last}",
        dir.display()
    );
    if frames > 0 {
        let gif = std::fs::read(dir.join("animation.gif")).unwrap();
        assert_eq!(gif.last(), Some(&0x3B), "animation.gif has no trailer");
    }
}

/// What SIGINT leaves: exit 130, the final folder complete to its last step, no partial.
fn check_interrupted(dir: &Path, out: &Path, o: &std::process::Output) -> u64 {
    let say = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{say}{err}");
    assert!(say.contains("interrupted after step"), "{say}");
    let files = whole_rows(out, false);
    let last = stats_steps(&files["stats.csv"]);
    no_row_beyond(&files, last);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["interrupted"], true);
    assert_eq!(summary["last_step"].as_u64(), Some(last));
    let hash = files["stats.csv"]
        .last()
        .unwrap()
        .split(',')
        .nth(28)
        .unwrap();
    assert_eq!(summary["final_hash"].as_str(), Some(hash));
    pictures_whole(out, last);
    assert!(partials(dir).is_empty(), "{:?}", partials(dir));
    last
}

#[test]
fn sigint_at_random_steps_leaves_whole_outputs_in_the_final_folder() {
    let d = tmp("int");
    let mut m = Moments::new(1);
    for k in 0..4 {
        let out = d.join(format!("out{k}"));
        let rows = m.between(1, 60);
        let pause = Duration::from_millis(m.between(0, 25));
        let mut child = start(&d, &out, None);
        wait_for_rows(&out, &mut child, rows, pause);
        signal(&child, "-INT");
        let o = child.wait_with_output().unwrap();
        let last = check_interrupted(&d, &out, &o);
        assert!(last >= rows, "stopped at {last}, before {rows}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sigkill_at_random_steps_leaves_whole_rows_and_the_final_folder_untouched() {
    let d = tmp("kill");
    let mut m = Moments::new(2);
    let out = d.join("out");
    // Killed before any run finished there: no final folder.
    let mut child = start(&d, &out, None);
    wait_for_rows(
        &out,
        &mut child,
        m.between(1, 40),
        Duration::from_millis(m.between(0, 25)),
    );
    signal(&child, "-KILL");
    let _ = child.wait();
    assert!(!out.exists(), "a killed run left {}", out.display());
    // Over an earlier finished run (which removes the partial folder of the killed one):
    // that run stays as it was.
    let err = run_to_end(&d, &out, 30);
    assert!(partials(&d).is_empty() && err.contains("removed"), "{err}");
    let before = snapshot(&out);
    for _ in 0..4 {
        let rows = m.between(1, 80);
        let mut child = start(&d, &out, None);
        let partial = partial_of(&out, &child);
        wait_for_rows(
            &out,
            &mut child,
            rows,
            Duration::from_millis(m.between(0, 25)),
        );
        signal(&child, "-KILL");
        let status = child.wait().unwrap();
        assert_eq!(status.code(), None, "not killed: {status}");
        let files = whole_rows(&partial, true);
        let last = stats_steps(&files["stats.csv"]);
        assert!(last >= rows, "{last} rows after waiting for {rows}");
        no_row_beyond(&files, last);
        assert!(
            snapshot(&out) == before,
            "the killed run changed {}",
            out.display()
        );
        // Each run removed the folder of the one killed before it: only its own is left.
        let name = partial.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(partials(&d), vec![name]);
    }
    // The next run into the same place succeeds and removes the killed runs' folders.
    let err = run_to_end(&d, &out, 20);
    assert!(partials(&d).is_empty(), "{:?}", partials(&d));
    assert!(err.contains("removed"), "{err}");
    assert_eq!(stats_steps(&whole_rows(&out, false)["stats.csv"]), 20);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_run_killed_and_run_again_writes_the_stats_of_an_uninterrupted_run() {
    const STEPS: u64 = 240;
    let d = tmp("rerun");
    let mut m = Moments::new(3);
    let reference = d.join("reference");
    run_to_end(&d, &reference, STEPS);
    let want = std::fs::read(reference.join("stats.csv")).unwrap();
    assert_eq!(
        want.iter().filter(|&&b| b == b'\n').count() as u64,
        STEPS + 1
    );
    for (k, sig) in ["-KILL", "-INT", "-KILL", "-INT"].into_iter().enumerate() {
        let out = d.join(format!("out{k}"));
        let mut child = start(&d, &out, Some(STEPS));
        let rows = m.between(1, STEPS / 3);
        wait_for_rows(
            &out,
            &mut child,
            rows,
            Duration::from_millis(m.between(0, 25)),
        );
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        if sig == "-INT" {
            let last = check_interrupted(&d, &out, &o);
            assert!(last < STEPS);
        }
        run_to_end(&d, &out, STEPS);
        let got = std::fs::read(out.join("stats.csv")).unwrap();
        assert!(
            got == want,
            "after {sig} at row {rows} and a new run, stats.csv differs from the uninterrupted run's"
        );
        assert!(partials(&d).is_empty(), "{:?}", partials(&d));
    }
    let _ = std::fs::remove_dir_all(&d);
}
