//! The experiment runner: a scene in, per-step statistics (CSV), traces, a summary and plots
//! out. Everything is written into `<out>.partial-<pid>` and moved into place only when the
//! run has finished, so a failed run never leaves a half-written output directory.

pub mod checkpoint;
mod csvfile;
pub mod plot;
mod progress;
pub mod radius_law;
mod record;
pub use record::Recorded;
pub mod stats;
mod traces;

use crate::hash::hex;
use crate::num::Real;
use crate::scene::params::Params;
use crate::scene::{Scene, SceneError};
use crate::step::{Engine, Pass};
use progress::Progress;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Debug, Default)]
pub struct RunOpts {
    pub out: PathBuf,
    pub progress: bool,
    /// Replace an existing folder that kaen did not write (never the protected ones: see
    /// [`outdir`]).
    pub force: bool,
    /// Write the particle and vortex state as NPZ every this many steps (`dumps/`).
    pub dump_every: Option<u64>,
    /// Write a checkpoint every this many steps (`checkpoints/`; see [`checkpoint`]).
    pub checkpoint_every: Option<u64>,
    /// The scene's text and overrides, which checkpoints keep (None: the scene file is
    /// read again when the first checkpoint is written).
    pub source: Option<checkpoint::SceneSource>,
}

#[derive(Debug)]
pub enum RunError {
    /// The scene cannot run in the chosen format (exit status 2).
    Scene(SceneError),
    /// Writing the outputs failed (exit status 1).
    Io(String),
    /// The output path may not be written or replaced (exit status 2): see [`outdir`].
    Refused(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Scene(e) => write!(f, "{e}"),
            RunError::Io(e) | RunError::Refused(e) => write!(f, "{e}"),
        }
    }
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub final_hash: u64,
    pub saturations: u64,
    pub summary: serde_json::Value,
    /// The exit status of the signal that stopped the run early (130 SIGINT, 143 SIGTERM);
    /// its outputs are whole up to the last step done, and summary.json says so.
    pub interrupted: Option<u8>,
}

fn io<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

/// Runs a scene (in its own number format) and writes its outputs.
pub fn run(scene: &Scene, opts: &RunOpts) -> Result<RunResult, RunError> {
    crate::with_numeric!(scene.numeric, N => {
        let params = Params::<N>::from_scene(scene).map_err(RunError::Scene)?;
        run_typed::<N>(scene, params, opts)
    })
}

/// The final state hash after the scene's steps, with no output written.
pub fn hash_only(scene: &Scene) -> Result<u64, SceneError> {
    crate::step::final_hash(scene, crate::num::vector::Kernels::default_for_run())
}

/// One frame at `step` (the scene's `[render]`, or its defaults): runs the steps, keeping
/// the last `exposure` steps' streamlines, and writes the PNG; returns its hash. An existing
/// `out` is replaced only if it is a PNG kaen wrote, or with `force` (never a folder).
pub fn render_one(scene: &Scene, step: u64, out: &Path, force: bool) -> Result<u64, RunError> {
    outdir::check_file(out, force, plot::is_kaen_png)?;
    crate::with_numeric!(scene.numeric, N => {
        let params = Params::<N>::from_scene(scene).map_err(RunError::Scene)?;
        let opts = scene.render.clone().unwrap_or_else(|| crate::render::RenderOpts::default_for(&scene.domain));
        let mut eng = Engine::new(params);
        let mut ex = frames::Exposure::new(opts, &eng);
        for _ in 0..step {
            ex.before_step(&eng.world);
            eng.step();
            ex.after_step(&eng.world);
        }
        let f = ex.frame(&eng);
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io(dir))?;
        }
        let tmp = out.with_extension(format!("partial-{}", std::process::id()));
        plot::write_png(&tmp, f.width, f.height, &f.rgb).map_err(RunError::Io)?;
        std::fs::rename(&tmp, out).map_err(io(out))?;
        Ok(f.hash())
    })
}

