//! `kaen figures`: the paper's figures redrawn from figure scenes (`experiments/figNN_*.toml`),
//! each beside the equation it illustrates and with its measured deviation from it. Every
//! figure is written as PNG and SVG; `index.html` and `index.md` list them with a caption,
//! the equation and the deviation; `deviations.csv` holds the numbers.
//!
//! A figure is an [`Entry`]: its scenes, its words and a function that runs the scenes and
//! draws. The functions live by subject: `field` (figures 1-4 and the birth law), `kernel`
//! (5), `heat` (6), `picture` (7, 8), `regions` (9, 10, 12), `obstacles` (11, 13).

mod field;
mod heat;
mod index;
mod kernel;
pub mod look;
mod obstacles;
mod picture;
mod regions;

use super::plot::{self, Figure, Image};
use super::{outdir, RunError};
use crate::render::composite::Frame;
use crate::scene::{self, Scene};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `kaen figures` was asked for.
#[derive(Clone, Debug)]
pub struct FiguresOpts {
    pub out: PathBuf,
    /// Only the figures whose name starts with this (`fig08`, `fig08_composite`, `births`).
    pub only: Option<String>,
    /// Fewer steps and smaller frames (the test suite's size); the bounds still hold.
    pub quick: bool,
    /// Where the figure scenes are.
    pub experiments: PathBuf,
    pub force: bool,
    pub progress: bool,
    /// `--set KEY=VALUE` overrides, applied to every figure scene.
    pub sets: Vec<String>,
}

/// How far a figure's measured quantity lies from its formula.
#[derive(Clone, Debug)]
pub struct Deviation {
    pub quantity: String,
    pub unit: String,
    pub max: f64,
    pub rms: f64,
    /// The largest `max` the figure's reasoning allows (docs/figures.md says why).
    pub bound: f64,
}

impl Deviation {
    pub fn new(quantity: &str, unit: &str, (max, rms): (f64, f64), bound: f64) -> Deviation {
        Deviation {
            quantity: quantity.into(),
            unit: unit.into(),
            max,
            rms,
            bound,
        }
    }

    pub fn within(&self) -> bool {
        self.max <= self.bound
    }

    pub fn describe(&self) -> String {
        format!(
            "{}: max {} RMS {} {} (bound {})",
            self.quantity,
            sig(self.max),
            sig(self.rms),
            self.unit,
            sig(self.bound)
        )
    }
}

/// Three significant digits.
pub fn sig(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&v.abs()) {
        let d = (2 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{v:.2e}")
    }
}

/// A drawn figure and what it measured.
pub struct Made {
    pub figure: Figure,
    pub deviations: Vec<Deviation>,
    /// Measured facts stated in the caption (a displacement, a ratio, a hash).
    pub facts: Vec<String>,
}

/// The figure scenes, loaded, and the size asked for.
pub struct Ctx {
    pub scenes: Vec<Scene>,
    pub quick: bool,
}

impl Ctx {
    /// `full` steps, or `quick` of them in the quick mode.
    pub fn steps(&self, full: u64, quick: u64) -> u64 {
        if self.quick {
            quick.min(full)
        } else {
            full
        }
    }
}

/// One of the paper's figures.
pub struct Entry {
    pub name: &'static str,
    /// Scene files under `experiments/`.
    pub scenes: &'static [&'static str],
    pub title: &'static str,
    /// What the paper's figure shows and what this one draws, in our words.
    pub caption: &'static str,
    pub equation: &'static str,
    make: fn(&Ctx) -> Result<Made, RunError>,
}

/// Runs `$f::<N>(cx, scene)` in the number format of the entry's first scene.
macro_rules! typed {
    ($f:ident) => {
        |cx: &$crate::run::paper::Ctx| {
            let sc = &cx.scenes[0];
            $crate::with_numeric!(sc.numeric, N => $f::<N>(cx))
        }
    };
}
pub(crate) use typed;

