//! Figures 7 and 8: streamlines drawn as ridge lines, and flame and smoke composited by
//! eq. (15).

use super::look::{look, tip_change, Look};
use super::{image, typed, Ctx, Deviation, Entry, Made};
use crate::num::Real;
use crate::render::composite::compose;
use crate::render::RenderOpts;
use crate::run::frames::{profile, Exposure};
use crate::run::plot::chart::deviation;
use crate::run::plot::{Chart, Figure, Panel, Series};
use crate::run::RunError;
use crate::scene::params::Params;
use crate::step::Engine;

pub fn entries() -> Vec<Entry> {
    vec![
        Entry {
            name: "campfire",
            scenes: &["campfire.toml"],
            title: "the main job: a campfire",
            caption: "The shipped campfire (the README's picture): flames over a bed of embers in a \
                      turbulent vortex field, rendered as ridge lines and composited with the smoke \
                      the cooling flames turn into (rule (3)'). Three frames, and what the look \
                      measures say of them: how much of the flame's outline is lit, how much of \
                      its heart is yellow to white (yellow in the panels' titles) and of its edge \
                      red, for how many base widths \
                      (w) and for what share of its height (h) its sides stay straight (a \
                      tongue narrows within one width and within three fifths of its height; a column \
                      keeps them for more widths, a squat block for all its height), and how \
                      far its tips move between frames.",
            equation: "the look of a flame: a lit body, a hot heart, red edges, a tongue's taper, moving tips",
            make: typed!(campfire),
        },
        Entry {
            name: "fig07_ridge",
            scenes: &["fig07_ridge.toml"],
            title: "streamlines as ridge lines",
            caption: "The paper's figure 7: each particle's motion over a step is a unit \
                      streamline, drawn as a ridge line: intensity ic on the line falling \
                      linearly to 0 at the skirt's half-width w, with cones at the ends, the \
                      highest ridge winning where they overlap. Left: a frame of a steady \
                      stream; right: the ridge's cross-section through a streamline's middle in \
                      the (unfiltered) buffer against the tent ic (1 - d/w).",
            equation: "ridge height ic (1 - d/w) for d < w",
            make: typed!(fig07),
        },
        Entry {
            name: "fig08_composite",
            scenes: &["fig08_composite.toml"],
            title: "flame and smoke composited by eq. (15)",
            caption: "The paper's figure 8: flame and smoke are rendered separately and \
                      composited; smoke in front of a flame lets through the fraction t = 1 - kH \
                      of its light (H the smoke's ridge height), hiding it where kH >= 1. Top: the \
                      frame, the same step with the smoke layer left out (the control: the same \
                      flames), and the smoke layer alone. Bottom: in every pixel where smoke lies \
                      over flame light, the light that came through, (frame - smoke) / control, \
                      against t.",
            equation: "eq. (15): c = t c_flame + c_smoke, t = max(0, 1 - k H)",
            make: typed!(fig08),
        },
    ]
}

/// The scene's render options (or the defaults).
fn opts(cx: &Ctx, k: usize) -> RenderOpts {
    let sc = &cx.scenes[k];
    sc.render
        .clone()
        .unwrap_or_else(|| RenderOpts::default_for(&sc.domain))
}

/// Runs `steps` steps keeping the streamlines of the last `exposure`.
fn expose<N: Real>(cx: &Ctx, steps: u64) -> Result<(Engine<N>, Exposure<N>), RunError> {
    let p = Params::<N>::from_scene(&cx.scenes[0]).map_err(RunError::Scene)?;
    let mut eng = Engine::new(p);
    let mut ex = Exposure::new(opts(cx, 0), &eng);
    for _ in 0..steps {
        ex.before_step(&eng.world);
        eng.step();
        ex.after_step(&eng.world);
    }
    Ok((eng, ex))
}