/// The pass listing of `kaen run --explain`.
pub fn explain(scene: &Scene) -> Result<String, SceneError> {
    crate::with_numeric!(scene.numeric, N => {
        let params = Params::<N>::from_scene(scene)?;
        let eng = Engine::new(params);
        let peak = crate::scene::budget::Peak::of(scene, &scene.rate_locs);
        Ok(format!(
            "scene {} ({} steps, {}, {} substep(s), {} kernels):\n{}approximations: {}\nat most {} live particles and {} live vortices (limit {}, --max-particles)\n{}",
            scene.name,
            scene.steps,
            N::NAME,
            scene.substeps,
            eng.kernels.name(),
            eng.plan.explain(),
            scene.approx.describe(),
            peak.particles,
            peak.vortices,
            scene.max_particles,
            constants_table(&eng.params),
        ))
    })
}

fn run_typed<N: Real>(
    scene: &Scene,
    params: Params<N>,
    opts: &RunOpts,
) -> Result<RunResult, RunError> {
    let guard = outdir::Guard {
        force: opts.force,
        inputs: vec![PathBuf::from(&scene.file)],
    };
    let source = match (&opts.source, opts.checkpoint_every) {
        (Some(s), _) => Some(s.clone()),
        (None, Some(_)) => Some(checkpoint::SceneSource {
            file: scene.file.clone(),
            text: std::fs::read_to_string(&scene.file).map_err(io(Path::new(&scene.file)))?,
            overrides: checkpoint::Overrides::default(),
        }),
        (None, None) => None,
    };
    let opts = RunOpts {
        source,
        ..opts.clone()
    };
    outdir::write_into(&opts.out, guard, |dir| {
        write_run::<N>(scene, Start::Fresh(Box::new(params)), dir, &opts)
    })
}

/// Where a run starts: at step 0, or at a checkpoint (the engine and what was recorded).
enum Start<N: Real> {
    Fresh(Box<Params<N>>),
    Resume(Box<(Engine<N>, record::Recorded)>),
}

/// Continues the run in `dir` from its checkpoint at step `from` (default: the last), to
/// the scene's steps or `steps`: every CSV cut back to the checkpoint and appended to, the
/// plots, frames and summary made again. The run is continued where it is; a folder left
/// by a run that was killed (`<out>.partial-<pid>`) is then moved into place as a finished
/// run would have been.
pub fn resume(
    dir: &Path,
    steps: Option<u64>,
    from: Option<u64>,
    progress: bool,
) -> Result<(Scene, RunResult, PathBuf), RunError> {
    if !outdir::is_kaen_output(dir) {
        let msg = format!("{}: is not a folder kaen wrote", dir.display());
        return Err(RunError::Refused(msg));
    }
    if let Some(pid) = outdir::live_writer(dir) {
        let msg = format!(
            "{}: process {pid} is still writing it; resume it once that run has ended",
            dir.display()
        );
        return Err(RunError::Refused(msg));
    }
    let all = checkpoint::list(dir);
    let chosen = match from {
        None => all.last(),
        Some(s) => all.iter().find(|c| c.0 == s),
    };
    let Some((_, path)) = chosen else {
        let have: Vec<String> = all.iter().map(|c| c.0.to_string()).collect();
        let msg = match (from, have.is_empty()) {
            (Some(s), false) => {
                format!("has no checkpoint at step {s} (it has {})", have.join(", "))
            }
            // Without --from only an empty list has no last checkpoint.
            _ => "has no checkpoints (run it with --checkpoint-every K)".to_string(),
        };
        return Err(RunError::Refused(format!("{}: {msg}", dir.display())));
    };
    let ck = checkpoint::read(path)?;
    let mut source = checkpoint::read_scene_record(dir)?;
    if let Some(n) = steps {
        source.overrides.steps = Some(n);
    }
    let scene = source.load().map_err(RunError::Scene)?;
    if scene.steps < ck.header.step {
        let msg = format!(
            "{}: --steps {} is before the checkpoint's step {}",
            dir.display(),
            scene.steps,
            ck.header.step
        );
        return Err(RunError::Refused(msg));
    }
    let opts = RunOpts {
        out: dir.to_path_buf(),
        progress,
        force: false,
        dump_every: ck.header.dump_every,
        checkpoint_every: ck.header.checkpoint_every,
        source: Some(source),
    };
    let result = crate::with_numeric!(scene.numeric, N => {
        ck.check(&scene, N::NAME)?;
        let params = Params::<N>::from_scene(&scene).map_err(RunError::Scene)?;
        let eng = ck.engine(params)?;
        ck.check_rewind(dir)?;
        ck.rewind(dir)?;
        write_run::<N>(&scene, Start::Resume(Box::new((eng, ck.recorded))), dir, &opts)
    })?;
    let at = outdir::publish_resumed(dir, &scene.file)?;
    Ok((scene, result, at))
}

