//! Parameter sweeps and seed ensembles (`kaen sweep`; docs/sweeps.md).
//!
//! A sweep file names a base scene, a grid and/or a list of points (values of scene keys by
//! their `--set` paths), the seeds and the statistics to collect. Its cases (each point with
//! each seed, numbered in a fixed order) run as ordinary runs with `--set` overrides, each
//! into `DIR/points/pNNNN-sS/`; any share of them (`--shard I/N`, or Slurm's array variables)
//! can run anywhere, and `merge` joins the folders into one tidy CSV, a summary over seeds
//! and plots. A case already complete is skipped, so a job run again resumes. Every case's
//! folder records the sweep key (a hash of the sweep file and the base scene's text): merge
//! refuses folders of another sweep.

use super::{outdir, stats::fmt, RunError, RunOpts};
use crate::hash::{hex, StateHasher};
use crate::input::{Check, Doc, Loc, SceneError, Tab};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// How a statistic is taken from a run.
#[derive(Clone, Debug, PartialEq)]
pub enum Measure {
    /// A stats.csv column at a step (`None`: the last).
    At(Option<u64>),
    /// The mean of a column over steps [a, b].
    Mean(u64, u64),
    /// The least-squares slope of a column against `time` over steps [a, b] (per second).
    Slope(u64, u64),
    /// The change of a column from step a to step b, per second of simulated time
    /// (`fuel_front` gives the front's mean speed).
    Rate(u64, u64),
    /// The sample standard deviation of a column over steps [a, b] (`flame_x_mean` gives
    /// the flame's sway).
    Sd(u64, u64),
    /// A number of summary.json.
    Summary,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Stat {
    pub name: String,
    /// The stats.csv column, or the summary.json field.
    pub column: String,
    pub measure: Measure,
}

/// One run of the sweep: a point (its values, as TOML) with a seed.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub point: usize,
    pub seed: u64,
    pub values: Vec<Option<String>>,
}

impl Case {
    pub fn folder(&self) -> String {
        format!("p{:04}-s{}", self.point, self.seed)
    }
}

#[derive(Clone, Debug)]
pub struct Sweep {
    pub name: String,
    pub file: String,
    /// The base scene's path (relative to the sweep file, resolved).
    pub scene: String,
    pub steps: Option<u64>,
    /// The swept keys, in order.
    pub keys: Vec<String>,
    /// Where each point's value of each key is written in the sweep file (for messages).
    locs: Vec<Vec<Option<Loc>>>,
    pub cases: Vec<Case>,
    pub stats: Vec<Stat>,
    /// The hash of the sweep file and the base scene.
    pub key: String,
}

fn refuse(e: SceneError) -> RunError {
    RunError::Scene(e)
}

impl Sweep {
    /// Reads and checks a sweep file (and that its base scene loads at every point).
    pub fn load(file: &str) -> Result<Sweep, RunError> {
        let text = std::fs::read_to_string(file)
            .map_err(|e| RunError::Refused(format!("{file}: cannot read sweep file: {e}")))?;
        let doc = Doc::parse(file, &text).map_err(refuse)?;
        let sw = Self::read(&doc.root(), file, &text).map_err(refuse)?;
        doc.finish().map_err(refuse)?;
        for c in &sw.cases {
            sw.scene_of(c).map_err(|e| sw.locate(c, e))?;
        }
        Ok(sw)
    }

    /// An error of the base scene under one of a case's values, moved to where the sweep
    /// file writes that value (the scene's loader names the `--set` it came from).
    fn locate(&self, c: &Case, e: RunError) -> RunError {
        let RunError::Scene(mut e) = e else { return e };
        let from_set = |k: usize| -> bool {
            c.values[k].as_deref().is_some_and(|v| {
                e.line == 0 && e.file == format!("{}: --set {}={v}", self.scene, self.keys[k])
            })
        };
        let found = (0..self.keys.len()).find(|&k| from_set(k));
        if let Some(loc) = found.and_then(|k| self.locs[c.point][k]) {
            e.msg = format!("in the base scene {}: {}", self.scene, e.msg);
            e.file = self.file.clone();
            (e.line, e.col) = (loc.line, loc.col);
        }
        RunError::Scene(e)
    }

