//! The history of the benchmark figures (`benches/history.csv`, written by
//! `benches/track.sh`) as a figure: one chart per group of benches (the bench name up to its
//! last `/`), each figure over the records, divided by its own first record; a last panel
//! names the records (commit, date, quick or full, kernel set, CPU).
//!
//! `cargo run --release --example bench_history -- benches/history.csv benches/history.png`
//! writes `history.png` and `history.svg` (kaen's own chart code, `kaen::run::plot`).

use kaen::run::plot::{self, Chart, Figure, Panel, Series};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;

/// One row of history.csv: the columns the figure uses.
struct Record {
    run: u64,
    commit: String,
    date: String,
    mode: String,
    kernels: String,
    /// The CPU the record ran on ("" where history.csv has no such column).
    cpu: String,
    bench: String,
    value: f64,
    unit: String,
    statistic: String,
}

fn read(path: &Path) -> Result<Vec<Record>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("{}: no column {name}", path.display()))
    };
    let (run, commit, date, mode, kernels) = (
        col("run")?,
        col("commit")?,
        col("date")?,
        col("mode")?,
        col("kernels")?,
    );
    let cpu = header.iter().position(|h| *h == "cpu");
    let (bench, value, unit, statistic) = (
        col("bench")?,
        col("value")?,
        col("unit")?,
        col("statistic")?,
    );
    let mut out = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let f: Vec<&str> = line.split(',').collect();
        let bad = || format!("{}:{}: not a record: {line}", path.display(), n + 2);
        let get = |i: usize| f.get(i).copied().ok_or_else(bad);
        out.push(Record {
            run: get(run)?.parse().map_err(|_| bad())?,
            commit: get(commit)?.to_string(),
            date: get(date)?.to_string(),
            mode: get(mode)?.to_string(),
            kernels: get(kernels)?.to_string(),
            cpu: match cpu {
                Some(i) => get(i)?.to_string(),
                None => String::new(),
            },
            bench: get(bench)?.to_string(),
            value: get(value)?.parse().map_err(|_| bad())?,
            unit: get(unit)?.to_string(),
            statistic: get(statistic)?.to_string(),
        });
    }
    Ok(out)
}

/// A figure in its unit, three significant digits: "2.80 ms", "1.09 G instructions".
fn human(v: f64, unit: &str) -> String {
    let scaled = |v: f64, steps: &[(f64, &str)]| {
        let (d, u) = steps
            .iter()
            .copied()
            .rev()
            .find(|(d, _)| v.abs() >= *d)
            .unwrap_or(steps[0]);
        let x = v / d;
        let digits = if x.abs() >= 100.0 {
            0
        } else if x.abs() >= 10.0 {
            1
        } else {
            2
        };
        format!("{x:.digits$} {u}")
    };
    match unit {
        "ns" => scaled(v, &[(1.0, "ns"), (1e3, "µs"), (1e6, "ms"), (1e9, "s")]),
        "instructions" => scaled(v, &[(1.0, ""), (1e3, "k"), (1e6, "M"), (1e9, "G")]),
        _ => format!("{} {unit}", plot::tick(v)),
    }
}

fn short(commit: &str) -> String {
    match commit.strip_suffix("-dirty") {
        Some(c) => format!("{}-dirty", &c[..c.len().min(9)]),
        None => commit[..commit.len().min(9)].to_string(),
    }
}

/// A chart's key: the group of benches, the statistic, the unit.
type Group = (String, String, String);
/// A figure's records: (run, value).
type Points = Vec<(u64, f64)>;

fn figure(recs: &[Record], source: &Path) -> Figure {
    // Each group's series, by name, in order of first record; groups likewise.
    let mut groups: Vec<Group> = Vec::new();
    let mut series: BTreeMap<Group, Vec<(String, Points)>> = BTreeMap::new();
    for r in recs {
        let (group, name) = r
            .bench
            .rsplit_once('/')
            .unwrap_or((r.bench.as_str(), r.bench.as_str()));
        let key = (group.to_string(), r.statistic.clone(), r.unit.clone());
        if !groups.contains(&key) {
            groups.push(key.clone());
        }
        let list = series.entry(key).or_default();
        match list.iter_mut().find(|(n, _)| n == name) {
            Some((_, pts)) => pts.push((r.run, r.value)),
            None => list.push((name.to_string(), vec![(r.run, r.value)])),
        }
    }
    // The whole step first, then its passes, the field, the renderer, the rest, the counts.
    let rank = |g: &str| {
        ["step_", "pass_", "field_", "render_", "", "instructions/"]
            .iter()
            .position(|p| !p.is_empty() && g.starts_with(p))
            .unwrap_or(4)
    };
    groups.sort_by_key(|g| rank(&g.0)); // stable: in order of first record within a rank
    let mut panels = Vec::new();
    for key in &groups {
        let (group, stat, unit) = key;
        let mut chart = Chart {
            title: group.clone(),
            x_label: "record (run of track.sh)".into(),
            y_label: "/ first record".into(),
            note: Some(match stat.as_str() {
                "callgrind" => "instructions (callgrind, scalar path); legend: last value".into(),
                s => format!("criterion {s} time; legend: last value"),
            }),
            ..Chart::default()
        };
        for (i, (name, pts)) in series[key].iter().enumerate() {
            let first = pts[0].1;
            let norm: Vec<(f64, f64)> = pts
                .iter()
                .map(|&(x, v)| (x as f64, if first != 0.0 { v / first } else { 1.0 }))
                .collect();
            let last = pts[pts.len() - 1].1;
            chart.series.push(
                Series::line(format!("{name} ({})", human(last, unit)), norm.clone()).color(i),
            );
            // Markers too: a figure with one record so far is a point, not a line.
            chart.series.push(Series::points("", norm).color(i));
        }
        panels.push(Panel::Chart(Box::new(chart)));
    }
    // The records, newest last (at most the last 12).
    let mut runs: Vec<&Record> = Vec::new();
    for r in recs {
        if !runs.iter().any(|q| q.run == r.run) {
            runs.push(r);
        }
    }
    // Times compare only between records of one CPU; the instruction counts across CPUs.
    let mut lines = vec![
        "records (run: commit, date, mode, kernels, CPU):".to_string(),
        "times compare within one CPU only".to_string(),
    ];
    let skip = runs.len().saturating_sub(12);
    if skip > 0 {
        lines.push(format!("... {skip} earlier"));
    }
    for r in &runs[skip..] {
        lines.push(format!(
            "{}: {} {} {} {}, {}",
            r.run,
            short(&r.commit),
            r.date,
            r.mode,
            r.kernels,
            r.cpu
        ));
    }
    panels.push(Panel::Text(lines));
    let last = runs.last().map(|r| short(&r.commit)).unwrap_or_default();
    Figure {
        title: format!(
            "kaen benchmark history: {} record(s), last {last} ({})",
            runs.len(),
            source.file_name().unwrap_or_default().to_string_lossy()
        ),
        panels,
        cols: 2,
        panel_size: (620, 380),
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let history = Path::new(args.first().map_or("benches/history.csv", |s| s.as_str()));
    let out = Path::new(args.get(1).map_or("benches/history.png", |s| s.as_str()));
    let made = read(history).and_then(|recs| {
        if recs.is_empty() {
            return Err(format!("{}: no records", history.display()));
        }
        plot::save(&out.with_extension(""), &figure(&recs, history))
    });
    match made {
        Ok(files) => {
            for f in files {
                println!("wrote {}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("bench_history: {e}");
            ExitCode::FAILURE
        }
    }
}