fn write_run<N: Real>(
    scene: &Scene,
    start: Start<N>,
    dir: &Path,
    opts: &RunOpts,
) -> Result<RunResult, RunError> {
    let plots_dir = dir.join("plots");
    std::fs::create_dir_all(&plots_dir).map_err(io(&plots_dir))?;
    let (mut eng, recorded) = match start {
        Start::Fresh(p) => (Engine::new(*p), None),
        Start::Resume(b) => {
            let (e, r) = *b;
            (e, Some(r))
        }
    };
    let resumed_from = recorded.as_ref().map(|_| eng.world.step);
    let steps = eng.params.steps;
    let mut rec = record::Recorder::open(dir, &eng.params, recorded.is_some())?;
    let mut frames_state = None;
    if let Some(mut r) = recorded {
        frames_state = Some(r.frames.take().unwrap_or_default());
        rec.restore(r, &eng);
    }
    let mut frames = match &scene.render {
        Some(o) => Some(frames::FrameWriter::open(
            dir,
            o.clone(),
            &eng,
            frames_state,
        )?),
        None => None,
    };
    if let (Some(_), Some(source)) = (opts.checkpoint_every, &opts.source) {
        checkpoint::write_scene_record(dir, source)?;
    }
    let bar = Progress::new(&scene.name, steps, opts.progress);
    let started = Instant::now();
    let mut interrupted = None;
    while eng.world.step < steps {
        // Between steps: a signal stops the run with every output at a whole step.
        interrupted = interrupt::requested();
        if interrupted.is_some() {
            break;
        }
        if let Some(f) = &mut frames {
            f.exposure.before_step(&eng.world);
        }
        let rep = eng.step();
        if let Some(f) = &mut frames {
            f.after_step(&eng)?;
        }
        rec.after_step(&eng, rep)?;
        dump(dir, &eng.world, opts.dump_every)?;
        save_checkpoint(dir, scene, opts, &eng, &rec, frames.as_ref())?;
        let w = &eng.world;
        bar.tick(w.step, w.particles.len(), w.vortices.len());
    }
    bar.finish();
    let wall = started.elapsed().as_secs_f64();
    rec.finish(&eng)?;
    if let Some(f) = &frames {
        ridge_profile(&plots_dir, scene, f)?;
    }
    let fitted = draw_figures(&plots_dir, &eng, &rec)?;
    let mut summary = summary(scene, &eng, &rec, frames.as_ref(), fitted, wall);
    summary["interrupted"] = interrupted.is_some().into();
    summary["resumed_from"] = resumed_from.into();
    summary["checkpoints"] = checkpoint::list(dir)
        .iter()
        .map(|c| c.0)
        .collect::<Vec<_>>()
        .into();
    let sum_path = dir.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).map_err(io(&sum_path))?;
    std::fs::write(&sum_path, text + "\n").map_err(io(&sum_path))?;
    Ok(RunResult {
        final_hash: eng.world.hash(),
        saturations: eng.saturations,
        summary,
        interrupted,
    })
}