    fn read(t: &Tab, file: &str, text: &str) -> Result<Sweep, SceneError> {
        let doc = t.doc();
        let (scene_rel, at) = t.str("scene")?;
        let dir = Path::new(file).parent().unwrap_or(Path::new(""));
        let scene = dir.join(&scene_rel).to_string_lossy().into_owned();
        let base = std::fs::read_to_string(&scene).map_err(|e| {
            doc.err_at(
                at,
                "scene",
                format!("{scene}: cannot read the base scene: {e}"),
            )
        })?;
        let name = match t.opt_str("name")? {
            Some((n, _)) => n,
            None => Path::new(file)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        };
        let steps = t
            .opt_int("steps", 1, crate::scene::MAX_STEPS)?
            .map(|s| s as u64);
        let seeds = seeds(t)?;
        let (keys, points) = points(t)?;
        let mut cases = Vec::new();
        for (i, values) in points.iter().enumerate() {
            for &seed in &seeds {
                cases.push(Case {
                    point: i,
                    seed,
                    values: values
                        .iter()
                        .map(|v| v.as_ref().map(|v| v.0.clone()))
                        .collect(),
                });
            }
        }
        let locs = points
            .iter()
            .map(|p| p.iter().map(|v| v.as_ref().map(|v| v.1)).collect())
            .collect();
        let tabs = t.tables("stat")?;
        let mut stats: Vec<Stat> = Vec::new();
        for st in &tabs {
            let s = stat(st)?;
            if stats.iter().any(|o| o.name == s.name) {
                let msg = format!("two statistics are named `{}`", s.name);
                return Err(st.err_here(msg));
            }
            stats.push(s);
        }
        if stats.is_empty() {
            return Err(t.err_here("a sweep needs at least one [[stat]]"));
        }
        let mut h = StateHasher::new();
        h.write_bytes(text.as_bytes());
        h.write_bytes(base.as_bytes());
        Ok(Sweep {
            name,
            file: file.to_string(),
            scene,
            steps,
            keys,
            locs,
            cases,
            stats,
            key: hex(h.finish()),
        })
    }

    /// The `--set` arguments of a case.
    pub fn sets(&self, c: &Case) -> Vec<String> {
        self.keys
            .iter()
            .zip(&c.values)
            .filter_map(|(k, v)| v.as_ref().map(|v| format!("{k}={v}")))
            .collect()
    }

    /// The scene of a case: the base scene with its values, its seed and the steps.
    pub fn scene_of(&self, c: &Case) -> Result<crate::scene::Scene, RunError> {
        let mut sc = crate::scene::load_file_with(&self.scene, &self.sets(c)).map_err(refuse)?;
        sc.seed = c.seed;
        if let Some(n) = self.steps {
            sc.steps = n;
        }
        Ok(sc)
    }

    /// The cases of share `i` of `n` (every n-th, from the i-th).
    pub fn shard(&self, i: usize, n: usize) -> Vec<&Case> {
        self.cases
            .iter()
            .enumerate()
            .filter(|(k, _)| k % n == i)
            .map(|(_, c)| c)
            .collect()
    }
}

/// A whole number's value (`None` for a fraction).
fn whole(v: &crate::input::Val) -> Option<i128> {
    let n = v.d.div_round(crate::num::Decimal::int(1))?;
    let back = crate::num::Decimal::int(i64::try_from(n).ok()?);
    (back.cmp_exact(v.d) == std::cmp::Ordering::Equal).then_some(n)
}

/// `seeds = N` (1..=N, the default 1), or `seed_list = [...]` (distinct, whole).
fn seeds(t: &Tab) -> Result<Vec<u64>, SceneError> {
    t.exclusive("seeds", "seed_list")?;
    if let Some(list) = t.nums("seed_list", Check::NonNegative)? {
        if list.is_empty() {
            return Err(t.err_here("seed_list is empty: a sweep needs at least one seed"));
        }
        let mut out = Vec::new();
        for v in list {
            let s = whole(&v).unwrap_or(-1);
            if !(0..=i64::MAX as i128).contains(&s) || out.contains(&(s as u64)) {
                let msg = "seeds must be distinct whole numbers in [0, 2^63 - 1]";
                return Err(t.doc().err_loc(v.loc, &v.key, msg));
            }
            out.push(s as u64);
        }
        return Ok(out);
    }
    let n = t.int_or("seeds", 1, 1, 10_000)? as u64;
    Ok((1..=n).collect())
}

/// A point's value of a key as written, and where.
type Written = (String, Loc);

