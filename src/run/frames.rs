//! Frames of a run: `frames/NNNNN.png` every `render.every` steps and `animation.gif`,
//! each frame's hash for `summary.json`. Only built when the scene has `[render]`.

use super::plot::write_png;
use super::RunError;
use crate::num::Real;
use crate::render::composite::{Frame, Renderer};
use crate::render::streamlines::{positions, segments, Heat, Segment, ToPixels};
use crate::render::ZBuffer;
use crate::render::{RenderOpts, Snapshot};
use crate::state::World;
use crate::step::Engine;
use std::collections::VecDeque;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// The streamlines of the last `exposure` steps, and how to turn them into a frame.
pub struct Exposure<N: Real> {
    pub opts: RenderOpts,
    px: ToPixels,
    /// The temperature part of the intensity, for flame and smoke.
    heat: (Heat, Heat),
    before: Vec<(u64, N, N)>,
    ring: VecDeque<Vec<Segment>>,
    /// The renderer's buffers, kept from frame to frame.
    renderer: std::sync::Mutex<Renderer>,
}

impl<N: Real> Exposure<N> {
    pub fn new(opts: RenderOpts, eng: &Engine<N>) -> Exposure<N> {
        let _ = eng;
        Exposure {
            px: ToPixels::new(opts.width, opts.domain.0, opts.domain.1),
            heat: (Heat::new(opts.t_ref), Heat::new(opts.smoke_t_ref)),
            opts,
            before: Vec::new(),
            ring: VecDeque::new(),
            renderer: std::sync::Mutex::new(Renderer::new()),
        }
    }

    pub fn before_step(&mut self, w: &World<N>) {
        positions(&w.particles, &mut self.before);
    }

    pub fn after_step(&mut self, w: &World<N>) {
        let mut segs = if self.ring.len() >= self.opts.exposure as usize {
            self.ring.pop_front().unwrap_or_default()
        } else {
            Vec::new()
        };
        segments(
            &self.before,
            &w.particles,
            &self.px,
            self.heat,
            &self.opts,
            &mut segs,
        );
        self.ring.push_back(segs);
    }

    /// The streamlines of the exposure, a slice a step.
    fn steps(&self) -> Vec<&[Segment]> {
        self.ring.iter().map(|s| s.as_slice()).collect()
    }

    /// The renderer's buffers (a poisoned lock only means a frame panicked half drawn:
    /// every frame redraws the buffers from scratch).
    fn renderer(&self) -> std::sync::MutexGuard<'_, Renderer> {
        self.renderer.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub fn frame(&self, eng: &Engine<N>) -> Frame {
        let snap = Snapshot::of(&eng.world, &eng.params);
        self.renderer()
            .frame(&snap, &self.px, &self.steps(), &self.opts)
    }

    /// The parts the frame is composed of (see [`crate::render::composite::parts`]).
    pub fn parts(&self, eng: &Engine<N>) -> crate::render::composite::Parts {
        let snap = Snapshot::of(&eng.world, &eng.params);
        crate::render::composite::parts_of(&snap, &self.px, &self.steps(), &self.opts)
    }

    /// The frame with its ridge buffers, and the longest streamline of the last step.
    pub fn layers(&self, eng: &Engine<N>) -> (Frame, ZBuffer, ZBuffer, Option<Segment>) {
        let snap = Snapshot::of(&eng.world, &eng.params);
        let mut r = self.renderer();
        let f = r.frame(&snap, &self.px, &self.steps(), &self.opts);
        let (fl, sm) = (r.flame_ridges.clone(), r.smoke_ridges.clone());
        drop(r);
        let len2 = |s: &Segment| (s.b.0 - s.a.0).pow(2) + (s.b.1 - s.a.1).pow(2);
        let longest = self
            .ring
            .back()
            .and_then(|segs| segs.iter().copied().max_by_key(len2));
        (f, fl, sm, longest)
    }
}

/// What frames a run has drawn, as a checkpoint keeps it: the exposure's streamlines, the
/// hashes and clamp count of the frames written, and the last frame's ridge profile (so a
/// run resumed after its last frame still draws plots/ridge_profile.png).
#[derive(Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct FramesState {
    ring: Vec<Vec<Segment>>,
    hashes: Vec<(u64, u64)>,
    clamped: u64,
    profile: Option<RidgeProfile>,
}