/// A checkpoint at every step that is a multiple of `opts.checkpoint_every`.
fn save_checkpoint<N: Real>(
    dir: &Path,
    scene: &Scene,
    opts: &RunOpts,
    eng: &Engine<N>,
    rec: &record::Recorder<N>,
    frames: Option<&frames::FrameWriter<N>>,
) -> Result<(), RunError> {
    let (Some(k), Some(source)) = (opts.checkpoint_every, &opts.source) else {
        return Ok(());
    };
    if !eng.world.step.is_multiple_of(k) {
        return Ok(());
    }
    let mut recorded = rec.recorded();
    recorded.frames = frames.map(|f| f.state());
    let settings = checkpoint::Settings {
        checkpoint_every: k,
        dump_every: opts.dump_every,
    };
    checkpoint::write(dir, source, settings, scene, eng, &recorded).map(|_| ())
}

/// dumps/state_NNNNNNNN.npz at every step that is a multiple of `every` (the step in eight
/// digits), written whole.
fn dump<N: Real>(
    dir: &Path,
    w: &crate::state::World<N>,
    every: Option<u64>,
) -> Result<(), RunError> {
    if !every.is_some_and(|k| w.step.is_multiple_of(k)) {
        return Ok(());
    }
    let dumps = dir.join("dumps");
    std::fs::create_dir_all(&dumps).map_err(io(&dumps))?;
    let path = dumps.join(format!("state_{:08}.npz", w.step));
    let tmp = path.with_extension("npz.partial");
    std::fs::write(&tmp, npz::npz(&npz::arrays(w))).map_err(io(&tmp))?;
    std::fs::rename(&tmp, &path).map_err(io(&path))
}

/// plots/ridge_profile.png: the cross-section of the last frame's longest streamline.
fn ridge_profile<N: Real>(
    dir: &Path,
    scene: &Scene,
    f: &frames::FrameWriter<N>,
) -> Result<(), RunError> {
    let Some(frames::RidgeProfile { sim, tent, ic }) = f.last_profile.clone() else {
        return Ok(());
    };
    let w = scene.render.as_ref().map(|o| o.w).unwrap_or(512);
    let chart = plot::Chart {
        title: "Cross-section of a streamline's ridge (figure 7)".into(),
        x_label: "distance from the streamline (pixels)".into(),
        y_label: "ridge height (intensity)".into(),
        series: vec![
            plot::Series::line("Z-buffer (pixel centres)", sim),
            plot::Series::closed_form("tent ic (1 - d/w)", tent),
        ],
        note: Some(format!("ic = {ic}, w = {} px", w as f64 / 256.0)),
        ..plot::Chart::default()
    };
    let fig = plot::Figure::single(plot::Panel::Chart(Box::new(chart)), (900, 560));
    plot::save(&dir.join("ridge_profile"), &fig)
        .map(|_| ())
        .map_err(|e| RunError::Io(format!("{}: {e}", dir.display())))
}

/// The run's figures; the fitted size exponent of eq. (2), if there were births.
fn draw_figures<N: Real>(
    dir: &Path,
    eng: &Engine<N>,
    rec: &record::Recorder<N>,
) -> Result<Option<f64>, RunError> {
    let temps: Vec<f64> = eng
        .world
        .particles
        .temp
        .iter()
        .map(|t| t.to_f64())
        .collect();
    let data = figures::RunData {
        eng,
        series: &rec.series,
        edges: &rec.edges,
        temps: &temps,
        traces: &rec.traces,
    };
    figures::draw_all(dir, &data).map_err(|e| RunError::Io(format!("{}: {e}", dir.display())))
}

/// The constants of `--explain`: each with its exact value, its value in the format and the
/// relative rounding error (the derived ones with their formula).
fn constants_table<N: Real>(p: &Params<N>) -> String {
    use crate::num::exact::show;
    let mut s = format!("constants ({}; relative rounding error):\n", N::NAME);
    for c in &p.constants {
        let how = match c.formula.is_empty() {
            true => String::new(),
            false => format!("  = {}", c.formula),
        };
        s.push_str(&format!(
            "    {:<34} {:>14} -> {:<14} {:>8.1e}{how}\n",
            c.name,
            show(&c.exact),
            show(&c.value),
            c.rel_err()
        ));
    }
    s
}

