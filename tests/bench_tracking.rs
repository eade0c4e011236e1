//! benches/track.sh and benches/compare.sh on fabricated data: criterion's result files
//! into history.csv rows, a record of history.csv into github-action-benchmark's and
//! Bencher's JSON, and the compare's threshold on instruction counts. No benchmark runs
//! and no time is asserted; the script runs under bash (skipped where there is none).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const HEADER: &str =
    "run,commit,date,mode,cpu,kernels,kaen_vector,threads,bench,value,unit,statistic,lower,upper";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn bash_missing() -> bool {
    let found = Command::new("bash").arg("-c").arg("true").output();
    if found.is_err() {
        kaen::skip::skipped("no bash");
    }
    found.is_err()
}

/// A fresh temporary folder of this test.
fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kaen-bench-tracking-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs a script of benches/ with `args`; `CARGO_TARGET_DIR` is the test's own folder, so
/// nothing of the real target/criterion is read.
fn script(name: &str, dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new("bash");
    c.arg(repo().join("benches").join(name))
        .args(args)
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", dir.join("target"))
        .env("KAEN_BIN", env!("CARGO_BIN_EXE_kaen"))
        .env_remove("KAEN_VECTOR");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn row(run: u32, commit: &str, bench: &str, value: &str, unit: &str, stat: &str) -> String {
    let (lo, hi) = if unit == "ns" {
        ("1000", "3000")
    } else {
        ("", "")
    };
    let (kernels, vector, threads) = if unit == "ns" {
        ("avx512", "", "2")
    } else {
        ("scalar", "0", "1")
    };
    format!(
        "{run},{commit},2026-12-{:02}T10:00:00Z,full,Test CPU @ 1.00GHz,{kernels},{vector},{threads},{bench},{value},{unit},{stat},{lo},{hi}",
        10 + run
    )
}

const A: &str = "aaaa000000000000000000000000000000000001";
const B: &str = "bbbb000000000000000000000000000000000002";
const C: &str = "cccc000000000000000000000000000000000003";

/// Three records: B has every count within 1% of A's and a time 50% slower (never a
/// failure); C has I16F16's count 3% above B's.
fn history(dir: &Path) -> PathBuf {
    let mut lines = vec![HEADER.to_string()];
    for (run, commit, i16, f64_, t) in [
        (1, A, "1000000", "2000000", "2000"),
        (2, B, "1010000", "1990000", "3000"),
        (3, C, "1040300", "1990000", "2900"),
    ] {
        lines.push(row(run, commit, "step_1e4/I16F16", t, "ns", "median"));
        let inst = "instructions/campfire_50";
        lines.push(row(
            run,
            commit,
            &format!("{inst}/I16F16"),
            i16,
            "instructions",
            "callgrind",
        ));
        lines.push(row(
            run,
            commit,
            &format!("{inst}/f64"),
            f64_,
            "instructions",
            "callgrind",
        ));
    }
    let p = dir.join("history.csv");
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    p
}

#[test]
fn compare_fails_only_when_an_instruction_count_grows_past_the_threshold() {
    if bash_missing() {
        return;
    }
    let dir = temp("compare");
    let h = history(&dir);
    let h = h.to_str().unwrap();
    let cmp = |args: &[&str]| {
        let mut all = vec!["--history", h];
        all.extend_from_slice(args);
        script("compare.sh", &dir, &all, &[])
    };
    // A -> B: counts +1% and -0.5%, the time +50%: passes (times are not checked).
    let o = cmp(&["1", "2"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let line = out
        .lines()
        .find(|l| l.starts_with("instructions/campfire_50/I16F16"))
        .unwrap_or_else(|| panic!("{}", text(&o)));
    let f: Vec<&str> = line.split_whitespace().collect();
    assert_eq!(
        f[1..5],
        ["instructions", "1000000", "1010000", "1.0100"],
        "{line}"
    );
    assert!(out.contains("step_1e4/I16F16"), "{}", text(&o));
    assert!(!out.contains("REGRESSION"), "{}", text(&o));
    // B -> C: +3% on I16F16 fails at the default 2%, by run number, by commit prefix, and
    // by default (the last two records).
    for args in [&["2", "3"][..], &["bbbb", "cccc"], &["-2", "-1"], &[]] {
        let o = cmp(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", text(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        let bad: Vec<&str> = out.lines().filter(|l| l.contains("REGRESSION")).collect();
        assert_eq!(bad.len(), 1, "{args:?}: {}", text(&o));
        assert!(
            bad[0].starts_with("instructions/campfire_50/I16F16"),
            "{}",
            bad[0]
        );
    }
    // ... and passes at 5%, and at 2% from A to C is +4.03%: fails.
    let o = cmp(&["--threshold", "5", "2", "3"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = cmp(&["1", "3"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    // track.sh --compare is the same.
    let o = script(
        "track.sh",
        &dir,
        &["--history", h, "--compare", "2", "3"],
        &[],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    // Selectors that name nothing, and a file that is not a history: exit 2.
    for args in [&["1", "9"][..], &["dddd", "1"], &["-4", "-1"]] {
        let o = cmp(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
    }
    std::fs::write(dir.join("bad.csv"), "run,commit\n1,x\n").unwrap();
    let bad = dir.join("bad.csv");
    let o = script(
        "compare.sh",
        &dir,
        &["--history", bad.to_str().unwrap(), "1", "1"],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_record_becomes_custom_smaller_is_better_and_bmf_json() {
    if bash_missing() {
        return;
    }
    let dir = temp("export");
    let h = history(&dir);
    let (json, bmf) = (dir.join("latest.json"), dir.join("bmf.json"));
    let o = script(
        "track.sh",
        &dir,
        &[
            "--history",
            h.to_str().unwrap(),
            "--export",
            "2",
            "--json",
            "latest.json",
            "--bmf",
            "bmf.json",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // github-action-benchmark: an array of {name, unit, value, range?, extra?}.
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), 3, "{v}");
    let names: Vec<&str> = a.iter().map(|e| e["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "step_1e4/I16F16",
            "instructions/campfire_50/I16F16",
            "instructions/campfire_50/f64"
        ]
    );
    assert_eq!(a[0]["unit"], "ns");
    assert_eq!(a[0]["value"].as_f64(), Some(3000.0));
    assert_eq!(a[0]["range"], "± 1000");
    let extra = a[0]["extra"].as_str().unwrap();
    for part in [
        "median",
        B,
        "run 2 (full)",
        "kernels avx512",
        "KAEN_VECTOR unset",
    ] {
        assert!(extra.contains(part), "{part} not in {extra}");
    }
    assert_eq!(a[1]["unit"], "instructions");
    assert_eq!(a[1]["value"].as_u64(), Some(1010000));
    assert!(a[1].get("range").is_none(), "{}", a[1]);
    assert!(a[1]["extra"].as_str().unwrap().contains("KAEN_VECTOR=0"));
    // Bencher: {bench: {measure: {value, lower_value?, upper_value?}}}.
    let b: serde_json::Value = serde_json::from_slice(&std::fs::read(&bmf).unwrap()).unwrap();
    let lat = &b["step_1e4/I16F16"]["latency"];
    assert_eq!(lat["value"].as_f64(), Some(3000.0));
    assert_eq!(lat["lower_value"].as_f64(), Some(1000.0));
    assert_eq!(lat["upper_value"].as_f64(), Some(3000.0));
    let ins = &b["instructions/campfire_50/f64"]["instructions"];
    assert_eq!(ins["value"].as_u64(), Some(1990000));
    assert!(ins.get("lower_value").is_none());
    assert_eq!(b.as_object().unwrap().len(), 3);
    // The default record is the last one.
    let o = script(
        "track.sh",
        &dir,
        &[
            "--history",
            h.to_str().unwrap(),
            "--export",
            "--json",
            "latest.json",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(v[1]["value"].as_u64(), Some(1040300));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The two files criterion writes per bench (the form of criterion 0.8's, values made up).
fn criterion_result(target: &Path, dir: &str, full_id: &str, median: [f64; 3], mean: f64) {
    let new = target.join("criterion").join(dir).join("new");
    std::fs::create_dir_all(&new).unwrap();
    let est = |lo: f64, hi: f64, p: f64| {
        format!(
            "{{\"confidence_interval\":{{\"confidence_level\":0.95,\"lower_bound\":{lo:?},\"upper_bound\":{hi:?}}},\"point_estimate\":{p:?},\"standard_error\":12.5}}"
        )
    };
    let json = format!(
        "{{\"mean\":{},\"median\":{},\"median_abs_dev\":{},\"slope\":null,\"std_dev\":{}}}",
        est(mean - 10.0, mean + 10.0, mean),
        est(median[0], median[2], median[1]),
        est(0.0, 5.0, 2.5),
        est(0.0, 7.0, 3.5),
    );
    std::fs::write(new.join("estimates.json"), json).unwrap();
    let (group, function) = full_id.split_once('/').unwrap();
    std::fs::write(
        new.join("benchmark.json"),
        format!(
            "{{\"group_id\":\"{group}\",\"function_id\":\"{function}\",\"value_str\":null,\"throughput\":{{\"Elements\":1000000}},\"full_id\":\"{full_id}\",\"directory_name\":\"{dir}\",\"title\":\"{full_id}\"}}"
        ),
    )
    .unwrap();
}

#[test]
fn criterion_results_become_history_rows() {
    if bash_missing() {
        return;
    }
    let dir = temp("collect");
    let target = dir.join("target");
    criterion_result(
        &target,
        "step_1e4/I16F16",
        "step_1e4/I16F16",
        [2.75e6, 2.8e6, 2.9e6],
        2.85e6,
    );
    criterion_result(
        &target,
        "field_10000x100/block/I16F16",
        "field_10000x100/block/I16F16",
        [1.0e6, 1.25e6, 1.5e6],
        1.3e6,
    );
    let run = |args: &[&str], env: &[(&str, &str)]| {
        let mut all = vec!["--collect", "--history", "h.csv", "--no-plot"];
        all.extend_from_slice(args);
        script("track.sh", &dir, &all, env)
    };
    // KAEN_VECTOR=0 makes the kernel set scalar on any CPU; it is recorded as set.
    let o = run(&["--json", "l.json"], &[("KAEN_VECTOR", "0")]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = run(&["--stat", "mean", "--quick", "--json", ""], &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let h = std::fs::read_to_string(dir.join("h.csv")).unwrap();
    let lines: Vec<&str> = h.lines().collect();
    assert_eq!(lines[0], HEADER);
    assert_eq!(lines.len(), 5, "{h}");
    let rows: Vec<Vec<&str>> = lines[1..].iter().map(|l| l.split(',').collect()).collect();
    for r in &rows {
        assert_eq!(r.len(), 14, "{r:?}");
        // The commit: git's hash of this tree (with -dirty when it has changes), or unknown.
        let c = r[1].strip_suffix("-dirty").unwrap_or(r[1]);
        assert!(
            c == "unknown" || (c.len() == 40 && c.bytes().all(|b| b.is_ascii_hexdigit())),
            "{r:?}"
        );
        assert!(r[2].ends_with('Z') && r[2].len() == 20, "{r:?}");
        assert!(!r[4].is_empty(), "{r:?}");
        assert_eq!(r[10], "ns");
    }
    // Sorted by directory: field before step.
    let first: Vec<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(first, ["1", "1", "2", "2"]);
    let pick = |k: usize| (rows[k][3], rows[k][5], rows[k][6], rows[k][8]);
    assert_eq!(
        pick(0),
        ("full", "scalar", "0", "field_10000x100/block/I16F16")
    );
    assert_eq!(pick(1).3, "step_1e4/I16F16");
    assert_eq!(
        rows[0][9..],
        ["1250000.0", "ns", "median", "1000000.0", "1500000.0"]
    );
    assert_eq!(
        rows[1][9..],
        ["2800000.0", "ns", "median", "2750000.0", "2900000.0"]
    );
    assert_eq!((rows[2][3], rows[2][6]), ("quick", ""));
    assert_eq!(
        rows[3][9..],
        ["2850000.0", "ns", "mean", "2849990.0", "2850010.0"]
    );
    // The JSON of the first record.
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("l.json")).unwrap()).unwrap();
    assert_eq!(v[1]["name"], "step_1e4/I16F16");
    assert_eq!(v[1]["value"].as_f64(), Some(2.8e6));
    // Nothing to record: exit 2, the history unchanged.
    std::fs::remove_dir_all(&target).unwrap();
    let o = run(&[], &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert_eq!(std::fs::read_to_string(dir.join("h.csv")).unwrap(), h);
    std::fs::remove_dir_all(&dir).unwrap();
}