/// What the ridge-profile plot (figure 7) is drawn from: the cross-section of a frame's
/// longest streamline through its kind's unfiltered ridge buffer, its closed form, and the
/// streamline's intensity. Kept as the plot's points rather than the frame's buffer: a
/// checkpoint carries a few kilobytes, not megabytes.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RidgeProfile {
    pub sim: Points,
    pub tent: Points,
    pub ic: u32,
}

impl RidgeProfile {
    /// The profile of streamline `s` in ridge buffer `z` for ridges `w_q8` wide (Q8 px).
    pub fn of(z: &ZBuffer, s: &Segment, w_q8: i64) -> RidgeProfile {
        let (sim, tent) = profile(z, s, w_q8);
        RidgeProfile {
            sim,
            tent,
            ic: s.ic,
        }
    }
}

impl FramesState {
    /// The steps (and hashes) of the frames written before the checkpoint.
    pub fn frame_steps(&self) -> impl Iterator<Item = (u64, u64)> + '_ {
        self.hashes.iter().copied()
    }
}

pub struct FrameWriter<N: Real> {
    pub exposure: Exposure<N>,
    dir: PathBuf,
    gif: Option<gif::Encoder<BufWriter<File>>>,
    gif_path: PathBuf,
    pub hashes: Vec<(u64, u64)>,
    /// Colour channels clamped at 255 over every frame written (the render's saturations).
    pub clamped: u64,
    /// For the profile plot: the last frame's ridge profile.
    pub last_profile: Option<RidgeProfile>,
}

fn io<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> RunError + '_ {
    move |e| RunError::Io(format!("{}: {e}", path.display()))
}

impl<N: Real> FrameWriter<N> {
    /// summary.json's `render_kernels`: the raster's and the compositing's vector kernels.
    pub fn kernels_json(&self) -> serde_json::Value {
        let [raster, compositing] = self
            .exposure
            .renderer()
            .kernels()
            .map(|k| k.map_or("scalar", |k| k.name()));
        serde_json::json!({ "raster": raster, "compositing": compositing })
    }

    /// Opens the frames of a new run, or with `resume` those of a resumed one: the exposure
    /// taken up, and the GIF made again from the frames already written (a GIF cannot be
    /// appended to), so that it is the same bytes as the one a run never stopped writes.
    pub fn open(
        dir: &Path,
        opts: RenderOpts,
        eng: &Engine<N>,
        resume: Option<FramesState>,
    ) -> Result<FrameWriter<N>, RunError> {
        let frames = dir.join("frames");
        std::fs::create_dir_all(&frames).map_err(io(&frames))?;
        let gif_path = dir.join("animation.gif");
        let gif = if opts.gif {
            let f = File::create(&gif_path).map_err(io(&gif_path))?;
            let mut enc = gif::Encoder::new(
                BufWriter::new(f),
                opts.width as u16,
                opts.height as u16,
                &[],
            )
            .map_err(io(&gif_path))?;
            enc.set_repeat(gif::Repeat::Infinite)
                .map_err(io(&gif_path))?;
            Some(enc)
        } else {
            None
        };
        let mut fw = FrameWriter {
            exposure: Exposure::new(opts, eng),
            dir: frames,
            gif,
            gif_path,
            hashes: Vec::new(),
            clamped: 0,
            last_profile: None,
        };
        if let Some(st) = resume {
            fw.exposure.ring = st.ring.into();
            fw.clamped = st.clamped;
            fw.last_profile = st.profile;
            for &(step, _) in &st.hashes {
                let path = fw.dir.join(format!("{step:05}.png"));
                let (w, h, rgb) = read_frame(&path)?;
                fw.gif_frame(w, h, &rgb, eng)?;
            }
            fw.hashes = st.hashes;
        }
        Ok(fw)
    }

    pub fn state(&self) -> FramesState {
        FramesState {
            ring: self.exposure.ring.iter().cloned().collect(),
            hashes: self.hashes.clone(),
            clamped: self.clamped,
            profile: self.last_profile.clone(),
        }
    }