/// Every scene value and derived constant: its exact value, its value in the run's format
/// and the relative rounding error.
fn constants_json<N: Real>(p: &Params<N>) -> serde_json::Value {
    use crate::num::exact::round_f64;
    p.constants
        .iter()
        .map(|c| {
            serde_json::json!({
                "name": c.name,
                "from": c.keys,
                "formula": c.formula,
                "exact": round_f64(&c.exact),
                "value": round_f64(&c.value),
                "relative_error": c.rel_err(),
            })
        })
        .collect()
}

/// summary.json's layout version: 2 added schema_version, provenance, scene_resolved,
/// interrupted and last_step; 3 added resumed_from and checkpoints.
pub const SUMMARY_SCHEMA: u32 = 3;

/// summary.json.
fn summary<N: Real>(
    scene: &Scene,
    eng: &Engine<N>,
    rec: &record::Recorder<N>,
    frames: Option<&frames::FrameWriter<N>>,
    fitted: Option<f64>,
    wall: f64,
) -> serde_json::Value {
    let mut pass_seconds = serde_json::Map::new();
    for (p, _) in &eng.plan.passes {
        pass_seconds.insert(
            p.name().to_string(),
            serde_json::json!(eng.pass_time[p.index()].as_secs_f64()),
        );
    }
    let series = &rec.series;
    let by_pass: serde_json::Map<String, serde_json::Value> = eng
        .plan
        .passes
        .iter()
        .map(|(p, _)| (p.name().to_string(), eng.pass_saturations[p.index()].into()))
        .collect();
    serde_json::json!({
        "schema_version": SUMMARY_SCHEMA,
        "scene": scene.name,
        "file": scene.file,
        "seed": scene.seed,
        "numeric": N::NAME,
        "steps": eng.params.steps,
        "last_step": eng.world.step,
        "dt": scene.dt.d.to_string(),
        "substeps": scene.substeps,
        "approximations": scene.approx,
        "final_hash": hex(eng.world.hash()),
        "kaen_version": env!("CARGO_PKG_VERSION"),
        "saturations": eng.saturations,
        "saturations_by_pass": by_pass,
        "render_saturations": frames.map(|f| f.clamped).unwrap_or(0),
        "dt_effective": eng.params.motion.dt.to_f64(),
        "constants": constants_json(&eng.params),
        "threads": rayon::current_num_threads(),
        "kernels": eng.kernels.name(),
        "render_kernels": frames.map(|f| f.kernels_json()),
        "particles_final": eng.world.particles.len(),
        "vortices_final": eng.world.vortices.len(),
        "particle_births": series.particle_births,
        "vortex_births": series.birth_radii.len(),
        "fitted_size_exponent": fitted,
        "passes": eng.plan.passes.iter().map(|(p, _)| p.name()).collect::<Vec<_>>(),
        "not_run": Pass::ALL.iter().filter(|p| !eng.plan.has(**p)).map(|p| p.name()).collect::<Vec<_>>(),
        "pass_seconds": pass_seconds,
        "frames": frames.map(|f| f.hashes.iter().map(|(s, h)| serde_json::json!({"step": s, "hash": hex(*h)})).collect::<Vec<_>>()).unwrap_or_default(),
        "wall_seconds": wall,
        "provenance": provenance::provenance(eng.kernels.name()),
        "scene_resolved": serde_json::to_value(scene).unwrap_or_default(),
    })
}

pub mod diff;
mod figures;
pub mod frames;
pub mod interrupt;
pub mod npz;
pub mod outdir;
pub mod paper;
mod provenance;
pub mod scaling;
pub mod study;
pub mod sweep;
