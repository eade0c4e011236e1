//! `kaen accuracy LADDER`: the accuracy study's runner (see `crate::accuracy`), writing
//! `accuracy.csv` and the error-versus-time plot `accuracy.png`.

use super::plot::{self, Chart, Figure, Panel, Series};
use super::{outdir, RunError};
use crate::accuracy::{compare, ladder, reference, run_setting, Outcome, Rungs, Setting};
use crate::num::Numeric;
use crate::scene::{self, Scene, SceneError};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Ladder {
    /// The scene, relative to the ladder file.
    scene: String,
    steps: u64,
    numerics: Vec<String>,
    #[serde(default)]
    substeps: Vec<u32>,
    #[serde(default)]
    tail_cutoffs: Vec<i64>,
    #[serde(default)]
    kernel_table_bits: Vec<u32>,
    #[serde(default)]
    field_grids: Vec<i64>,
    /// Runs of each setting: its time per step is their median (one run's time wanders
    /// with the machine's load).
    #[serde(default = "three")]
    repeats: u32,
}

fn three() -> u32 {
    3
}

/// A setting run `repeats` times: the first run's outcome with the median time per step
/// (the runs are the same bits, so only the time differs).
fn timed(sc: &Scene, s: &Setting, steps: u64, repeats: u32) -> Result<Outcome, RunError> {
    let mut o = run_setting(sc, s, steps).map_err(RunError::Scene)?;
    let mut times = vec![o.seconds_per_step];
    for _ in 1..repeats {
        times.push(
            run_setting(sc, s, steps)
                .map_err(RunError::Scene)?
                .seconds_per_step,
        );
    }
    times.sort_by(f64::total_cmp);
    o.seconds_per_step = times[times.len() / 2];
    Ok(o)
}

/// Reads and parses a study's ladder file; errors are one line at the file's place.
pub(crate) fn read_ladder<T: serde::de::DeserializeOwned>(
    path: &str,
) -> Result<(T, String), RunError> {
    let src = std::fs::read_to_string(path).map_err(|e| {
        RunError::Scene(SceneError {
            file: path.into(),
            line: 0,
            col: 0,
            key: String::new(),
            msg: format!("cannot read ladder file: {e}"),
        })
    })?;
    let l = toml::from_str(&src).map_err(|e| {
        let at = e.span().map(|s| s.start).unwrap_or(0);
        bad(
            path,
            &src,
            at,
            &scene::error::key_at(&src, at),
            e.message().to_string(),
        )
    })?;
    Ok((l, src))
}

/// A bad ladder value: one line naming the file, the line of `key` and the key.
pub(crate) fn bad_key(file: &str, src: &str, key: &str, msg: String) -> RunError {
    bad(
        file,
        src,
        src.find(&format!("{key} =")).unwrap_or(0),
        key,
        msg,
    )
}

fn bad(file: &str, src: &str, offset: usize, key: &str, msg: String) -> RunError {
    let loc = scene::Loc::of_offset(src, offset);
    RunError::Scene(SceneError {
        file: file.to_string(),
        line: loc.line.max(1),
        col: loc.col,
        key: key.to_string(),
        msg,
    })
}

pub const HEADER: [&str; 15] = [
    "setting",
    "numeric",
    "substeps",
    "dt",
    "tail_cutoff",
    "kernel_table_bits",
    "field_grid",
    "position_rms",
    "temperature_rms",
    "vortex_rms",
    "stats_diff",
    "matched",
    "seconds_per_step",
    "speedup",
    "saturations",
];

/// Runs the ladder; returns the rows written (for the README table).
/// Runs the study of a ladder file (`steps` overrides its `steps`); returns the table's rows
/// and the folder written.
pub fn accuracy_study(
    path: &str,
    out: Option<PathBuf>,
    steps: Option<u64>,
    force: bool,
) -> Result<(Vec<Vec<String>>, PathBuf), RunError> {
    let (mut l, src): (Ladder, String) = read_ladder(path)?;
    l.steps = steps.unwrap_or(l.steps);
    let rungs = check_ladder(&l, path, &src)?;
    let scene_path = Path::new(path)
        .parent()
        .unwrap_or(Path::new("."))
        .join(&l.scene);
    let sc = scene::load_file(&scene_path.to_string_lossy()).map_err(RunError::Scene)?;
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-accuracy", sc.name)));
    let guard = outdir::Guard {
        force,
        inputs: vec![PathBuf::from(path), scene_path.clone()],
    };
    outdir::check(&out, &guard)?;
    let settings = ladder(&rungs, sc.numeric);
    let refs = reference(&rungs);
    // Check every setting converts (and its dt / substeps holds) before anything runs.
    for s in settings.iter().chain([&refs]) {
        crate::with_numeric!(s.numeric, N => {
            let mut p = crate::scene::params::Params::<N>::from_scene(&sc).map_err(RunError::Scene)?;
            p.set_substeps(s.substeps).map_err(|m| {
                bad_key(path, &src, "substeps", format!("{}: {m}", s.label()))
            })?;
        });
    }
    let r = timed(&sc, &refs, l.steps, l.repeats)?;
    let mut rows = Vec::new();
    let mut points = Vec::new();
    for s in &settings {
        // The reference's own row is the reference run (its speed-up is 1 by definition).
        let o = match *s == refs {
            true => r.clone(),
            false => timed(&sc, s, l.steps, l.repeats)?,
        };
        let e = compare(&o, &r);
        points.push((s.clone(), o.seconds_per_step * 1e3, e.position_rms));
        rows.push(row(s, &sc, &o, &r, &e));
    }
    let title = format!(
        "{}: position error against time per step ({} steps; reference f64 dt/{})",
        sc.name, l.steps, refs.substeps
    );
    outdir::write_into(&out, guard, |dir| {
        write_outputs(dir, &rows, &title, &points)
    })?;
    Ok((rows, out))
}