    /// One frame onto the GIF, if the run makes one.
    fn gif_frame(&mut self, w: u32, h: u32, rgb: &[u8], eng: &Engine<N>) -> Result<(), RunError> {
        let Some(enc) = &mut self.gif else {
            return Ok(());
        };
        let mut frame = gif::Frame::from_rgb_speed(w as u16, h as u16, rgb, 10);
        let real_time = eng.params.dt.to_f64() * self.exposure.opts.every as f64 * 100.0;
        frame.delay =
            (self.exposure.opts.gif_delay_cs).unwrap_or_else(|| real_time.round().max(2.0) as u16);
        enc.write_frame(&frame).map_err(io(&self.gif_path))
    }

    /// After a step: keeps its streamlines, and writes a frame when one is due.
    pub fn after_step(&mut self, eng: &Engine<N>) -> Result<(), RunError> {
        self.exposure.after_step(&eng.world);
        let step = eng.world.step;
        if !step.is_multiple_of(self.exposure.opts.every) {
            return Ok(());
        }
        let f = if self.exposure.opts.profile {
            let (f, flame, smoke, seg) = self.exposure.layers(eng);
            if let Some(seg) = seg {
                // The streamline's own kind of ridges: a smoke line is not in the flame
                // buffer.
                let z = if seg.smoke { &smoke } else { &flame };
                let w = self.exposure.opts.w;
                self.last_profile = Some(RidgeProfile::of(z, &seg, w));
            }
            f
        } else {
            self.exposure.frame(eng)
        };
        let path = self.dir.join(format!("{step:05}.png"));
        write_png(&path, f.width, f.height, &f.rgb).map_err(RunError::Io)?;
        self.hashes.push((step, f.hash()));
        self.clamped += f.clamped;
        self.gif_frame(f.width, f.height, &f.rgb, eng)
    }
}

/// A frame kaen wrote, read back (for the GIF of a resumed run).
fn read_frame(path: &Path) -> Result<(u32, u32, Vec<u8>), RunError> {
    let bad = |e: String| {
        RunError::Refused(format!(
            "{}: cannot be read to resume the run: {e}",
            path.display()
        ))
    };
    let f = File::open(path).map_err(|e| bad(e.to_string()))?;
    let dec = png::Decoder::new(std::io::BufReader::new(f));
    let mut r = dec.read_info().map_err(|e| bad(e.to_string()))?;
    let size = r
        .output_buffer_size()
        .ok_or_else(|| bad("too large".into()))?;
    let mut buf = vec![0; size];
    let info = r.next_frame(&mut buf).map_err(|e| bad(e.to_string()))?;
    buf.truncate(info.buffer_size());
    Ok((info.width, info.height, buf))
}

/// Plot points (x, y).
pub type Points = Vec<(f64, f64)>;

/// The cross-section of a streamline's ridge through its midpoint, perpendicular to it, in the
/// unfiltered ridge buffer of its kind: (distance in pixels, value), and the tent ic (1 - d/w).
pub fn profile(z: &ZBuffer, s: &Segment, w_q8: i64) -> (Points, Points) {
    let sub = crate::render::SUB as f64;
    let (mx, my) = (
        (s.a.0 + s.b.0) as f64 / 2.0 / sub,
        (s.a.1 + s.b.1) as f64 / 2.0 / sub,
    );
    let (dx, dy) = ((s.b.0 - s.a.0) as f64, (s.b.1 - s.a.1) as f64);
    let len = (dx * dx + dy * dy).sqrt().max(1e-9);
    let (nx, ny) = (-dy / len, dx / len);
    let w = w_q8 as f64 / sub;
    let mut sim = Vec::new();
    let mut tent = Vec::new();
    let n = (w * 8.0).ceil() as i64 + 8;
    for k in -n..=n {
        let d = k as f64 / 4.0;
        let (x, y) = (mx + nx * d, my + ny * d);
        let (ix, iy) = (x.floor() as i64, y.floor() as i64);
        if ix >= 0 && iy >= 0 && (ix as usize) < z.width && (iy as usize) < z.height {
            // The pixel centre's own distance from the ridge line.
            let (cx, cy) = (ix as f64 + 0.5 - mx, iy as f64 + 0.5 - my);
            let dc = cx * nx + cy * ny;
            sim.push((dc, z.data[iy as usize * z.width + ix as usize] as f64));
        }
        tent.push((d, (s.ic as f64 * (1.0 - d.abs() / w)).max(0.0)));
    }
    sim.sort_by(|a, b| a.0.total_cmp(&b.0));
    sim.dedup();
    (sim, tent)
}
