//! A run stopped from outside (README "Interrupted runs"): SIGINT and SIGTERM stop it at the
//! end of a step with whole outputs in the final folder, summary.json saying
//! `"interrupted": true` and the last step, exit status 130 or 143; after SIGKILL every CSV
//! in the partial folder holds whole rows up to the last step written, followed at most by
//! a torn row (Linux may cut a write short at a page boundary on SIGKILL), and the next run
//! into the same place removes the leftovers.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_kaen");

/// A scene that would run for a long time: a busy source and traces, so each step writes
/// rows to every CSV.
const LONG: &str = "name = \"long\"\nsteps = 10000000\ndt = 0.02\nseed = 5\n[domain]\nwidth = 4.0\nheight = 4.0\n[vortices.random]\nrate = 30.0\nradius_min = 0.05\nradius_max = 0.5\nv_max_min = 0.2\nv_max_max = 0.8\ngrowth_time = 0.1\ndecay_speed = 0.3\ndeath_speed = 0.05\n[particles]\nalpha = 0.95\nbeta = 0.01\nD = 0.1\nH = 20.0\nflame_death_temp = 0.3\nflame_lifetime = 2.0\n[[source]]\nshape = \"point\"\nx = 2.0\ny = 1.0\njitter = 0.05\nrate = 40\nT0 = 1.0\n[output]\ntrace_particles = [0, 3, 7]\ntrace_vortices = \"all\"\n";

fn tmp(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-int-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Starts `kaen run` on the long scene into `dir/out`.
fn start(dir: &Path) -> Child {
    let scene = dir.join("long.toml");
    std::fs::write(&scene, LONG).unwrap();
    Command::new(BIN)
        .args(["run", scene.to_str().unwrap(), "--quiet", "--out"])
        .arg(dir.join("out"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Waits until the run's partial folder holds `rows` rows of stats.csv.
fn wait_for_rows(dir: &Path, child: &Child, rows: usize) -> PathBuf {
    let partial = dir.join(format!("out.partial-{}", child.id()));
    let start = Instant::now();
    loop {
        let text = std::fs::read_to_string(partial.join("stats.csv")).unwrap_or_default();
        if text.lines().count() > rows {
            return partial;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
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
/// Returns stats.csv's whole rows.
fn whole_rows(dir: &Path, killed: bool) -> usize {
    let mut stats_rows = 0;
    let mut seen = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "csv") {
            continue;
        }
        seen += 1;
        let text = std::fs::read_to_string(&p).unwrap();
        let text = common::whole_part(&p, &text, killed);
        let mut lines = text.lines();
        let fields = lines.next().unwrap().split(',').count();
        let mut n = 0;
        for (i, l) in lines.enumerate() {
            assert_eq!(
                l.split(',').count(),
                fields,
                "{} line {}",
                p.display(),
                i + 2
            );
            n += 1;
        }
        if p.file_name().unwrap() == "stats.csv" {
            stats_rows = n;
        }
    }
    assert!(seen >= 5, "{seen} CSV files in {}", dir.display());
    stats_rows
}

fn stopped_by(sig: &str, status: i32) {
    let d = tmp(&sig[1..]);
    let child = start(&d);
    wait_for_rows(&d, &child, 5);
    signal(&child, sig);
    let o = child.wait_with_output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(status), "{out}");
    assert!(out.contains("interrupted after step"), "{out}");
    let final_dir = d.join("out");
    let rows = whole_rows(&final_dir, false);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(final_dir.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["interrupted"], true);
    assert_eq!(summary["last_step"].as_u64(), Some(rows as u64));
    assert_eq!(summary["steps"].as_u64(), Some(10_000_000));
    // The last row's hash is the final hash of the summary.
    let stats = std::fs::read_to_string(final_dir.join("stats.csv")).unwrap();
    let last = stats.lines().last().unwrap().split(',').nth(28).unwrap();
    assert_eq!(summary["final_hash"].as_str(), Some(last));
    // No partial folder is left.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn sigint_stops_the_run_at_a_step_with_whole_outputs() {
    stopped_by("-INT", 130);
}

#[test]
fn sigterm_stops_the_run_at_a_step_with_whole_outputs() {
    stopped_by("-TERM", 143);
}

#[test]
fn after_sigkill_every_csv_holds_whole_rows_then_at_most_a_torn_one() {
    let d = tmp("kill");
    for rows in [3, 40, 200] {
        let mut child = start(&d);
        let partial = wait_for_rows(&d, &child, rows);
        signal(&child, "-KILL");
        let _ = child.wait();
        assert!(whole_rows(&partial, true) >= rows);
    }
    // The next run into the same place removes the leftovers of the killed ones.
    let child = start(&d);
    wait_for_rows(&d, &child, 1);
    signal(&child, "-INT");
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130));
    let partials = std::fs::read_dir(&d)
        .unwrap()
        .filter(|e| {
            let name = e.as_ref().unwrap().file_name();
            name.to_string_lossy().contains(".partial-")
        })
        .count();
    assert_eq!(partials, 0);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("removed"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}