fn fig07<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let steps = cx.scenes[0].steps;
    let (eng, ex) = expose::<N>(cx, steps)?;
    let (frame, flame, _, longest) = ex.layers(&eng);
    let seg = longest.ok_or_else(|| {
        RunError::Io(format!(
            "{}: no streamline in the last step",
            cx.scenes[0].file
        ))
    })?;
    let w = ex.opts.w;
    let (sim, tent) = profile(&flame, &seg, w);
    // The tent at each sampled pixel centre's own distance.
    let wf = w as f64 / crate::render::SUB as f64;
    let ic = seg.ic as f64;
    let at = |d: f64| (ic * (1.0 - d.abs() / wf)).max(0.0);
    let got: Vec<f64> = sim.iter().map(|p| p.1 / ic).collect();
    let want: Vec<f64> = sim.iter().map(|p| at(p.0) / ic).collect();
    let dev = deviation(&got, &want);
    let chart = Chart {
        title: "cross-section of a ridge".into(),
        x_label: "distance from the streamline (pixels)".into(),
        y_label: "ridge height (intensity units)".into(),
        series: vec![
            Series::points("Z-buffer at pixel centres", sim),
            Series::closed_form("tent ic (1 - d/w)", tent),
        ],
        marks: vec![(-wf, "-w".into()), (wf, "w".into())],
        note: Some(format!(
            "ic = {}, w = {wf} px; deviation / ic: max {:.2e}, RMS {:.2e}",
            seg.ic, dev.0, dev.1
        )),
        ..Chart::default()
    };
    let img = image(
        format!("frame at step {steps}: a steady stream, w = {wf} px"),
        &frame,
    );
    let size = (img.width.max(640) + 40, img.height.max(560) + 40);
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels: vec![Panel::Image(img), Panel::Chart(Box::new(chart))],
            cols: 2,
            panel_size: size,
        },
        // Distances are in 1/256 pixel and heights in whole units: the tent is met to a
        // distance step (1/(256 w) of ic) plus one unit of height.
        deviations: vec![Deviation::new(
            "ridge cross-section against the tent, relative to ic",
            "",
            dev,
            2.0 / (256.0 * wf) + 2.0 / ic,
        )],
        facts: vec![format!(
            "streamline {:?} to {:?} (1/256 px), ic = {}",
            seg.a, seg.b, seg.ic
        )],
    })
}

/// The light that came through smoke, against t, in every pixel where smoke lies over
/// flame light: ((frame - smoke) / control, t) per channel.
fn through(
    frame: &[u8],
    smoke_only: &[u8],
    control: &[u8],
    h: &[u32],
    k_q16: i64,
) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for (i, &hh) in h.iter().enumerate() {
        if hh == 0 {
            continue;
        }
        let t = (1.0 - k_q16 as f64 / 65536.0 * hh.min(65535) as f64 / 65535.0).clamp(0.0, 1.0);
        for c in 0..3 {
            let (f, s, b) = (frame[3 * i + c], smoke_only[3 * i + c], control[3 * i + c]);
            // Clamped channels say nothing about t; dim ones round too coarsely.
            if (48..255).contains(&b) && f < 255 {
                v.push((t, (f as f64 - s as f64) / b as f64));
            }
        }
    }
    v
}

fn fig08<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let steps = cx.steps(cx.scenes[0].steps, cx.scenes[0].steps);
    let (eng, ex) = expose::<N>(cx, steps)?;
    let o = &ex.opts;
    let parts = ex.parts(&eng);
    let n = parts.flame.len();
    let (frame, _) = compose(&parts.background, &parts.flame, &parts.smoke, o);
    let (control, _) = compose(&parts.background, &parts.flame, &vec![0; n], o);
    let (smoke_only, _) = compose(&vec![[0, 0, 0]; n], &vec![0; n], &parts.smoke, o);
    let pts = through(&frame, &smoke_only, &control, &parts.smoke, o.k_q16);
    let got: Vec<f64> = pts.iter().map(|p| p.1).collect();
    let want: Vec<f64> = pts.iter().map(|p| p.0).collect();
    let dev = deviation(&got, &want);
    let hidden = pts.iter().filter(|p| p.0 == 0.0).count();
    let mean_t = want.iter().sum::<f64>() / want.len().max(1) as f64;
    let mean_r = got.iter().sum::<f64>() / got.len().max(1) as f64;
    let chart = Chart {
        title: "light through the smoke against t = 1 - kH".into(),
        x_label: "t = max(0, 1 - k H) of the smoke in front".into(),
        y_label: "(frame - smoke) / control".into(),
        series: vec![
            Series::points(
                format!("{} channel values in the overlap", pts.len()),
                pts.clone(),
            ),
            Series::closed_form("eq. (15): the ratio is t", vec![(0.0, 0.0), (1.0, 1.0)]),
        ],
        note: Some(format!("deviation: max {:.3}, RMS {:.4}", dev.0, dev.1)),
        ..Chart::default()
    };
    let f = |rgb: Vec<u8>| crate::render::composite::Frame {
        width: o.width,
        height: o.height,
        rgb,
        clamped: 0,
    };
    let cap = |s: &str| format!("{s}, step {steps}");
    let panels = vec![
        Panel::Image(image(
            cap("(a) the frame: flame and smoke by eq. (15)"),
            &f(frame),
        )),
        Panel::Image(image(
            cap("(b) control: the smoke layer left out"),
            &f(control),
        )),
        Panel::Image(image(cap("(c) the smoke layer alone"), &f(smoke_only))),
        Panel::Chart(Box::new(chart)),
    ];
    let size = (o.width.max(560) + 40, o.height.max(420) + 40);
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels,
            cols: 2,
            panel_size: size,
        },
        // t times a channel rounds to a whole level: half a level in the frame, half in the
        // smoke's own colour, over a control of at least 48 levels.
        deviations: vec![Deviation::new("light through smoke against t", "", dev, 1.0 / 48.0)],
        facts: vec![format!(
            "{} channel values where smoke lies over flame light; mean t {:.3}, mean measured ratio {:.3}; {} fully hidden (t = 0)",
            pts.len(),
            mean_t,
            mean_r,
            hidden
        )],
    })
}