/// The swept keys and the points: the grid's product (the first key slowest), then the
/// listed points.
#[allow(clippy::type_complexity)]
fn points(t: &Tab) -> Result<(Vec<String>, Vec<Vec<Option<Written>>>), SceneError> {
    let mut keys: Vec<String> = Vec::new();
    let mut points: Vec<BTreeMap<String, Written>> = Vec::new();
    if let Some(g) = t.table("grid")? {
        let mut grid: Vec<BTreeMap<String, Written>> = vec![BTreeMap::new()];
        for k in g.keys() {
            let vals = g.raw_list_at(&k).unwrap_or_default();
            if vals.is_empty() {
                return Err(g.err_here(format!("grid key `{k}` has no values")));
            }
            keys.push(k.clone());
            grid = grid
                .iter()
                .flat_map(|p| {
                    vals.iter().map(|v| {
                        let mut p = p.clone();
                        p.insert(k.clone(), v.clone());
                        p
                    })
                })
                .collect();
        }
        points.extend(grid.into_iter().filter(|p| !p.is_empty()));
    }
    for p in t.tables("point")? {
        let mut m = BTreeMap::new();
        for k in p.keys() {
            let v = p.raw_at(&k).unwrap_or_default();
            m.insert(k.clone(), v);
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
        points.push(m);
    }
    if points.is_empty() {
        points.push(BTreeMap::new());
    }
    let rows = points
        .into_iter()
        .map(|p| keys.iter().map(|k| p.get(k).cloned()).collect())
        .collect();
    Ok((keys, rows))
}

/// A `[[stat]]`: `name`, and `column` with one of `at`, `mean`, `slope`, or `summary`.
fn stat(t: &Tab) -> Result<Stat, SceneError> {
    let (name, at) = t.str("name")?;
    // It names columns and plot files: a word, so it cannot lead out of the folder.
    let word = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == '-';
    if name.is_empty() || !name.chars().all(word) {
        let msg = "must be a word of letters, digits, '-' and '_' (it names columns and plots)";
        return Err(t.doc().err_at(at, &t.key("name"), msg));
    }
    let steps = |k: &str| -> Result<Option<(u64, u64)>, SceneError> {
        let Some(v) = t.nums(k, Check::NonNegative)? else {
            return Ok(None);
        };
        let whole = |i: usize| v.get(i).and_then(whole);
        match (v.len(), whole(0), whole(1)) {
            (2, Some(a), Some(b)) if a <= b => Ok(Some((a as u64, b as u64))),
            _ => Err(t
                .doc()
                .err_at(t.offset(), &t.key(k), "must be two steps [a, b], a <= b")),
        }
    };
    if let Some((field, _)) = t.opt_str("summary")? {
        return Ok(Stat {
            name,
            column: field,
            measure: Measure::Summary,
        });
    }
    let (column, at) = t.str("column")?;
    if !super::stats::STATS_HEADER.contains(&column.as_str()) {
        let msg = format!("`{column}` is not a column of stats.csv (docs/outputs.md)");
        return Err(t.doc().err_at(at, &t.key("column"), msg));
    }
    let mut found = Vec::new();
    for k in ["mean", "slope", "rate", "sd"] {
        if let Some(r) = steps(k)? {
            found.push((k, r));
        }
    }
    let measure = match found.as_slice() {
        [] => Measure::At(
            t.opt_int("at", 0, crate::scene::MAX_STEPS)?
                .map(|s| s as u64),
        ),
        [(k, (a, b))] => match *k {
            "mean" => Measure::Mean(*a, *b),
            "slope" => Measure::Slope(*a, *b),
            "rate" => Measure::Rate(*a, *b),
            _ => Measure::Sd(*a, *b),
        },
        [(a, _), (b, _), ..] => return Err(t.exclusive(a, b).unwrap_err()),
    };
    Ok(Stat {
        name,
        column,
        measure,
    })
}

/// `kaen sweep plan`: the cases, one a line.
pub fn plan(sw: &Sweep) -> String {
    let mut s = format!(
        "sweep {} ({}): {} points x seeds = {} runs of {}\n",
        sw.name,
        sw.key,
        sw.cases.iter().map(|c| c.point).max().map_or(0, |m| m + 1),
        sw.cases.len(),
        sw.scene
    );
    for c in &sw.cases {
        let sets = sw.sets(c);
        let vals = if sets.is_empty() {
            "(the scene as it is)".into()
        } else {
            sets.join(" ")
        };
        s.push_str(&format!("{}  seed {}  {vals}\n", c.folder(), c.seed));
    }
    s
}

/// What `point.json` records of a finished case.
const POINT_FILE: &str = "point.json";

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

/// Makes (or takes up) the sweep's folder: absent, empty, or one of this sweep (perhaps
/// being set up this moment by a shard started with this one).
fn prepare(sw: &Sweep, dir: &Path) -> Result<(), RunError> {
    let record = dir.join("sweep.json");
    if dir.exists() {
        let read = || std::fs::read_to_string(&record).ok();
        // A folder holding only what `prepare` writes may get its sweep.json between the
        // two looks: read it again after the look at the folder.
        let text = match read() {
            Some(t) => Some(t),
            None if being_set_up(dir) => read(),
            None => {
                return Err(RunError::Refused(format!(
                    "{}: is a folder kaen's sweeps did not write; choose another --out",
                    dir.display()
                )))
            }
        };
        if let Some(t) = text {
            let v: serde_json::Value = serde_json::from_str(&t).unwrap_or_default();
            if v["sweep_key"] != sw.key.as_str() {
                return Err(RunError::Refused(format!(
                    "{}: holds another sweep (sweep key {}, this one {}): choose another --out",
                    dir.display(),
                    v["sweep_key"],
                    sw.key
                )));
            }
        }
    }
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "sweep_key": sw.key,
        "name": sw.name,
        "file": std::path::absolute(&sw.file).unwrap_or_else(|_| PathBuf::from(&sw.file)),
        "scene": sw.scene,
        "keys": sw.keys,
        "cases": sw.cases.len(),
    }))
    .unwrap_or_default();
    // Every shard writes the same bytes: a rename makes it whole whichever comes last.
    let tmp = dir.join(format!("sweep.json.{}", std::process::id()));
    std::fs::write(&tmp, text + "\n").map_err(io(&tmp))?;
    std::fs::rename(&tmp, &record).map_err(io(&record))?;
    std::fs::create_dir_all(dir.join("points")).map_err(io(dir))?;
    let marker = dir.join(outdir::MARKER);
    if !marker.exists() {
        std::fs::write(&marker, "kaen sweep\n").map_err(io(&marker))?;
    }
    Ok(())
}

