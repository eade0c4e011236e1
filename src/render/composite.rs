//! A frame: the scene drawn underneath (obstacles, fuel cells by state), flame and smoke
//! rendered separately and composited by eq. (15), an optional vortex overlay.
//!
//! eq. (15), per channel: `t = clamp(1 - k H, 0, 1)`, `c = t c_flame + c_smoke`, with H the
//! smoke's (filtered) ridge height in [0, 1]. The flame's light adds to what lies under it;
//! smoke in front dims both. In 2D there is no depth order: smoke behind a flame is not drawn.

use super::filter::low_pass;
use super::raster::{Lanes, Raster, ZBuffer, BAND};
use super::streamlines::{Segment, ToPixels};
use super::RenderOpts;
use super::Snapshot;
use crate::fuel::CellState;
use crate::hash::StateHasher;
use crate::num::Real;
use crate::obstacle;
use rayon::prelude::*;

pub const BACKGROUND: [u8; 3] = [8, 8, 12];
pub const OBSTACLE: [u8; 3] = [80, 84, 96];

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
    /// Colour channels whose light exceeded 255 and were clamped there (the render's
    /// saturations; not part of the hash).
    pub clamped: u64,
}

impl Frame {
    pub fn hash(&self) -> u64 {
        let mut h = StateHasher::new();
        h.write_u32(self.width);
        h.write_u32(self.height);
        h.write_len(self.rgb.len());
        h.write_bytes(&self.rgb);
        h.finish()
    }
}

/// eq. (15) on one pixel: base (scene plus flame light) dimmed by t = 1 - k H, plus smoke.
#[inline]
pub fn composite_pixel(base: [u8; 3], smoke_colour: [u8; 3], h: u32, k_q16: i64) -> [u8; 3] {
    pixel(base.map(u32::from), smoke_colour, h, k_q16).0
}

/// eq. (15) on one pixel, with the number of channels clamped at 255. `t` is clamped to
/// [0, 1] by eq. (15) itself (smoke denser than 1/k hides the light entirely); H <= 65535 by
/// construction of the ridge heights.
#[inline]
fn pixel(base: [u32; 3], smoke_colour: [u8; 3], h: u32, k_q16: i64) -> ([u8; 3], u32) {
    let t = (65536 - k_q16 * h.min(65535) as i64 / 65535).clamp(0, 65536);
    let mut c = [0u8; 3];
    let mut clamped = 0;
    for ch in 0..3 {
        let v = (t * base[ch] as i64 + 32768) / 65536 + smoke_colour[ch] as i64;
        clamped += (v > 255) as u32;
        c[ch] = v.min(255) as u8;
    }
    (c, clamped)
}

/// Flame light over the scene, then eq. (15) with the smoke, pixel by pixel; the number of
/// channels clamped at 255. The scene and the flame's light add unclamped (in u32) until
/// the final colour.
pub fn compose(bg: &[[u8; 3]], flame: &[u32], smoke: &[u32], o: &RenderOpts) -> (Vec<u8>, u64) {
    let mut rgb = Vec::new();
    let clamped = compose_into(bg, flame, smoke, o, &mut rgb);
    (rgb, clamped)
}

/// [`compose`] into `rgb` (resized, its allocation kept): the ramps read from their tables,
/// bands of rows in parallel, sixteen pixels at a time by AVX-512 where the CPU has it (F,
/// BW, VBMI) and the run's kernels are AVX-512, else eight by AVX2 where the run's kernels
/// are AVX-512 or AVX2 (the same bits either way), the clamp count an exact integer sum.
pub fn compose_into(
    bg: &[[u8; 3]],
    flame: &[u32],
    smoke: &[u32],
    o: &RenderOpts,
    rgb: &mut Vec<u8>,
) -> u64 {
    compose_with(bg, flame, smoke, o, rgb, kernel_for_run())
}

/// The compositing kernel of the run's kernels (`KAEN_VECTOR`, else the best the CPU
/// has): AVX-512 where the CPU has its F, BW and VBMI, else AVX2; none for the scalar path.
fn kernel_for_run() -> Option<Lanes> {
    let path = crate::num::vector::Kernels::default_for_run().path();
    Lanes::for_path(path, |l| cpu_has(l).then_some(l))
}

/// Whether the CPU has what compositing kernel `l` uses.
pub(super) fn cpu_has(l: Lanes) -> bool {
    match l {
        Lanes::Avx512 => cpu_has_lanes(),
        #[cfg(target_arch = "x86_64")]
        Lanes::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
        #[cfg(not(target_arch = "x86_64"))]
        Lanes::Avx2 => false,
    }
}