/// A frame of the exposure and its look.
fn shot<N: Real>(eng: &Engine<N>, ex: &Exposure<N>) -> (crate::render::composite::Frame, Look) {
    let p = ex.parts(eng);
    let (rgb, clamped) = compose(&p.background, &p.flame, &p.smoke, &ex.opts);
    let (own, _) = compose(&p.background, &p.flame, &vec![0; p.flame.len()], &ex.opts);
    let l = look(&p, &own, ex.opts.width as usize);
    let f = crate::render::composite::Frame {
        width: ex.opts.width,
        height: ex.opts.height,
        rgb,
        clamped,
    };
    (f, l)
}

fn campfire<N: Real>(cx: &Ctx) -> Result<Made, RunError> {
    let full = cx.scenes[0].steps;
    let steps = cx.steps(full, 200);
    let shots: Vec<u64> = (1..=3).map(|k| steps * k / 3).collect();
    let p = Params::<N>::from_scene(&cx.scenes[0]).map_err(RunError::Scene)?;
    let mut eng = Engine::new(p);
    let mut ex = Exposure::new(opts(cx, 0), &eng);
    let mut taken: Vec<(u64, crate::render::composite::Frame, Look)> = Vec::new();
    let mut tips = Vec::new();
    let every = ex.opts.every.max(1);
    let mut last_tops: Option<Vec<Option<usize>>> = None;
    for _ in 0..steps {
        ex.before_step(&eng.world);
        eng.step();
        ex.after_step(&eng.world);
        let s = eng.world.step;
        if s % every == 0 || shots.contains(&s) {
            let (f, l) = shot(&eng, &ex);
            if s % every == 0 && s > steps / 3 {
                if let Some(t) = &last_tops {
                    tips.push(tip_change(t, &l.tops));
                }
                last_tops = Some(l.tops.clone());
            }
            if shots.contains(&s) {
                taken.push((s, f, l));
            }
        }
    }
    let worst = |g: fn(&Look) -> f64| taken.iter().map(|t| g(&t.2)).fold(0.0, f64::max);
    let unlit = worst(|l| 1.0 - l.filled);
    let cold_heart = worst(|l| 1.0 - l.heart_yellow);
    let pale_edge = worst(|l| 1.0 - l.edge_red);
    let column = worst(|l| l.straight_sides);
    let block = worst(|l| l.straight_share);
    let tip = tips.iter().sum::<f64>() / tips.len().max(1) as f64;
    let size = (ex.opts.width + 40, ex.opts.height + 40);
    let panels = taken
        .iter()
        .map(|(s, f, l)| {
            Panel::Image(image(
                format!(
                    "step {s}: {:.0}% lit, heart {:.0}% yellow, edge {:.0}% red, straight {:.1} w, {:.0}% h",
                    100.0 * l.filled,
                    100.0 * l.heart_yellow,
                    100.0 * l.edge_red,
                    l.straight_sides,
                    100.0 * l.straight_share
                ),
                f,
            ))
        })
        .collect();
    let one = |v: f64| (v, v);
    Ok(Made {
        figure: Figure {
            title: String::new(),
            panels,
            cols: 3,
            panel_size: size,
        },
        // A body of flame, not dashes: at most a tenth of the outline dark. A heart that is
        // mostly yellow to white, an edge that is mostly red. Tongues that narrow within a
        // base width of their base (`look::straight_sides`), not a column with a flat top,
        // and within three fifths of their height (`look::straight_share`), not a squat block.
        deviations: vec![
            Deviation::new("unlit share of the flame's outline (worst frame)", "", one(unlit), 0.10),
            Deviation::new("share of the heart not yellow to white (worst frame)", "", one(cold_heart), 0.5),
            Deviation::new("share of the flame's edge not red (worst frame)", "", one(pale_edge), 0.5),
            Deviation::new("height the flame keeps its base width, in base widths (worst frame)", "", one(column), 1.0),
            Deviation::new("share of its height the flame keeps its base width (worst frame)", "", one(block), 0.6),
        ],
        facts: vec![format!(
            "the flame's top moves {tip:.1} pixels per {every} steps on average (the tips change from frame to frame); frames at steps {shots:?}"
        )],
    })
}