/// Whether a folder holds nothing but what `prepare` writes (sweep.json, its temporary
/// `sweep.json.PID`, `points/` and the marker): empty, or a shard started at the same
/// moment is setting it up.
fn being_set_up(dir: &Path) -> bool {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return false;
    };
    entries.into_iter().all(|e| {
        e.ok().is_some_and(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            let tmp = name
                .strip_prefix("sweep.json.")
                .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()));
            tmp || ["sweep.json", "points", outdir::MARKER].contains(&name.as_ref())
        })
    })
}

/// Whether a case's folder holds its finished run of this sweep.
fn done(sw: &Sweep, dir: &Path, c: &Case) -> bool {
    let p = dir.join("points").join(c.folder()).join(POINT_FILE);
    std::fs::read_to_string(p)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v["sweep_key"] == sw.key.as_str())
}

/// `kaen sweep run`: the cases (all, or a shard), in parallel over the local cores; a case
/// already done is skipped. Returns (run, skipped).
pub fn run(
    sw: &Sweep,
    dir: &Path,
    shard: Option<(usize, usize)>,
) -> Result<(usize, usize), RunError> {
    prepare(sw, dir)?;
    let mine = match shard {
        Some((i, n)) => sw.shard(i, n),
        None => sw.cases.iter().collect(),
    };
    let todo: Vec<&Case> = mine.iter().copied().filter(|c| !done(sw, dir, c)).collect();
    let skipped = mine.len() - todo.len();
    let threads = rayon::current_num_threads();
    if todo.len() < threads {
        // Fewer cases than threads: one after another, each on every thread.
        todo.iter().try_for_each(|c| run_case(sw, dir, c))?;
    } else {
        each_alone(&todo, threads, |c| run_case(sw, dir, c))?;
    }
    Ok((todo.len(), skipped))
}

/// Runs `f` on every item, `threads` at a time, each thread with a one-thread rayon pool of
/// its own that runs its items one after another; after a failure no item is started, and
/// the failure of the first item (in `items`' order) among those that failed is returned.
///
/// Why pools of their own: in one shared pool, a thread that waits within a pass of one
/// case (for the other half of a split) may take any queued job, a whole other case among
/// them, and run it before it returns to the pass; that case's saturations (each thread
/// counts its own, `num::sat`) would land in the count of the pass it interrupted, a count
/// that then depends on the timing. Why plain threads drive them: a pool's worker that
/// waits on another pool's `install` runs its own pool's jobs meanwhile, so cases spread
/// from a `par_iter` that way would start ever more cases, not `threads` at a time.
fn each_alone<T: Sync>(
    items: &[T],
    threads: usize,
    f: impl Fn(&T) -> Result<(), RunError> + Sync,
) -> Result<(), RunError> {
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};
    let (next, failed) = (AtomicUsize::new(0), AtomicBool::new(false));
    let errors = std::sync::Mutex::new(Vec::new());
    let fail = |i: usize, e: RunError| {
        failed.store(true, Relaxed);
        errors
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push((i, e));
    };
    std::thread::scope(|s| {
        for _ in 0..threads.max(1) {
            s.spawn(|| {
                let pool = match rayon::ThreadPoolBuilder::new().num_threads(1).build() {
                    Ok(p) => p,
                    Err(e) => return fail(0, RunError::Io(format!("a thread for a sweep: {e}"))),
                };
                while !failed.load(Relaxed) {
                    let i = next.fetch_add(1, Relaxed);
                    let Some(item) = items.get(i) else { break };
                    if let Err(e) = pool.install(|| f(item)) {
                        fail(i, e);
                    }
                }
            });
        }
    });
    let mut errors = errors.into_inner().unwrap_or_else(|p| p.into_inner());
    errors.sort_by_key(|e| e.0);
    errors.into_iter().next().map_or(Ok(()), |(_, e)| Err(e))
}