/// Whether the CPU has what the AVX-512 compositing uses.
pub(super) fn cpu_has_lanes() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        crate::num::vector::cpu_has_avx512()
            && std::arch::is_x86_feature_detected!("avx512bw")
            && std::arch::is_x86_feature_detected!("avx512vbmi")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// [`compose_into`], by kernel `lanes` where the CPU has it ([`cpu_has`]; else, and for
/// `None`, by the scalar code only).
fn compose_with(
    bg: &[[u8; 3]],
    flame: &[u32],
    smoke: &[u32],
    o: &RenderOpts,
    rgb: &mut Vec<u8>,
    lanes: Option<Lanes>,
) -> u64 {
    // The kernels are unsafe where the CPU lacks them: checked here, not only by callers.
    let lanes = lanes.filter(|&l| cpu_has(l));
    let n = bg.len();
    let (flame, smoke) = (&flame[..n], &smoke[..n]);
    // Every byte is written below: the old values need no clearing.
    rgb.resize(n * 3, 0);
    let (ft, st) = (o.flame_ramp.table(), o.smoke_ramp.table());
    let (ft, st, k_q16) = (&ft[..], &st[..], o.k_q16);
    // Bands of the size of the ridge bands of a 1024-pixel frame.
    const CHUNK: usize = BAND * 1024;
    rgb.par_chunks_mut(3 * CHUNK)
        .zip(bg.par_chunks(CHUNK))
        .zip(flame.par_chunks(CHUNK).zip(smoke.par_chunks(CHUNK)))
        .map(|((out, bg), fs)| compose_chunk(out, bg, fs, (ft, st), k_q16, lanes))
        .sum()
}

/// eq. (15) on a run of pixels: the kernel's share first, if `lanes`, then the rest.
fn compose_chunk(
    out: &mut [u8],
    bg: &[[u8; 3]],
    (flame, smoke): (&[u32], &[u32]),
    (ft, st): (&[u32], &[u32]),
    k_q16: i64,
    lanes: Option<Lanes>,
) -> u64 {
    #[cfg(target_arch = "x86_64")]
    let (done, mut clamped) = match lanes {
        _ if !(0..=super::composite_avx512::MAX_K).contains(&k_q16) => (0, 0u64),
        // SAFETY: `lanes` names only a kernel the CPU has.
        Some(Lanes::Avx512) => unsafe {
            super::composite_avx512::compose(out, bg, (flame, smoke), (ft, st), k_q16)
        },
        // SAFETY: as above.
        Some(Lanes::Avx2) => unsafe {
            super::composite_avx2::compose(out, bg, (flame, smoke), (ft, st), k_q16)
        },
        None => (0, 0u64),
    };
    #[cfg(not(target_arch = "x86_64"))]
    let (done, mut clamped) = {
        let _ = lanes;
        (0, 0u64)
    };
    let rest = out[3 * done..].chunks_exact_mut(3).zip(&bg[done..]);
    for ((out, bg), (&f, &s)) in rest.zip(flame[done..].iter().zip(&smoke[done..])) {
        let light = ft[f.min(65535) as usize];
        let base = [0, 8, 16].map(|sh| (light >> sh) & 255);
        let base = [0, 1, 2].map(|c| bg[c] as u32 + base[c]);
        let sc = st[s.min(65535) as usize];
        let smoke_colour = [sc as u8, (sc >> 8) as u8, (sc >> 16) as u8];
        let (c, k) = pixel(base, smoke_colour, s, k_q16);
        clamped += k as u64;
        out.copy_from_slice(&c);
    }
    clamped
}

/// The scene underneath: obstacles and fuel cells, sampled at pixel centres.
fn background<N: Real>(s: &Snapshot<N>, px: &ToPixels, w: usize, h: usize) -> Vec<[u8; 3]> {
    let mut out = Vec::new();
    background_into(s, px, w, h, &mut out);
    out
}