/// Every figure, in the paper's order.
pub fn entries() -> Vec<Entry> {
    let mut v = field::entries();
    v.extend(kernel::entries());
    v.extend(heat::entries());
    v.extend(picture::entries());
    v.extend(regions::entries());
    v.extend(obstacles::entries());
    v.sort_by_key(|e| e.name);
    v
}

/// What a figure came to: its files and its deviations.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub name: &'static str,
    pub title: &'static str,
    pub caption: &'static str,
    pub equation: &'static str,
    pub files: Vec<PathBuf>,
    pub deviations: Vec<Deviation>,
    pub facts: Vec<String>,
    pub seconds: f64,
}

/// Runs the figures asked for and writes them, the index and deviations.csv into a fresh
/// output folder (see [`outdir`]).
pub fn figures(o: &FiguresOpts) -> Result<Vec<Outcome>, RunError> {
    let chosen: Vec<Entry> = entries()
        .into_iter()
        .filter(|e| o.only.as_deref().is_none_or(|p| e.name.starts_with(p)))
        .collect();
    if chosen.is_empty() {
        let names: Vec<&str> = entries().iter().map(|e| e.name).collect();
        return Err(RunError::Refused(format!(
            "--only {}: no such figure (the figures are {})",
            o.only.as_deref().unwrap_or(""),
            names.join(", ")
        )));
    }
    // Every scene is loaded (and so checked) before anything is written.
    let mut loaded = Vec::new();
    for e in &chosen {
        let scenes = e
            .scenes
            .iter()
            .map(|s| scene::load_file_with(&o.experiments.join(s).to_string_lossy(), &o.sets))
            .collect::<Result<Vec<_>, _>>()
            .map_err(RunError::Scene)?;
        loaded.push(scenes);
    }
    let inputs = chosen
        .iter()
        .flat_map(|e| e.scenes.iter().map(|s| o.experiments.join(s)))
        .collect();
    let guard = outdir::Guard {
        force: o.force,
        inputs,
    };
    outdir::write_into(&o.out, guard, |dir| {
        let mut done = Vec::new();
        for (k, (e, scenes)) in chosen.iter().zip(loaded).enumerate() {
            let cx = Ctx {
                scenes,
                quick: o.quick,
            };
            let out = draw_one(dir, e, &cx)?;
            if o.progress {
                eprintln!(
                    "kaen: figures: {} ({}/{}) {}",
                    e.name,
                    k + 1,
                    chosen.len(),
                    summary(&out)
                );
            }
            done.push(out);
        }
        index::write(dir, &done, o.quick)?;
        Ok(done)
    })
}

fn summary(o: &Outcome) -> String {
    let worst = o.deviations.iter().map(|d| {
        format!(
            "{} {}",
            d.quantity,
            if d.within() {
                "within bound"
            } else {
                "OVER BOUND"
            }
        )
    });
    format!(
        "{:.1} s; {}",
        o.seconds,
        worst.collect::<Vec<_>>().join(", ")
    )
}

fn draw_one(dir: &Path, e: &Entry, cx: &Ctx) -> Result<Outcome, RunError> {
    let t = Instant::now();
    let mut made = (e.make)(cx)?;
    made.figure.title = format!("{}: {}", e.name, e.title);
    let files = plot::save(&dir.join(e.name), &made.figure).map_err(RunError::Io)?;
    Ok(Outcome {
        name: e.name,
        title: e.title,
        caption: e.caption,
        equation: e.equation,
        files: files
            .iter()
            .filter_map(|f| f.file_name().map(PathBuf::from))
            .collect(),
        deviations: made.deviations,
        facts: made.facts,
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// A rendered frame as a figure panel.
pub fn image(caption: impl Into<String>, f: &Frame) -> Image {
    Image {
        caption: caption.into(),
        width: f.width,
        height: f.height,
        rgb: f.rgb.clone(),
    }
}