fn run_case(sw: &Sweep, dir: &Path, c: &Case) -> Result<(), RunError> {
    let sc = sw.scene_of(c)?;
    let out = dir.join("points").join(c.folder());
    let opts = RunOpts {
        out: out.clone(),
        ..RunOpts::default()
    };
    let r = super::run(&sc, &opts)?;
    if r.interrupted.is_some() {
        return Err(RunError::Refused(format!("{}: interrupted", out.display())));
    }
    let rec = serde_json::json!({
        "sweep_key": sw.key,
        "point": c.point,
        "seed": c.seed,
        "sets": sw.sets(c),
        "hash": hex(r.final_hash),
    });
    let p = out.join(POINT_FILE);
    std::fs::write(&p, rec.to_string() + "\n").map_err(io(&p))
}

/// One case's statistics, read back from its folder.
fn measure(dir: &Path, sw: &Sweep, c: &Case) -> Result<(String, Vec<f64>), RunError> {
    let folder = dir.join("points").join(c.folder());
    let point: serde_json::Value = std::fs::read_to_string(folder.join(POINT_FILE))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let summary: serde_json::Value = std::fs::read_to_string(folder.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or_default();
    let stats = read_stats(&folder.join("stats.csv"))?;
    let mut out = Vec::new();
    for s in &sw.stats {
        out.push(match &s.measure {
            Measure::Summary => summary[&s.column].as_f64().unwrap_or(f64::NAN),
            m => of_column(&stats, &s.column, m),
        });
    }
    Ok((point["hash"].as_str().unwrap_or("").to_string(), out))
}

/// stats.csv by column.
fn read_stats(path: &Path) -> Result<BTreeMap<String, Vec<f64>>, RunError> {
    let mut r = csv::Reader::from_path(path)
        .map_err(|e| RunError::Io(format!("{}: {e}", path.display())))?;
    let headers: Vec<String> = r
        .headers()
        .map_err(|e| RunError::Io(e.to_string()))?
        .iter()
        .map(String::from)
        .collect();
    let mut cols: BTreeMap<String, Vec<f64>> =
        headers.iter().map(|h| (h.clone(), Vec::new())).collect();
    for row in r.records() {
        let row = row.map_err(|e| RunError::Io(format!("{}: {e}", path.display())))?;
        for (h, v) in headers.iter().zip(row.iter()) {
            if let Some(col) = cols.get_mut(h) {
                col.push(v.parse().unwrap_or(f64::NAN));
            }
        }
    }
    Ok(cols)
}

fn of_column(cols: &BTreeMap<String, Vec<f64>>, column: &str, m: &Measure) -> f64 {
    let (Some(steps), Some(col), Some(time)) =
        (cols.get("step"), cols.get(column), cols.get("time"))
    else {
        return f64::NAN;
    };
    let within = |a: u64, b: u64| {
        steps
            .iter()
            .enumerate()
            .filter(move |(_, &s)| s >= a as f64 && s <= b as f64)
            .map(|(i, _)| i)
    };
    match *m {
        Measure::At(None) => col.last().copied().unwrap_or(f64::NAN),
        Measure::At(Some(s)) => within(s, s).next().map_or(f64::NAN, |i| col[i]),
        Measure::Mean(a, b) => {
            let v: Vec<f64> = within(a, b).map(|i| col[i]).collect();
            v.iter().sum::<f64>() / v.len() as f64
        }
        Measure::Slope(a, b) => {
            let pts: Vec<(f64, f64)> = within(a, b).map(|i| (time[i], col[i])).collect();
            slope(&pts)
        }
        Measure::Rate(a, b) => match (within(a, a).next(), within(b, b).next()) {
            (Some(i), Some(j)) if j > i => (col[j] - col[i]) / (time[j] - time[i]),
            _ => f64::NAN,
        },
        Measure::Sd(a, b) => {
            let v: Vec<f64> = within(a, b).map(|i| col[i]).collect();
            mean_sd_ci(&v).1
        }
        Measure::Summary => f64::NAN,
    }
}

/// The least-squares slope of y against x.
fn slope(p: &[(f64, f64)]) -> f64 {
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx) * (q.0 - mx)).sum();
    sxy / sxx
}

/// Student's t at 0.975 for `df` degrees of freedom (1..=30; beyond, the normal 1.96).
fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match df {
        0 => f64::NAN,
        d if d <= 30 => T[d - 1],
        _ => 1.96,
    }
}