/// The ladder's rungs, each value checked against its range.
fn check_ladder(l: &Ladder, path: &str, src: &str) -> Result<Rungs, RunError> {
    let fail = |key: &str, msg: String| Err(bad_key(path, src, key, msg));
    if l.steps == 0 || l.steps > 100_000 {
        return fail("steps", format!("{} must lie in [1, 100000]", l.steps));
    }
    if l.repeats == 0 || l.repeats > 100 {
        return fail("repeats", format!("{} must lie in [1, 100]", l.repeats));
    }
    let mut numerics = Vec::new();
    for n in &l.numerics {
        match Numeric::parse(n) {
            Some(n) => numerics.push(n),
            None => return fail("numerics", format!("unknown number format `{n}`")),
        }
    }
    let outside = |v: &[i64], lo: i64, hi: i64| v.iter().find(|c| !(lo..=hi).contains(*c)).copied();
    if let Some(c) = outside(&l.tail_cutoffs, 1, 1000) {
        return fail(
            "tail_cutoffs",
            format!("{c} must lie in [1, 1000] (multiples of R)"),
        );
    }
    let max_sub = scene::MAX_SUBSTEPS;
    let substeps: Vec<i64> = l.substeps.iter().map(|&k| k as i64).collect();
    if let Some(k) = outside(&substeps, 1, max_sub) {
        return fail("substeps", format!("{k} must lie in [1, {max_sub}]"));
    }
    let max_bits = crate::particle::kernel_table::MAX_BITS as i64;
    let bits: Vec<i64> = l.kernel_table_bits.iter().map(|&b| b as i64).collect();
    if let Some(b) = outside(&bits, 1, max_bits) {
        return fail(
            "kernel_table_bits",
            format!("{b} must lie in [1, {max_bits}]"),
        );
    }
    if let Some(n) = outside(&l.field_grids, 1, 1000) {
        return fail(
            "field_grids",
            format!("{n} must lie in [1, 1000] (nodes per unit length)"),
        );
    }
    Ok(Rungs {
        numerics,
        substeps: l.substeps.clone(),
        tail_cutoffs: l.tail_cutoffs.clone(),
        table_bits: l.kernel_table_bits.clone(),
        field_grids: l.field_grids.clone(),
    })
}

/// One row of accuracy.csv (see [`HEADER`]).
fn row(
    s: &crate::accuracy::Setting,
    sc: &scene::Scene,
    o: &crate::accuracy::Outcome,
    r: &crate::accuracy::Outcome,
    e: &crate::accuracy::Errors,
) -> Vec<String> {
    vec![
        s.label(),
        s.numeric.name().to_string(),
        s.substeps.to_string(),
        (sc.dt.d.to_f64() / s.substeps as f64).to_string(),
        s.tail_cutoff
            .map(|c| c.to_string())
            .unwrap_or_else(|| "none".into()),
        s.table_bits
            .map(|b| b.to_string())
            .unwrap_or_else(|| "exact".into()),
        s.field_grid
            .map(|n| format!("1/{n}"))
            .unwrap_or_else(|| "exact".into()),
        format!("{:.6e}", e.position_rms),
        format!("{:.6e}", e.temperature_rms),
        format!("{:.6e}", e.vortex_rms),
        format!("{:.6e}", e.stats_diff),
        e.matched.to_string(),
        format!("{:.6e}", o.seconds_per_step),
        format!("{:.3}", r.seconds_per_step / o.seconds_per_step.max(1e-12)),
        o.saturations.to_string(),
    ]
}

/// accuracy.csv and accuracy.png.
fn write_outputs(
    dir: &Path,
    rows: &[Vec<String>],
    title: &str,
    points: &[(Setting, f64, f64)],
) -> Result<(), RunError> {
    let io = |e: &dyn std::fmt::Display| RunError::Io(format!("{}: {e}", dir.display()));
    let mut w = csv::Writer::from_path(dir.join("accuracy.csv")).map_err(|e| io(&e))?;
    w.write_record(HEADER).map_err(|e| io(&e))?;
    for row in rows {
        w.write_record(row).map_err(|e| io(&e))?;
    }
    w.flush().map_err(|e| io(&e))?;
    let fig = Figure::single(Panel::Chart(Box::new(pareto(title, points))), (1100, 680));
    plot::save(&dir.join("accuracy"), &fig)
        .map(|_| ())
        .map_err(RunError::Io)
}

/// Error against time per step: a series per format, each point named by what else it
/// changes; settings with no error (the reference) as vertical marks at their time, since
/// a log axis has no 0.
fn pareto(title: &str, points: &[(Setting, f64, f64)]) -> Chart {
    let mut formats: Vec<&'static str> = Vec::new();
    let mut c = Chart {
        title: title.into(),
        x_label: "time per step (ms)".into(),
        y_label: "RMS position error (scene units)".into(),
        log_x: true,
        log_y: true,
        ..Chart::default()
    };
    for (s, ms, err) in points {
        let name = s.numeric.name();
        let k = formats.iter().position(|f| *f == name).unwrap_or_else(|| {
            formats.push(name);
            c.series
                .push(Series::points(name, Vec::new()).color(formats.len() - 1));
            formats.len() - 1
        });
        let rest = match s.label()[name.len()..].trim() {
            "" => "dt".to_string(),
            r => r.to_string(),
        };
        if *err > 0.0 {
            c.series[k].points.push((*ms, *err));
            c.texts.push((*ms, *err, rest, k));
        } else {
            c.marks.push((*ms, format!("{} (error 0)", s.label())));
        }
    }
    c
}