/// [`background`] into `out` (resized, its allocation kept).
fn background_into<N: Real>(
    s: &Snapshot<N>,
    px: &ToPixels,
    w: usize,
    h: usize,
    out: &mut Vec<[u8; 3]>,
) {
    let (shapes, poses) = (&s.shapes, &s.poses);
    out.clear();
    out.resize(w * h, BACKGROUND);
    if shapes.is_empty() && s.fuels.is_empty() {
        return;
    }
    for y in 0..h {
        for x in 0..w {
            let (wx, wy) = px.centre::<N>(x as i64, y as i64);
            if obstacle::inside_any(shapes, wx, wy) {
                out[y * w + x] = OBSTACLE;
                continue;
            }
            for (r, f) in s.fuels.iter().enumerate() {
                let (gx, gy) = poses[r].to_grid(f.g_ref, wx, wy);
                let c = f.cell_at(gx, gy);
                if c != crate::fuel::NONE {
                    out[y * w + x] = match s.world.fuels[r].state(f, c as usize) {
                        CellState::Unburnt => [110, 70, 35],
                        CellState::Burning => [200, 90, 20],
                        CellState::Extinguished => [40, 38, 36],
                    };
                }
            }
        }
    }
}

/// What drawing frames keeps from one frame to the next: the binning of the streamlines,
/// the ridge buffers, their filtered heights and the scene underneath, so that a frame
/// allocates nothing but its picture once the buffers have grown.
#[derive(Debug, Default)]
pub struct Renderer {
    raster: Raster,
    /// The ridge heights as drawn, and low-pass filtered (what eq. (15) reads).
    pub flame_ridges: ZBuffer,
    pub smoke_ridges: ZBuffer,
    pub flame: Vec<u32>,
    pub smoke: Vec<u32>,
    pub background: Vec<[u8; 3]>,
}

impl Renderer {
    pub fn new() -> Renderer {
        Renderer::default()
    }

    /// The vector kernels it draws with, the raster's and the compositing's (`None`: the
    /// scalar code), for summary.json.
    pub fn kernels(&self) -> [Option<Lanes>; 2] {
        [self.raster.kernel(), kernel_for_run()]
    }

    /// Draws the flame and smoke ridges of `steps`' streamlines and filters them (in
    /// parallel bands of both buffers).
    pub fn ridges(&mut self, steps: &[&[Segment]], o: &RenderOpts) {
        let (w, h) = (o.width as usize, o.height as usize);
        let Renderer {
            raster,
            flame_ridges,
            smoke_ridges,
            flame,
            smoke,
            ..
        } = self;
        raster.draw_pair(flame_ridges, smoke_ridges, w, h, steps, o.w);
        rayon::join(
            || low_pass(&flame_ridges.data, w, h, flame),
            || low_pass(&smoke_ridges.data, w, h, smoke),
        );
    }

    /// Draws a frame from the streamlines of the last steps.
    pub fn frame<N: Real>(
        &mut self,
        snap: &Snapshot<N>,
        px: &ToPixels,
        steps: &[&[Segment]],
        o: &RenderOpts,
    ) -> Frame {
        self.ridges(steps, o);
        let (w, h) = (o.width as usize, o.height as usize);
        background_into(snap, px, w, h, &mut self.background);
        let mut rgb = Vec::new();
        let clamped = compose_into(&self.background, &self.flame, &self.smoke, o, &mut rgb);
        let mut frame = Frame {
            width: o.width,
            height: o.height,
            rgb,
            clamped,
        };
        if o.vortices {
            overlay_vortices(snap, px, &mut frame);
        }
        if o.arrows {
            overlay_arrows(snap, px, &mut frame);
        }
        frame
    }
}

/// The streamlines of each step as slices.
fn slices(steps: &[Vec<Segment>]) -> Vec<&[Segment]> {
    steps.iter().map(|s| s.as_slice()).collect()
}

/// Draws a frame from the streamlines of the last steps.
pub fn render<N: Real>(
    snap: &Snapshot<N>,
    px: &ToPixels,
    steps: &[Vec<Segment>],
    o: &RenderOpts,
) -> Frame {
    Renderer::new().frame(snap, px, &slices(steps), o)
}

/// What a frame is composed of: the scene underneath, and the flame and smoke ridge
/// heights, unfiltered (the ridge lines as drawn) and low-pass filtered (what eq. (15) reads).
pub struct Parts {
    pub background: Vec<[u8; 3]>,
    pub flame_ridges: ZBuffer,
    pub smoke_ridges: ZBuffer,
    pub flame: Vec<u32>,
    pub smoke: Vec<u32>,
}

/// The parts of a frame drawn from the streamlines of the last steps.
pub fn parts<N: Real>(
    snap: &Snapshot<N>,
    px: &ToPixels,
    steps: &[Vec<Segment>],
    o: &RenderOpts,
) -> Parts {
    parts_of(snap, px, &slices(steps), o)
}