/// Mean, sample standard deviation and the 95 % interval of the mean.
pub fn mean_sd_ci(v: &[f64]) -> (f64, f64, f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, f64::NAN, f64::NAN, f64::NAN);
    }
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let half = t975(v.len() - 1) * sd / n.sqrt();
    (mean, sd, mean - half, mean + half)
}

/// What merge found.
pub struct Merged {
    pub cases: usize,
    pub points: usize,
}

/// `kaen sweep merge DIR`: results.csv, summary.csv and plots/ from every case's folder
/// (the sweep file is the one sweep.json names, which must still be that sweep); refuses
/// a folder of another sweep and lists the cases missing.
pub fn merge(dir: &Path) -> Result<(Sweep, Merged), RunError> {
    let record: serde_json::Value = std::fs::read_to_string(dir.join("sweep.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .ok_or_else(|| {
            RunError::Refused(format!("{}: holds no sweep (no sweep.json)", dir.display()))
        })?;
    let file = record["file"].as_str().unwrap_or_default();
    let sw = Sweep::load(file)?;
    if record["sweep_key"] != sw.key.as_str() {
        return Err(RunError::Refused(format!(
            "{}: holds the runs of sweep key {}, but {file} (or its scene) has changed since: its key is now {}",
            dir.display(),
            record["sweep_key"],
            sw.key
        )));
    }
    let m = merge_runs(&sw, dir)?;
    Ok((sw, m))
}

fn merge_runs(sw: &Sweep, dir: &Path) -> Result<Merged, RunError> {
    foreign_points(sw, dir)?;
    let missing: Vec<String> = sw
        .cases
        .iter()
        .filter(|c| !done(sw, dir, c))
        .map(Case::folder)
        .collect();
    if !missing.is_empty() {
        let shown = missing
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join(", ");
        return Err(RunError::Refused(format!(
            "{}: {} of {} runs are missing: {shown}{}",
            dir.display(),
            missing.len(),
            sw.cases.len(),
            if missing.len() > 20 { ", ..." } else { "" }
        )));
    }
    let rows = sw
        .cases
        .iter()
        .map(|c| measure(dir, sw, c).map(|m| (c, m)))
        .collect::<Result<Vec<_>, _>>()?;
    write_results(sw, dir, &rows)?;
    let groups = write_summary(sw, dir, &rows)?;
    draw(sw, dir, &groups)?;
    Ok(Merged {
        cases: rows.len(),
        points: groups.len(),
    })
}

/// A case folder whose point.json names another sweep.
fn foreign_points(sw: &Sweep, dir: &Path) -> Result<(), RunError> {
    for e in std::fs::read_dir(dir.join("points"))
        .map_err(io(dir))?
        .flatten()
    {
        let p = e.path().join(POINT_FILE);
        let Ok(t) = std::fs::read_to_string(&p) else {
            continue;
        };
        let v: serde_json::Value = serde_json::from_str(&t).unwrap_or_default();
        if v["sweep_key"] != sw.key.as_str() {
            return Err(RunError::Refused(format!(
                "{}: is a run of another sweep (sweep key {}, this one {})",
                e.path().display(),
                v["sweep_key"],
                sw.key
            )));
        }
    }
    Ok(())
}

type Row<'a> = (&'a Case, (String, Vec<f64>));

fn write_results(sw: &Sweep, dir: &Path, rows: &[Row]) -> Result<(), RunError> {
    let mut header: Vec<String> = vec!["point".into(), "seed".into()];
    header.extend(sw.keys.iter().cloned());
    header.push("hash".into());
    header.extend(sw.stats.iter().map(|s| s.name.clone()));
    let mut lines = vec![header];
    for (c, (hash, vals)) in rows {
        let mut l = vec![c.point.to_string(), c.seed.to_string()];
        l.extend(c.values.iter().map(|v| v.clone().unwrap_or_default()));
        l.push(hash.clone());
        l.extend(vals.iter().map(|v| fmt(*v)));
        lines.push(l);
    }
    write_csv(&dir.join("results.csv"), &lines)
}

/// Per point: its values and, per statistic, (mean, sd, lo, hi) over the seeds.
pub type Groups = Vec<(Vec<Option<String>>, Vec<(f64, f64, f64, f64)>, usize)>;

fn write_summary(sw: &Sweep, dir: &Path, rows: &[Row]) -> Result<Groups, RunError> {
    // Per point: its values, and per statistic the seeds' values.
    type PerPoint = (Vec<Option<String>>, Vec<Vec<f64>>);
    let mut by_point: BTreeMap<usize, PerPoint> = BTreeMap::new();
    for (c, (_, vals)) in rows {
        let e = by_point
            .entry(c.point)
            .or_insert_with(|| (c.values.clone(), vec![Vec::new(); vals.len()]));
        for (i, v) in vals.iter().enumerate() {
            e.1[i].push(*v);
        }
    }
    let mut header: Vec<String> = vec!["point".into()];
    header.extend(sw.keys.iter().cloned());
    header.push("seeds".into());
    for s in &sw.stats {
        for part in ["mean", "sd", "ci95_lo", "ci95_hi"] {
            header.push(format!("{}_{part}", s.name));
        }
    }
    let mut lines = vec![header];
    let mut groups = Vec::new();
    for (p, (values, per_stat)) in &by_point {
        let n = per_stat.first().map_or(0, Vec::len);
        let mut l = vec![p.to_string()];
        l.extend(values.iter().map(|v| v.clone().unwrap_or_default()));
        l.push(n.to_string());
        let stats: Vec<_> = per_stat.iter().map(|v| mean_sd_ci(v)).collect();
        for &(m, sd, lo, hi) in &stats {
            l.extend([m, sd, lo, hi].iter().map(|x| fmt(*x)));
        }
        lines.push(l);
        groups.push((values.clone(), stats, n));
    }
    write_csv(&dir.join("summary.csv"), &lines)?;
    Ok(groups)
}

fn write_csv(path: &Path, lines: &[Vec<String>]) -> Result<(), RunError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for l in lines {
        w.write_record(l).map_err(|e| RunError::Io(e.to_string()))?;
    }
    let bytes = w.into_inner().map_err(|e| RunError::Io(e.to_string()))?;
    let tmp = path.with_extension("csv.partial");
    std::fs::write(&tmp, bytes).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// `kaen sweep slurm`: an sbatch array script for the cases, a merge job after it, and a
/// script that submits both; returns the folder they are in.
pub struct SlurmOpts {
    pub shards: usize,
    pub partition: Option<String>,
    pub time: Option<String>,
    pub mem: Option<String>,
}

pub fn slurm(sw: &Sweep, dir: &Path, o: &SlurmOpts) -> Result<PathBuf, RunError> {
    let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    prepare(sw, dir)?;
    let dir = abs(dir);
    let sdir = dir.join("slurm");
    std::fs::create_dir_all(&sdir).map_err(io(&sdir))?;
    let kaen = std::env::current_exe().map_err(|e| RunError::Io(e.to_string()))?;
    let cwd = std::env::current_dir().map_err(|e| RunError::Io(e.to_string()))?;
    let sweep = abs(Path::new(&sw.file));
    let mut head = vec![
        "#!/bin/bash".to_string(),
        format!("#SBATCH --chdir=\"{}\"", cwd.display()),
    ];
    for (flag, v) in [
        ("partition", &o.partition),
        ("time", &o.time),
        ("mem", &o.mem),
    ] {
        if let Some(v) = v {
            head.push(format!("#SBATCH --{flag}={v}"));
        }
    }
    let q = |p: &Path| format!("'{}'", p.display().to_string().replace('\'', "'\\''"));
    let run = [
        head.clone(),
        vec![
            format!("#SBATCH --job-name=kaen-{}", sw.name),
            format!("#SBATCH --array=0-{}", o.shards - 1),
            format!("#SBATCH --output=\"{}/run-%A_%a.out\"", sdir.display()),
            "set -euo pipefail".into(),
            format!(
                "exec {} sweep run {} --out {} --shard \"$SLURM_ARRAY_TASK_ID/{}\"",
                q(&kaen),
                q(&sweep),
                q(&dir),
                o.shards
            ),
        ],
    ]
    .concat();
    let merge = [
        head,
        vec![
            format!("#SBATCH --job-name=kaen-{}-merge", sw.name),
            format!("#SBATCH --output=\"{}/merge-%j.out\"", sdir.display()),
            "set -euo pipefail".into(),
            format!("exec {} sweep merge {}", q(&kaen), q(&dir)),
        ],
    ]
    .concat();
    let submit = [
        "#!/bin/bash".to_string(),
        "# Submits the sweep's array job and, after it succeeds, its merge.".into(),
        "set -euo pipefail".into(),
        format!("array=$(sbatch --parsable {})", q(&sdir.join("run.sbatch"))),
        "array=${array%%;*}".into(),
        format!(
            "merge=$(sbatch --parsable --dependency=afterok:\"$array\" {})",
            q(&sdir.join("merge.sbatch"))
        ),
        "merge=${merge%%;*}".into(),
        "echo \"array=$array merge=$merge\"".into(),
    ];
    for (name, lines) in [
        ("run.sbatch", run),
        ("merge.sbatch", merge),
        ("submit.sh", submit.to_vec()),
    ] {
        let p = sdir.join(name);
        std::fs::write(&p, lines.join("\n") + "\n").map_err(io(&p))?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let _ = std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755));
        }
    }
    Ok(sdir)
}