/// [`parts`] from the steps' streamlines as slices.
pub fn parts_of<N: Real>(
    snap: &Snapshot<N>,
    px: &ToPixels,
    steps: &[&[Segment]],
    o: &RenderOpts,
) -> Parts {
    let mut r = Renderer::new();
    r.ridges(steps, o);
    Parts {
        background: background(snap, px, o.width as usize, o.height as usize),
        flame_ridges: r.flame_ridges,
        smoke_ridges: r.smoke_ridges,
        flame: r.flame,
        smoke: r.smoke,
    }
}

/// A frame and its unfiltered flame and smoke ridge buffers.
pub fn render_layers<N: Real>(
    snap: &Snapshot<N>,
    px: &ToPixels,
    steps: &[Vec<Segment>],
    o: &RenderOpts,
) -> (Frame, ZBuffer, ZBuffer) {
    let mut r = Renderer::new();
    let f = r.frame(snap, px, &slices(steps), o);
    (f, r.flame_ridges, r.smoke_ridges)
}

/// Vortices as rings of radius R (blue counter-clockwise, green clockwise), as in figure 1.
fn overlay_vortices<N: Real>(snap: &Snapshot<N>, px: &ToPixels, f: &mut Frame) {
    let v = &snap.world.vortices;
    let (w, h) = (f.width as i64, f.height as i64);
    for i in 0..v.len() {
        let c = px.q8(v.x[i], v.y[i]);
        let r = px.len_q8(v.radius[i]);
        let col = if v.sign[i] > 0 {
            [60, 110, 230]
        } else {
            [60, 200, 110]
        };
        let (x0, x1) = (((c.0 - r) >> 8).max(0) - 1, ((c.0 + r) >> 8).min(w - 1) + 1);
        let (y0, y1) = (((c.1 - r) >> 8).max(0) - 1, ((c.1 + r) >> 8).min(h - 1) + 1);
        for y in y0.max(0)..=y1.min(h - 1) {
            for x in x0.max(0)..=x1.min(w - 1) {
                let (dx, dy) = ((x * 256 + 128 - c.0) as i128, (y * 256 + 128 - c.1) as i128);
                let d = ((dx * dx + dy * dy) as u128).isqrt() as i64;
                if (d - r).abs() < 128 {
                    let k = ((y * w + x) * 3) as usize;
                    f.rgb[k..k + 3].copy_from_slice(&col);
                }
            }
        }
    }
}

/// The field's velocity (vortices and wind) as arrows on a 32-pixel lattice: a line from
/// each lattice point along the velocity (0.1 s of travel), its head marked.
fn overlay_arrows<N: Real>(snap: &Snapshot<N>, px: &ToPixels, f: &mut Frame) {
    let mut view = crate::field::FieldView::new();
    view.build(&snap.world.vortices);
    let wind = snap.wind;
    let (w, h) = (f.width as i64, f.height as i64);
    let mut plot = |x: i64, y: i64, col: [u8; 3]| {
        if x >= 0 && y >= 0 && x < w && y < h {
            let k = ((y * w + x) * 3) as usize;
            f.rgb[k..k + 3].copy_from_slice(&col);
        }
    };
    let tenth = N::ratio(1, 10);
    for gy in (16..h).step_by(32) {
        for gx in (16..w).step_by(32) {
            let (wx, wy) = px.centre::<N>(gx, gy);
            let (vx, vy) = view.velocity_at(wx, wy, None);
            let (vx, vy) = (vx.add(wind.0), vy.add(wind.1));
            let a = px.q8(wx, wy);
            let b = px.q8(wx.add(vx.mul(tenth)), wy.add(vy.mul(tenth)));
            let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()) / 256).clamp(1, 64);
            for i in 0..=n {
                let x = (a.0 + (b.0 - a.0) * i / n) >> 8;
                let y = (a.1 + (b.1 - a.1) * i / n) >> 8;
                plot(x, y, [150, 150, 160]);
            }
            plot(b.0 >> 8, b.1 >> 8, [230, 230, 240]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The compositing as first written, a pixel at a time from the ramps' colours: the
    /// reference for the tables and the lanes.
    fn reference(bg: &[[u8; 3]], flame: &[u32], smoke: &[u32], o: &RenderOpts) -> (Vec<u8>, u64) {
        let mut clamped = 0;
        let mut rgb = Vec::new();
        for i in 0..bg.len() {
            let light = o.flame_ramp.colour(flame[i]);
            let base = [0, 1, 2].map(|c| bg[i][c] as u32 + light[c] as u32);
            let (c, k) = pixel(base, o.smoke_ramp.colour(smoke[i]), smoke[i], o.k_q16);
            clamped += k as u64;
            rgb.extend(c);
        }
        (rgb, clamped)
    }

    /// The scalar and every vector compositing the CPU has equal the reference on random
    /// pixels, every smoke height (all of t), sizes off the kernels' multiples of 16 and 8
    /// (AVX2's tightest share among them), and k from 0 to past the kernels' bound (where
    /// the scalar code takes over), every size with every k.
    #[test]
    fn compositing_equals_the_reference() {
        let mut r = crate::rng::Stream::new(13, 4);
        let mut kernels = vec![None];
        for l in Lanes::ALL {
            if cpu_has(l) {
                kernels.push(Some(l));
            } else {
                crate::skip::skipped(format_args!(
                    "the {} compositing (this CPU does not have it)",
                    l.name()
                ));
            }
        }
        // A dark smoke, whose densest colour seldom clamps: there a transmittance one off
        // shows in most channels (the shipped smokes are pale, and clamp it away).
        const DARK: super::super::ramp::Ramp = super::super::ramp::Ramp {
            name: "dark",
            stops: &[(0, 0, 0, 0), (65535, 40, 20, 0)],
        };
        let value = |r: &mut crate::rng::Stream| match r.below(5) {
            0 => 0,
            1 => r.below(1 << 32) as u32,
            2 => 65535 + r.below(3) as u32,
            _ => r.below(65536) as u32,
        };
        let ks = [
            0,
            1,
            65534,
            65535,
            65536,
            65537,
            3 * 65536 + 5,
            1 << 26,
            (1 << 26) + 1,
        ];
        // Mid-range k too, where a smoke height clamped at 65534 instead of 65535 shows.
        let ks = ks
            .into_iter()
            .chain([30_000, 40_000, 1000 * 65536, -1, i64::MAX / 65536]);
        // Every k with every size: below and past each kernel's group (16 and 8 pixels),
        // each n mod 8 (AVX2's share is n - 2 for n = 2 mod 8, its tightest), and 65536
        // with every smoke height.
        let sizes = [
            0,
            1,
            2,
            9,
            10,
            15,
            16,
            17,
            26,
            100,
            1000,
            16384 + 37,
            65536,
            65536 + 10,
        ];
        let rounds = ks.flat_map(|k| sizes.map(move |n| (k, n)));
        for (round, (k, n)) in rounds.enumerate() {
            let bg: Vec<[u8; 3]> = (0..n).map(|_| [0; 3].map(|_| r.below(256) as u8)).collect();
            let flame: Vec<u32> = (0..n).map(|_| value(&mut r)).collect();
            let mut smoke: Vec<u32> = (0..n).map(|_| value(&mut r)).collect();
            if n == 65536 {
                smoke.iter_mut().zip(0..).for_each(|(s, v)| *s = v);
            }
            let o = RenderOpts {
                k_q16: k,
                smoke_ramp: [
                    super::super::ramp::CIGARETTE,
                    super::super::ramp::CHIMNEY,
                    DARK,
                ][round % 3],
                ..RenderOpts::with_size(1, 1)
            };
            let want = reference(&bg, &flame, &smoke, &o);
            for &lanes in &kernels {
                let mut rgb = vec![7; 5];
                let clamped = compose_with(&bg, &flame, &smoke, &o, &mut rgb, lanes);
                let name = lanes.map_or("scalar", Lanes::name);
                assert!((rgb, clamped) == want, "k {k}, {n} pixels, kernel {name}");
            }
        }
    }

    #[test]
    fn eq15_on_known_pixels() {
        let k1 = 65536; // k = 1
                        // No smoke: the flame shows unchanged.
        assert_eq!(
            composite_pixel([200, 100, 50], [0, 0, 0], 0, k1),
            [200, 100, 50]
        );
        // H = 1/2, k = 1: t = 1/2, plus the smoke's colour.
        assert_eq!(
            composite_pixel([200, 100, 50], [10, 20, 30], 32768, k1),
            [110, 70, 55]
        );
        // k H > 1: t clamps at 0, only the smoke is left.
        assert_eq!(
            composite_pixel([200, 100, 50], [10, 20, 30], 65535, 2 * k1),
            [10, 20, 30]
        );
        // k = 0: t = 1, smoke adds its light, saturating at 255.
        assert_eq!(
            composite_pixel([250, 100, 50], [10, 20, 30], 65535, 0),
            [255, 120, 80]
        );
    }
}