/// plots/STAT_vs_KEY.png and .svg: each statistic's mean over the seeds, with its 95 %
/// interval, against each swept key with numeric values (a series for each combination of
/// the other keys).
fn draw(sw: &Sweep, dir: &Path, groups: &Groups) -> Result<(), RunError> {
    use super::plot::{save, Chart, Figure, Panel, Series};
    let pdir = dir.join("plots");
    std::fs::create_dir_all(&pdir).map_err(io(&pdir))?;
    for (k, key) in sw.keys.iter().enumerate() {
        let x_of = |g: &(Vec<Option<String>>, _, usize)| -> Option<f64> {
            g.0[k].as_ref().and_then(|v| v.parse::<f64>().ok())
        };
        if groups.iter().all(|g| x_of(g).is_none()) {
            continue;
        }
        for (s, stat) in sw.stats.iter().enumerate() {
            // In the order the points first give them (the grid's order), not by text.
            #[allow(clippy::type_complexity)]
            let mut by_rest: Vec<(String, (Vec<(f64, f64)>, Vec<(f64, f64, f64)>))> = Vec::new();
            for g in groups {
                let Some(x) = x_of(g) else { continue };
                let rest: Vec<String> = sw
                    .keys
                    .iter()
                    .zip(&g.0)
                    .enumerate()
                    .filter(|(i, (_, v))| *i != k && v.is_some())
                    .map(|(_, (kk, v))| format!("{kk} = {}", v.clone().unwrap_or_default()))
                    .collect();
                let label = rest.join(", ");
                let at = match by_rest.iter().position(|r| r.0 == label) {
                    Some(at) => at,
                    None => {
                        by_rest.push((label, Default::default()));
                        by_rest.len() - 1
                    }
                };
                let e = &mut by_rest[at].1;
                let (m, _, lo, hi) = g.1[s];
                e.0.push((x, m));
                if lo.is_finite() && hi.is_finite() {
                    e.1.push((x, lo, hi));
                }
            }
            let mut series = Vec::new();
            for (i, (label, (mut pts, bars))) in by_rest.into_iter().enumerate() {
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let name = if label.is_empty() {
                    "mean over seeds".to_string()
                } else {
                    label
                };
                series.push(Series::line(name, pts).color(i));
                series.push(Series::intervals("", &bars).color(i));
            }
            let chart = Chart {
                title: format!("{}: {} against {key}", sw.name, stat.name),
                x_label: key.clone(),
                y_label: format!("{} (mean, 95 % interval over seeds)", stat.name),
                series,
                ..Chart::default()
            };
            let fig = Figure::single(Panel::Chart(Box::new(chart)), (900, 560));
            let stem = pdir.join(format!("{}_vs_{}", stat.name, file_word(key)));
            save(&stem, &fig).map_err(RunError::Io)?;
        }
    }
    Ok(())
}

/// A key as a file name: `fuel[0].lambda` -> `fuel_0_lambda`.
fn file_word(k: &str) -> String {
    let w: String = k
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    w.split('_')
        .filter(|p| !p.is_empty())
        .collect::<Vec<_>>()
        .join("_")
}

#[cfg(test)]
mod tests {
    use super::{each_alone, RunError};
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

    /// `each_alone` runs every item once, at most `threads` at a time, each on a pool of
    /// one thread (a case's parallel passes stay on it), and returns an item's failure.
    #[test]
    fn each_alone_runs_threads_at_a_time() {
        let items: Vec<usize> = (0..24).collect();
        let (now, most) = (AtomicUsize::new(0), AtomicUsize::new(0));
        let seen: Vec<AtomicUsize> = items.iter().map(|_| AtomicUsize::new(0)).collect();
        let r = each_alone(&items, 3, |&i| {
            most.fetch_max(now.fetch_add(1, SeqCst) + 1, SeqCst);
            seen[i].fetch_add(1, SeqCst);
            // A pass of the case: parallel work, on the case's own thread.
            assert_eq!(rayon::current_num_threads(), 1);
            let sum: u64 = (0..20_000u64).into_par_iter().map(|x| x % 7).sum();
            assert!(sum > 0);
            std::thread::sleep(std::time::Duration::from_millis(4));
            now.fetch_sub(1, SeqCst);
            Ok(())
        });
        assert!(r.is_ok());
        assert!(seen.iter().all(|n| n.load(SeqCst) == 1), "each item once");
        let most = most.load(SeqCst);
        assert!((2..=3).contains(&most), "{most} items at once");
        let r = each_alone(&items, 3, |&i| match i {
            7 => Err(RunError::Refused(format!("item {i}"))),
            _ => Ok(()),
        });
        assert_eq!(r.map_err(|e| e.to_string()), Err("item 7".to_string()));
    }
}
