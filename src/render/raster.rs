//! Ridge lines into a max Z-buffer (docs/method.md §5): a unit streamline of intensity ic contributes
//! `ic * max(0, 1 - dist(p, segment) / w)` at pixel centre p (the two skirt quadrilaterals
//! and the end cones in one formula), and each pixel keeps the largest value. Coordinates are
//! pixels with 8 fractional bits, row 0 at the top; distances are exact integer square roots.
//!
//! How it is drawn (the numbers are those of the formula, whatever the way): the buffer is
//! cut into bands of [`BAND`] rows drawn in parallel, each band drawing the segments that
//! touch it (binned once per frame), so a frame is the same at any thread count (a pixel's
//! value is the maximum over its segments, which no order changes). In each row a segment
//! visits only the pixels a conservative span says may lie within w of it (or, in the
//! AVX-512 and AVX2 kernels, the whole row of a box at most eight pixels wide). Segments of at
//! most about 120 pixels (the streamlines of a step) run the formula in `i64` with the
//! divisions by invariant divisors as multiplications (`Recip`); longer ones run it in
//! `i128` as written, and segments with coordinates beyond 2^30 (1/256 px) run it as written
//! over their whole bounding box, with the same wrapping arithmetic as ever.

use super::streamlines::Segment;
use super::SUB;
use rayon::prelude::*;

/// Rows of a band, the unit of parallel work. 64: a streamline of a step (up to about 14
/// rows with its skirt) then mostly lies in one band, so fewer are binned, copied and set
/// up twice, and a 768-row frame still has 12 bands a buffer to share among the threads.
pub const BAND: usize = 64;

#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ZBuffer {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u32>,
}

impl ZBuffer {
    pub fn new(width: usize, height: usize) -> ZBuffer {
        ZBuffer {
            width,
            height,
            data: vec![0; width * height],
        }
    }

    pub fn clear(&mut self) {
        self.data.iter_mut().for_each(|v| *v = 0);
    }

    /// Makes the buffer `width` x `height`, all zero, keeping its allocation.
    pub fn reset(&mut self, width: usize, height: usize) {
        self.width = width;
        self.height = height;
        self.data.clear();
        self.data.resize(width * height, 0);
    }

    /// Draws the ridge of segment a -> b (Q8 pixels) with height `ic` and skirt half-width
    /// `w` (Q8 pixels).
    pub fn segment(&mut self, a: (i64, i64), b: (i64, i64), ic: u32, w: i64) {
        let Some(pen) = Pen::new(w, false) else {
            return;
        };
        let (width, height) = (self.width, self.height);
        if let Some(p) = Prep::new(a, b, ic, &pen, width, height) {
            draw_rows(&mut self.data, width, 0, height as i64, &p, &pen);
        }
    }
}

/// Segments a binning chunk: the unit of parallel binning.
const CHUNK: usize = 4096;

/// The segments of one buffer binned by band, kept between frames (no allocation once the
/// vectors have grown), and the skirt's constants for the last w drawn.
#[derive(Debug)]
pub struct Raster {
    /// The vector kernel of the fast tier, if one runs.
    lanes: Option<Lanes>,
    pen: Option<Pen>,
    /// The chunks of the input: (step, its first segment).
    chunks: Vec<(usize, usize)>,
    /// The segments of each chunk by band.
    bins: Vec<Bin>,
}

/// One chunk's segments that draw something, sorted by buffer (flame, smoke) and band
/// (a stable counting sort).
#[derive(Clone, Debug, Default)]
struct Bin {
    /// Buffer j's band k's segments are `items[starts[i]..starts[i + 1]]` for
    /// i = j bands + k, in the order they came.
    starts: Vec<u32>,
    items: Vec<Prep>,
}

impl Bin {
    fn fill(&mut self, segs: &[Segment], kinds: [bool; 2], pen: &Pen, size: (usize, usize)) {
        let (width, height) = size;
        let bands = height.div_ceil(BAND);
        let n = 2 * bands;
        self.starts.clear();
        self.starts.resize(n + 2, 0);
        let each = |f: &mut dyn FnMut(usize, Prep)| {
            for s in segs {
                let j = s.smoke as usize;
                if kinds[j] {
                    if let Some(p) = Prep::new(s.a, s.b, s.ic, pen, width, height) {
                        f(j * bands, p);
                    }
                }
            }
        };
        // Counts at starts[i + 2], so that after the sums starts[i + 1] is where i's
        // segments begin and, moved up as they are placed, ends where they end.
        each(&mut |base, p| {
            for k in p.bands() {
                self.starts[base + k + 2] += 1;
            }
        });
        for i in 2..n + 2 {
            self.starts[i] += self.starts[i - 1];
        }
        // Every item below is written once: the old ones need no clearing.
        let total = self.starts[n + 1] as usize;
        if self.items.len() < total {
            self.items.resize(total, Prep::EMPTY);
        }
        self.items.truncate(total);
        let (starts, items) = (&mut self.starts, &mut self.items);
        each(&mut |base, p| {
            for k in p.bands() {
                let at = &mut starts[base + k + 1];
                items[*at as usize] = p;
                *at += 1;
            }
        });
    }

    fn band(&self, i: usize) -> &[Prep] {
        &self.items[self.starts[i] as usize..self.starts[i + 1] as usize]
    }
}

impl Default for Raster {
    fn default() -> Raster {
        Raster::new()
    }
}

impl Raster {
    /// The vector kernel of the run's kernels (`KAEN_VECTOR`, else the best the CPU has):
    /// AVX-512 where the CPU has its F, DQ, VL and IFMA, else AVX2; none for the scalar
    /// path. The same bits either way.
    pub fn new() -> Raster {
        let path = crate::num::vector::Kernels::default_for_run().path();
        Raster::with_kernel(Lanes::for_path(path, Lanes::on_cpu))
    }

    /// The best vector kernel the CPU has if `lanes`, else the scalar code only.
    pub fn with_lanes(lanes: bool) -> Raster {
        Raster::with_kernel(if lanes { Lanes::best() } else { None })
    }

    /// The fast tier by kernel `lanes` (which the CPU must have: see [`Lanes::on_cpu`]), or
    /// by the scalar code only.
    pub fn with_kernel(lanes: Option<Lanes>) -> Raster {
        Raster {
            lanes: lanes.and_then(Lanes::on_cpu),
            pen: None,
            chunks: Vec::new(),
            bins: Vec::new(),
        }
    }

    /// Whether a vector kernel runs.
    pub fn lanes(&self) -> bool {
        self.lanes.is_some()
    }

    /// The vector kernel that runs, if any.
    pub fn kernel(&self) -> Option<Lanes> {
        self.lanes
    }

    /// Clears `z` to `width` x `height` and draws into it every segment of `steps` whose
    /// `smoke` flag is `smoke`, with skirt half-width `w`: the same buffer as `z.segment` on
    /// each of them in turn.
    pub fn draw(
        &mut self,
        z: &mut ZBuffer,
        width: usize,
        height: usize,
        steps: &[&[Segment]],
        smoke: bool,
        w: i64,
    ) {
        let mut none = ZBuffer::default();
        let (kinds, flame, smoke_z) = if smoke {
            ([false, true], &mut none, z)
        } else {
            ([true, false], z, &mut none)
        };
        self.draw_kinds(flame, smoke_z, kinds, (width, height), steps, w);
    }

    /// [`Raster::draw`] of the flame segments into `flame` and the smoke ones into `smoke`,
    /// at once: chunks of segments are binned by buffer and band in parallel, then the bands
    /// of both buffers are drawn in parallel.
    pub fn draw_pair(
        &mut self,
        flame: &mut ZBuffer,
        smoke: &mut ZBuffer,
        width: usize,
        height: usize,
        steps: &[&[Segment]],
        w: i64,
    ) {
        self.draw_kinds(flame, smoke, [true, true], (width, height), steps, w);
    }

    fn draw_kinds(
        &mut self,
        flame: &mut ZBuffer,
        smoke: &mut ZBuffer,
        kinds: [bool; 2],
        size: (usize, usize),
        steps: &[&[Segment]],
        w: i64,
    ) {
        let (width, height) = size;
        for (z, _) in [&mut *flame, &mut *smoke]
            .into_iter()
            .zip(kinds)
            .filter(|k| k.1)
        {
            if z.width != width || z.height != height || z.data.len() != width * height {
                z.reset(width, height);
            }
        }
        if width == 0 || height == 0 {
            return;
        }
        if self.pen.as_ref().map(|p| p.w) != Some(w) {
            self.pen = Pen::new(w, true).map(|mut p| {
                p.lanes = self.lanes.filter(|_| p.table.is_some());
                p
            });
        }
        let bands = height.div_ceil(BAND);
        let mut n = 0;
        if let Some(pen) = &self.pen {
            self.chunks.clear();
            for (i, s) in steps.iter().enumerate() {
                self.chunks
                    .extend((0..s.len()).step_by(CHUNK).map(|start| (i, start)));
            }
            n = self.chunks.len();
            if self.bins.len() < n {
                self.bins.resize_with(n, Bin::default);
            }
            self.bins[..n]
                .par_iter_mut()
                .zip(self.chunks.par_iter())
                .for_each(|(bin, &(i, start))| {
                    let segs = &steps[i][start..(start + CHUNK).min(steps[i].len())];
                    bin.fill(segs, kinds, pen, size);
                });
        }
        let (pen, bins) = (&self.pen, &self.bins[..n]);
        fn tasks(
            data: &mut [u32],
            width: usize,
            first: usize,
        ) -> impl IndexedParallelIterator<Item = (usize, usize, &mut [u32])> {
            data.par_chunks_mut(BAND * width)
                .enumerate()
                .map(move |(k, band)| (first + k, k, band))
        }
        let fl: &mut [u32] = if kinds[0] { &mut flame.data } else { &mut [] };
        let sm: &mut [u32] = if kinds[1] { &mut smoke.data } else { &mut [] };
        tasks(fl, width, 0)
            .chain(tasks(sm, width, bands))
            .for_each(|(i, k, band)| {
                band.fill(0);
                let Some(pen) = pen else { return };
                let row0 = (k * BAND) as i64;
                let row1 = row0 + (band.len() / width) as i64;
                for bin in bins {
                    for p in bin.band(i) {
                        draw_rows(band, width, row0, row1, p, pen);
                    }
                }
            });
    }
}

/// A vector instruction set of the renderer's kernels (x86-64 only; other CPUs run the
/// scalar code): the fast tier's pixels and the compositing, each with its own check of the
/// CPU (`Lanes::on_cpu` here, `composite::cpu_has` there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lanes {
    /// `raster_avx512` (eight pixels at a time; AVX-512 F, DQ, VL, IFMA) and
    /// `composite_avx512` (sixteen; F, BW, VBMI).
    Avx512,
    /// `raster_avx2` (eight pixels at a time, their distances four at a time) and
    /// `composite_avx2` (eight).
    Avx2,
}

impl Lanes {
    /// Both, best first.
    pub const ALL: [Lanes; 2] = [Lanes::Avx512, Lanes::Avx2];

    /// The best kernel the CPU has.
    pub fn best() -> Option<Lanes> {
        Lanes::ALL.into_iter().find_map(Lanes::on_cpu)
    }

    /// The kernel for the run's kernel path: the first of those the path allows (AVX-512
    /// then AVX2 for AVX-512, AVX2 for AVX2, none for the others) that `has` admits (the
    /// CPU's check: the raster's and the compositing's differ).
    pub fn for_path(
        path: crate::num::vector::Path,
        has: impl Fn(Lanes) -> Option<Lanes>,
    ) -> Option<Lanes> {
        use crate::num::vector::Path;
        let allowed: &[Lanes] = match path {
            Path::Avx512 => &Lanes::ALL,
            Path::Avx2 => &[Lanes::Avx2],
            _ => &[],
        };
        allowed.iter().find_map(|&l| has(l))
    }

    /// `Some(self)` where the CPU has what the kernel uses.
    pub fn on_cpu(self) -> Option<Lanes> {
        #[cfg(target_arch = "x86_64")]
        let has = match self {
            Lanes::Avx512 => {
                crate::num::vector::cpu_has_avx512()
                    && std::arch::is_x86_feature_detected!("avx512ifma")
            }
            Lanes::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
        };
        #[cfg(not(target_arch = "x86_64"))]
        let has = false;
        has.then_some(self)
    }

    pub fn name(self) -> &'static str {
        match self {
            Lanes::Avx512 => "avx512",
            Lanes::Avx2 => "avx2",
        }
    }
}

/// The skirt half-width and what the formula derives from it, once per frame.
#[derive(Clone, Debug)]
struct Pen {
    w: i64,
    w2: i64,
    /// `w` as an invariant divisor, when the fast tier may use it (w <= 2^15).
    div_w: Option<Recip>,
    /// The fast tier's square roots by table, when asked for and w² <= 2^22.
    table: Option<SqrtTable>,
    /// The kernel segments within `LANES_R` run (with a table only).
    lanes: Option<Lanes>,
}

impl Pen {
    fn new(w: i64, table: bool) -> Option<Pen> {
        (w > 0).then(|| Pen {
            w,
            w2: w.wrapping_mul(w),
            div_w: (w <= FAST_R).then(|| Recip::new(w as u64)),
            table: (table && w <= 1 << 11).then(|| SqrtTable::new((w * w) as u32)),
            lanes: None,
        })
    }
}

/// The bound on |p - a|, |p - b| (per coordinate, Q8) under which the formula runs in i64:
/// then |ap|² < 2^31, |dot| < 2^31 (so dot² < 2^62), w² < 2^30 and ic (w - dist) < 2^47.
const FAST_R: i64 = 1 << 15;
/// Coordinates (Q8) within which the `i128` formula never wraps: with pixel centres below
/// 2^21 (frames of at most 4096 px, `MAX_PX`), |ap| < 2^32, |d|² < 2^63 and, in the middle
/// part where 0 < dot < |d|², dot² < 2^126.
const WIDE: i64 = 1 << 30;

/// How a segment is drawn (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Tier {
    /// The formula in i64, over conservative spans.
    Fast,
    /// The formula in i128 as written, over conservative spans.
    Wide,
    /// The formula as written, wrapping as it always has, over the bounding box.
    Any,
}

/// A segment ready to draw: its bounding box of pixels on the buffer, and its tier.
#[derive(Clone, Copy, Debug)]
struct Prep {
    a: (i64, i64),
    b: (i64, i64),
    ic: u32,
    tier: Tier,
    x0: i32,
    x1: i32,
    y0: i32,
    y1: i32,
}

impl Prep {
    /// A placeholder.
    const EMPTY: Prep = Prep {
        a: (0, 0),
        b: (0, 0),
        ic: 0,
        tier: Tier::Any,
        x0: 0,
        x1: 0,
        y0: 0,
        y1: 0,
    };

    /// `None` if the segment draws nothing (ic = 0, or its box is off the buffer).
    fn new(
        a: (i64, i64),
        b: (i64, i64),
        ic: u32,
        pen: &Pen,
        width: usize,
        height: usize,
    ) -> Option<Prep> {
        if ic == 0 || width == 0 || height == 0 || width.max(height) > 1 << 30 {
            return None;
        }
        let w = pen.w;
        // The pixel range of the formula as first written (wrapping as it did).
        let px_range = |lo: i64, hi: i64, n: usize| -> Option<(i32, i32)> {
            let first = lo.wrapping_sub(w).div_euclid(SUB).max(0);
            let last = hi.wrapping_add(w).div_euclid(SUB).min(n as i64 - 1);
            (first <= last).then_some((first as i32, last as i32))
        };
        let (x0, x1) = px_range(a.0.min(b.0), a.0.max(b.0), width)?;
        let (y0, y1) = px_range(a.1.min(b.1), a.1.max(b.1), height)?;
        let wide = [a.0, a.1, b.0, b.1]
            .iter()
            .all(|c| c.unsigned_abs() <= WIDE as u64)
            && w <= WIDE
            && width.max(height) <= 1 << 12;
        let tier = if !wide {
            Tier::Any
        } else {
            let d = (b.0 - a.0, b.1 - a.1);
            let r = d.0.abs().max(d.1.abs()) + w + 2 * SUB;
            if r <= FAST_R && pen.div_w.is_some() {
                Tier::Fast
            } else {
                Tier::Wide
            }
        };
        Some(Prep {
            a,
            b,
            ic,
            tier,
            x0,
            x1,
            y0,
            y1,
        })
    }

    /// The bands its rows touch.
    fn bands(&self) -> std::ops::RangeInclusive<usize> {
        self.y0 as usize / BAND..=self.y1 as usize / BAND
    }
}

/// Draws `p` into the rows [row0, row1) of a buffer slice `data` that starts at row `row0`.
#[inline]
fn draw_rows(data: &mut [u32], width: usize, row0: i64, row1: i64, p: &Prep, pen: &Pen) {
    let (y0, y1) = ((p.y0 as i64).max(row0), (p.y1 as i64).min(row1 - 1));
    if y0 > y1 {
        return;
    }
    match (p.tier, &pen.table) {
        (Tier::Fast, Some(t)) => fast_rows(data, width, row0, y0, y1, p, pen, t),
        (Tier::Fast, None) => fast_rows(data, width, row0, y0, y1, p, pen, &Plain),
        (Tier::Wide, _) => general_rows(data, width, row0, y0, y1, p, pen, true),
        (Tier::Any, _) => general_rows(data, width, row0, y0, y1, p, pen, false),
    }
}

/// floor(n / d) for n <= 2^63 by a multiplication: m = floor((2^64 - 1) / d) >= 2^64 / d - 1
/// makes n m / 2^64 fall short of n / d by at most n / 2^64 <= 1/2, so one correction step
/// is exact.
#[derive(Clone, Copy, Debug)]
struct Recip {
    d: u64,
    m: u64,
}

impl Recip {
    fn new(d: u64) -> Recip {
        Recip { d, m: u64::MAX / d }
    }

    #[inline(always)]
    fn div(self, n: u64) -> u64 {
        let q = ((n as u128 * self.m as u128) >> 64) as u64;
        q + (n - q * self.d >= self.d) as u64
    }
}

/// Exact integer square roots of the values up to w².
trait Isqrt {
    fn isqrt(&self, x: u32) -> u32;
}

/// `u32::isqrt`.
struct Plain;

impl Isqrt for Plain {
    #[inline(always)]
    fn isqrt(&self, x: u32) -> u32 {
        x.isqrt()
    }
}

/// isqrt by one table, exact for x <= w² (tested for every x up to 2^22): entry x below
/// 1024 is isqrt(x); above, entry 1008 + x / 64 is c = isqrt(64 j) for j = x / 64 >= 16,
/// which is isqrt(x) or one less (sqrt(64 j + 64) - sqrt(64 j) <= 1 for j >= 16), and one
/// comparison decides (it never moves an exact entry).
#[derive(Clone, Debug)]
pub(super) struct SqrtTable {
    /// One entry more than the values need, so that a 32-bit gather of the last one stays
    /// inside.
    pub t: Vec<u16>,
}

impl SqrtTable {
    pub(super) fn new(w2: u32) -> SqrtTable {
        let n = Self::index(w2.max(1023)) + 2;
        SqrtTable {
            t: (0..n as u32)
                .map(|i| if i < 1024 { i } else { (i - 1008) << 6 }.isqrt() as u16)
                .collect(),
        }
    }

    #[inline(always)]
    fn index(x: u32) -> usize {
        (if x < 1024 { x } else { (x >> 6) + 1008 }) as usize
    }
}

impl Isqrt for SqrtTable {
    #[inline(always)]
    fn isqrt(&self, x: u32) -> u32 {
        let c = self.t[Self::index(x)] as u32;
        c + ((c + 1) * (c + 1) <= x) as u32
    }
}

/// Slack (Q8) of a span's ends for the Q16 slope's rounding (less than 1.5 in Q8).
const PAD: i64 = 4;

/// A fast-tier segment's constants, and the span of each row.
#[derive(Clone, Copy, Debug)]
pub(super) struct FastSeg {
    pub a: (i64, i64),
    pub b: (i64, i64),
    pub d: (i64, i64),
    pub len2: i64,
    pub ic: u32,
    /// The lanes' bound holds: |p - a|, |p - b| < 2^12 per coordinate (see `LANES_R`).
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    pub lanes: bool,
    ymin: i64,
    ymax: i64,
    xmin: i64,
    xmax: i64,
    /// dx / dy in Q16 for the spans, once asked for (`with_slope`: a division, which the
    /// rows over the box need not pay).
    slope_q16: Option<i64>,
    /// The box's first and last pixel of a row, on the buffer.
    pub x0: i64,
    pub x1: i64,
}

/// The bound on the fast tier's |p - a|, |p - b| under which the vector kernels' values fit
/// their multiplications: |dot| < 2^25, so dot² < 2^50 (AVX-512's 52-bit products), |d|² <
/// 2^25 (AVX2's `DivLen2`), offsets below 2^12 (32-bit products); ic (w - dist) < 2^44.
pub(super) const LANES_R: i64 = 1 << 12;
/// Pixels a step of the AVX-512 kernel; the vector kernels' widest box drawn without spans.
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(super) const SUB_LANES: i64 = 8;

impl FastSeg {
    #[inline(always)]
    fn new(p: &Prep, w: i64) -> FastSeg {
        let (a, b) = (p.a, p.b);
        let d = (b.0 - a.0, b.1 - a.1);
        FastSeg {
            a,
            b,
            d,
            len2: d.0 * d.0 + d.1 * d.1,
            ic: p.ic,
            lanes: d.0.abs().max(d.1.abs()) + w + 2 * SUB <= LANES_R,
            ymin: a.1.min(b.1),
            ymax: a.1.max(b.1),
            xmin: a.0.min(b.0),
            xmax: a.0.max(b.0),
            slope_q16: None,
            x0: p.x0 as i64,
            x1: p.x1 as i64,
        }
    }

    /// The segment with its slope, for [`FastSeg::span`].
    #[inline(always)]
    pub fn with_slope(self) -> FastSeg {
        let d = self.d;
        FastSeg {
            slope_q16: Some(if d.1 == 0 { 0 } else { (d.0 << 16) / d.1 }),
            ..self
        }
    }

    /// The pixels [first, last] of row py that may lie within w of the segment: its points
    /// within w of the row's centre in y have y in [lo, hi] and x between x(lo) and x(hi),
    /// and a pixel within w of the segment lies within w of one of them in x.
    #[inline(always)]
    pub fn span(&self, py: i64, w: i64) -> Option<(i64, i64)> {
        let yc = py * SUB + SUB / 2;
        let (lo, hi) = ((yc - w).max(self.ymin), (yc + w).min(self.ymax));
        if lo > hi {
            return None;
        }
        let (sl, sr) = if self.d.1 == 0 {
            (self.xmin, self.xmax)
        } else {
            // Without `with_slope` (never, in the loops), the same value, dearer.
            let slope = self
                .slope_q16
                .unwrap_or_else(|| (self.d.0 << 16) / self.d.1);
            let xa = self.a.0 + (((lo - self.a.1) * slope) >> 16);
            let xb = self.a.0 + (((hi - self.a.1) * slope) >> 16);
            (xa.min(xb), xa.max(xb))
        };
        let first = (sl - w - PAD).div_euclid(SUB).max(self.x0);
        let last = (sr + w + PAD).div_euclid(SUB).min(self.x1);
        (first <= last).then_some((first, last))
    }
}

/// The fast tier: the formula in i64 over each row's span, without branches per pixel.
#[allow(clippy::too_many_arguments)]
#[inline]
fn fast_rows<S: Isqrt>(
    data: &mut [u32],
    width: usize,
    row0: i64,
    y0: i64,
    y1: i64,
    p: &Prep,
    pen: &Pen,
    sq: &S,
) {
    let (w, w2) = (pen.w, pen.w2);
    let Some(div_w) = pen.div_w else { return };
    let s = FastSeg::new(p, w);
    let (a, b, d, len2) = (s.a, s.b, s.d, s.len2);
    #[cfg(target_arch = "x86_64")]
    if let (true, Some(lanes), Some(t)) = (s.lanes, pen.lanes, &pen.table) {
        match lanes {
            Lanes::Avx512 => {
                // floor((2^64 - 1) / w) >> 12 = floor((2^52 - 1) / w): no multiple of w lies
                // in between (2^52 - 1, 2^52 - 2^-12], the two numerators over 2^12.
                let wm = (w, div_w.m >> 12);
                // SAFETY: `pen.lanes` names only a kernel the CPU has; the segment's bound
                // is `s.lanes`, w <= 2^11 where there is a table.
                unsafe { super::raster_avx512::rows(data, width, row0, (y0, y1), &s, wm, t) };
                return;
            }
            Lanes::Avx2 => {
                // SAFETY: as above.
                unsafe { super::raster_avx2::rows(data, width, row0, (y0, y1), &s, w, t) };
                return;
            }
        }
    }
    let s = s.with_slope();
    let div_len2 = Recip::new(len2.max(1) as u64);
    let ic = s.ic as u64;
    let step_dot = SUB * d.0;
    for py in y0..=y1 {
        let Some((first, last)) = s.span(py, w) else {
            continue;
        };
        let yc = py * SUB + SUB / 2;
        let apy = yc - a.1;
        let bpy = yc - b.1;
        let (apy2, bpy2) = (apy * apy, bpy * bpy);
        let mut apx = first * SUB + SUB / 2 - a.0;
        let mut dot = apx * d.0 + apy * d.1;
        let row = &mut data[(py - row0) as usize * width..][first as usize..=last as usize];
        for cell in row.iter_mut() {
            let ap2 = apx * apx + apy2;
            let bpx = apx - d.0;
            let bp2 = bpx * bpx + bpy2;
            // |ap|² minus the squared projection: the squared distance to the line.
            let mid = (ap2 - div_len2.div((dot * dot) as u64) as i64).max(0);
            let dist2 = if dot <= 0 {
                ap2
            } else if dot >= len2 {
                bp2
            } else {
                mid
            };
            // Outside the skirt, isqrt(w²) = w gives 0.
            let dist = sq.isqrt(dist2.min(w2) as u32) as u64;
            let v = div_w.div(ic * (w as u64 - dist)) as u32;
            *cell = (*cell).max(v);
            apx += SUB;
            dot += step_dot;
        }
    }
}

/// The formula as first written, in i128 with wrapping arithmetic (which never wraps in the
/// wide tier), over each row's span (`spans`, wide tier) or the whole box.
#[allow(clippy::too_many_arguments)]
fn general_rows(
    data: &mut [u32],
    width: usize,
    row0: i64,
    y0: i64,
    y1: i64,
    p: &Prep,
    pen: &Pen,
    spans: bool,
) {
    let (a, b, ic, w) = (p.a, p.b, p.ic, pen.w);
    let d = (b.0.wrapping_sub(a.0) as i128, b.1.wrapping_sub(a.1) as i128);
    let len2 = d.0.wrapping_mul(d.0).wrapping_add(d.1.wrapping_mul(d.1));
    let w2 = (w as i128) * (w as i128);
    let (ymin, ymax) = (a.1.min(b.1), a.1.max(b.1));
    let (xmin, xmax) = (a.0.min(b.0), a.0.max(b.0));
    let sq = |v: (i128, i128)| v.0.wrapping_mul(v.0).wrapping_add(v.1.wrapping_mul(v.1));
    for py in y0..=y1 {
        let (mut x0, mut x1) = (p.x0 as i64, p.x1 as i64);
        if spans {
            // As in the fast tier, with exact divisions (|y - a.y| |dx| < 2^62 here).
            let yc = py * SUB + SUB / 2;
            let (lo, hi) = ((yc - w).max(ymin), (yc + w).min(ymax));
            if lo > hi {
                continue;
            }
            let (sl, sr) = if d.1 == 0 {
                (xmin, xmax)
            } else {
                let (dx, dy) = (d.0 as i64, d.1 as i64);
                let xa = a.0 + (lo - a.1) * dx / dy;
                let xb = a.0 + (hi - a.1) * dx / dy;
                (xa.min(xb), xa.max(xb))
            };
            x0 = x0.max((sl - w - PAD).div_euclid(SUB));
            x1 = x1.min((sr + w + PAD).div_euclid(SUB));
        }
        let row = &mut data[(py - row0) as usize * width..];
        for px in x0..=x1 {
            let pc = (px * SUB + SUB / 2, py * SUB + SUB / 2);
            let ap = (
                pc.0.wrapping_sub(a.0) as i128,
                pc.1.wrapping_sub(a.1) as i128,
            );
            let dot = ap.0.wrapping_mul(d.0).wrapping_add(ap.1.wrapping_mul(d.1));
            let dist2 = if len2 == 0 || dot <= 0 {
                sq(ap)
            } else if dot >= len2 {
                sq((
                    pc.0.wrapping_sub(b.0) as i128,
                    pc.1.wrapping_sub(b.1) as i128,
                ))
            } else {
                sq(ap).wrapping_sub(dot.wrapping_mul(dot) / len2).max(0)
            };
            if dist2 >= w2 {
                continue;
            }
            let dist = (dist2 as u128).isqrt() as i64;
            let v = ((ic as i64).wrapping_mul(w - dist) / w) as u32;
            let cell = &mut row[px as usize];
            if v > *cell {
                *cell = v;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rasteriser as it was first written (one segment, every pixel of its bounding box,
    /// the formula in i128), with its release build's wrapping made explicit: the reference
    /// the banded, spanned, i64 one must equal bit for bit.
    pub(crate) fn reference_segment(
        z: &mut ZBuffer,
        a: (i64, i64),
        b: (i64, i64),
        ic: u32,
        w: i64,
    ) {
        if ic == 0 || w <= 0 || z.width == 0 || z.height == 0 {
            return;
        }
        let px_range = |lo: i64, hi: i64, n: usize| -> Option<(i64, i64)> {
            let first = lo.wrapping_sub(w).div_euclid(SUB).max(0);
            let last = hi.wrapping_add(w).div_euclid(SUB).min(n as i64 - 1);
            (first <= last).then_some((first, last))
        };
        let Some((x0, x1)) = px_range(a.0.min(b.0), a.0.max(b.0), z.width) else {
            return;
        };
        let Some((y0, y1)) = px_range(a.1.min(b.1), a.1.max(b.1), z.height) else {
            return;
        };
        let d = (b.0.wrapping_sub(a.0) as i128, b.1.wrapping_sub(a.1) as i128);
        let len2 = d.0.wrapping_mul(d.0).wrapping_add(d.1.wrapping_mul(d.1));
        let w2 = (w as i128) * (w as i128);
        for py in y0..=y1 {
            for px in x0..=x1 {
                let p = (px * SUB + SUB / 2, py * SUB + SUB / 2);
                let ap = (p.0.wrapping_sub(a.0) as i128, p.1.wrapping_sub(a.1) as i128);
                let dot = ap.0.wrapping_mul(d.0).wrapping_add(ap.1.wrapping_mul(d.1));
                let dist2 = if len2 == 0 || dot <= 0 {
                    ap.0.wrapping_mul(ap.0)
                        .wrapping_add(ap.1.wrapping_mul(ap.1))
                } else if dot >= len2 {
                    let bp = (p.0.wrapping_sub(b.0) as i128, p.1.wrapping_sub(b.1) as i128);
                    bp.0.wrapping_mul(bp.0)
                        .wrapping_add(bp.1.wrapping_mul(bp.1))
                } else {
                    (ap.0
                        .wrapping_mul(ap.0)
                        .wrapping_add(ap.1.wrapping_mul(ap.1))
                        .wrapping_sub(dot.wrapping_mul(dot) / len2))
                    .max(0)
                };
                if dist2 >= w2 {
                    continue;
                }
                let dist = (dist2 as u128).isqrt() as i64;
                let v = ((ic as i64).wrapping_mul(w - dist) / w) as u32;
                let cell = &mut z.data[py as usize * z.width + px as usize];
                if v > *cell {
                    *cell = v;
                }
            }
        }
    }

    /// Across a long horizontal segment the profile is the tent ic (1 - d/w), within one
    /// intensity level.
    #[test]
    fn one_segment_is_a_tent() {
        let mut z = ZBuffer::new(64, 64);
        let (ic, w) = (60000u32, 6 * SUB);
        let y = 32 * SUB + SUB / 2; // on a row of pixel centres
        z.segment((8 * SUB, y), (56 * SUB, y), ic, w);
        for py in 20..45usize {
            let d = (py as f64 - 32.0).abs();
            let tent = (ic as f64 * (1.0 - d / 6.0)).max(0.0);
            let got = z.data[py * 64 + 32] as f64;
            assert!((got - tent).abs() <= 1.0, "row {py}: {got} vs {tent}");
        }
        // The end cone: beyond the end point the value falls with the distance to it.
        let got = z.data[32 * 64 + 59] as f64;
        assert!((got - ic as f64 * (1.0 - 3.5 / 6.0)).abs() <= 1.0 + ic as f64 * 0.01);
        assert_eq!(z.data[32 * 64 + 63], 0);
    }

    #[test]
    fn overlapping_segments_keep_the_maximum_not_the_sum() {
        let mut z = ZBuffer::new(32, 32);
        let y = 16 * SUB + SUB / 2;
        z.segment((4 * SUB, y), (28 * SUB, y), 30000, 4 * SUB);
        let one = z.data.clone();
        z.segment((4 * SUB, y), (28 * SUB, y), 30000, 4 * SUB);
        assert_eq!(z.data, one, "the same segment twice changes nothing");
        let x = 16 * SUB + SUB / 2;
        z.segment((x, 4 * SUB), (x, 28 * SUB), 20000, 4 * SUB);
        assert_eq!(
            z.data[16 * 32 + 16],
            30000,
            "the crossing keeps the higher ridge"
        );
        assert_eq!(z.data[8 * 32 + 16], 20000);
    }

    #[test]
    fn the_square_root_table_is_exact() {
        let t = SqrtTable::new(1 << 22);
        for x in 0..=1u32 << 22 {
            assert_eq!(t.isqrt(x), x.isqrt(), "{x}");
        }
        for w in [1u32, 2, 31, 32, 33, 64, 512, 768, 2047, 2048] {
            let t = SqrtTable::new(w * w);
            assert_eq!(t.isqrt(w * w), w);
            assert_eq!(t.isqrt(w * w - 1), w - 1);
        }
    }

    /// A random segment of one of the kinds the renderer must draw exactly as the reference:
    /// short, partly or wholly off the buffer, zero length, long, and far beyond any frame.
    fn random_segment(r: &mut crate::rng::Stream, width: usize, height: usize) -> Segment {
        let (fw, fh) = (width as i64 * SUB, height as i64 * SUB);
        let near = |r: &mut crate::rng::Stream, m: i64| {
            let x = r.below((fw + 2 * m) as u64) as i64 - m;
            let y = r.below((fh + 2 * m) as u64) as i64 - m;
            (x, y)
        };
        let a = near(r, 8 * SUB);
        let kind = r.below(8);
        let b = match kind {
            // A streamline of a step: up to 12 px.
            0..=2 => (
                a.0 + r.below(24 * SUB as u64) as i64 - 12 * SUB,
                a.1 + r.below(24 * SUB as u64) as i64 - 12 * SUB,
            ),
            3 => a,
            // Long: anywhere near or far off the frame.
            4 => near(r, 64 * SUB),
            5 => near(r, 4000 * SUB),
            // Horizontal or vertical.
            6 => {
                if r.below(2) == 0 {
                    (a.0 + r.below(40 * SUB as u64) as i64 - 20 * SUB, a.1)
                } else {
                    (a.0, a.1 + r.below(40 * SUB as u64) as i64 - 20 * SUB)
                }
            }
            // Far beyond any frame (the wide and the wrapping tiers).
            _ => {
                let far = [
                    1i64 << 29,
                    1 << 30,
                    (1 << 30) + 1,
                    1 << 40,
                    1 << 62,
                    i64::MAX,
                ];
                let f = far[r.below(far.len() as u64) as usize];
                let s = if r.below(2) == 0 { 1 } else { -1 };
                match r.below(3) {
                    0 => (s * f, a.1),
                    1 => (a.0, s * f),
                    _ => (s * f, if r.below(2) == 0 { i64::MIN } else { f }),
                }
            }
        };
        let (a, b) = if r.below(2) == 0 { (a, b) } else { (b, a) };
        let ic = match r.below(6) {
            0 => 0,
            1 => 1,
            2 => 65535,
            3 => u32::MAX,
            _ => r.below(1 << 32) as u32,
        };
        Segment {
            a,
            b,
            ic,
            smoke: r.below(2) == 0,
        }
    }

    /// The banded, spanned, i64 rasteriser against the reference on random segments of every
    /// kind, for skirts from 1/256 px to far wider than the frame, at 1 and 3 threads, and
    /// one segment at a time through `ZBuffer::segment`.
    #[test]
    fn equals_the_reference_on_random_segments() {
        let mut r = crate::rng::Stream::new(7, 3);
        let pools: Vec<_> = [1, 3]
            .map(|n| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .unwrap()
            })
            .into();
        // The scalar code and every vector kernel this CPU has.
        let mut rasters = vec![Raster::with_kernel(None)];
        for k in Lanes::ALL {
            match k.on_cpu() {
                Some(k) => rasters.push(Raster::with_kernel(Some(k))),
                None => crate::skip::skipped(format_args!(
                    "the {} kernel (this CPU does not have it)",
                    k.name()
                )),
            }
        }
        for round in 0..300 {
            // The last with several bands (and segments across their edges).
            let sizes = [(1, 1), (7, 5), (37, 23), (64, 48), (130, 97), (40, 300)];
            let (width, height) = sizes[round % sizes.len()];
            let ws = [
                1,
                2,
                3,
                64,
                100,
                512,
                768,
                1536,
                2048,
                2049,
                16384,
                1 << 15,
                1 << 20,
                1 << 31,
                0,
                -5,
            ];
            let w = ws[r.below(ws.len() as u64) as usize];
            let n = 1 + r.below(60) as usize;
            let segs: Vec<Segment> = (0..n)
                .map(|_| random_segment(&mut r, width, height))
                .collect();
            for smoke in [false, true] {
                let mut want = ZBuffer::new(width, height);
                for s in segs.iter().filter(|s| s.smoke == smoke) {
                    reference_segment(&mut want, s.a, s.b, s.ic, w);
                }
                let mut one = ZBuffer::new(width, height);
                for s in segs.iter().filter(|s| s.smoke == smoke) {
                    one.segment(s.a, s.b, s.ic, w);
                }
                assert_eq!(one, want, "segment() one by one, round {round}, w {w}");
                // Two steps' slices, as an exposure gives them.
                let (x, y) = segs.split_at(n / 2);
                for pool in &pools {
                    for raster in rasters.iter_mut() {
                        let mut z = ZBuffer::new(3, 3);
                        z.data.fill(7);
                        pool.install(|| raster.draw(&mut z, width, height, &[x, y], smoke, w));
                        let threads = pool.current_num_threads();
                        let lanes = raster.kernel().map_or("scalar", Lanes::name);
                        assert_eq!(
                            z, want,
                            "round {round}, w {w}, {threads} threads, lanes {lanes}"
                        );
                    }
                }
            }
        }
    }

    /// The AVX2 kernel's whole stores stay inside the rows it is given: a buffer whose last
    /// pixel is the last word before an unmapped page (a store one pixel beyond it faults
    /// and ends the test binary), every width from 1 to 24, short segments all over it and
    /// at its last row's end, with a skirt of a power of two and one not; the pixels equal
    /// the rasteriser as first written. (The pixels beyond the mask are written back as
    /// they were, so only a fault shows a store too long.)
    #[cfg(all(target_arch = "x86_64", target_os = "linux"))]
    #[test]
    fn the_avx2_kernel_stores_only_inside_its_rows() {
        let Some(lanes) = Lanes::Avx2.on_cpu() else {
            crate::skip::skipped("the AVX2 kernel's stores (this CPU has no AVX2)");
            return;
        };
        let page = 4096;
        // SAFETY: a fresh anonymous mapping of two pages, the second made inaccessible; the
        // slices below lie in the first, and the mapping is removed at the end.
        let base = unsafe {
            let m = libc::mmap(
                std::ptr::null_mut(),
                2 * page,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            assert_ne!(m, libc::MAP_FAILED);
            assert_eq!(
                libc::mprotect(m.cast::<u8>().add(page).cast(), page, libc::PROT_NONE),
                0
            );
            m.cast::<u8>()
        };
        let mut r = crate::rng::Stream::new(11, 7);
        for width in 1..=24usize {
            let height = 9;
            let n = width * height;
            // SAFETY: n u32 ending at the first page's end, inside the mapping.
            let data =
                unsafe { std::slice::from_raw_parts_mut(base.add(page - 4 * n).cast::<u32>(), n) };
            for w in [512, 768] {
                let mut pen = Pen::new(w, true).unwrap();
                pen.lanes = Some(lanes);
                data.fill(0);
                let mut want = ZBuffer::new(width, height);
                for k in 0..200 {
                    let mut s = random_segment(&mut r, width, height);
                    if k % 2 == 0 {
                        // Around the end of the last row.
                        let end = (width as i64 * SUB, height as i64 * SUB);
                        let near = |r: &mut crate::rng::Stream| r.below(6 * SUB as u64) as i64;
                        s.a = (end.0 - near(&mut r), end.1 - near(&mut r));
                        s.b = (
                            s.a.0 + near(&mut r) - 3 * SUB,
                            s.a.1 + near(&mut r) - 3 * SUB,
                        );
                    }
                    reference_segment(&mut want, s.a, s.b, s.ic, w);
                    if let Some(p) = Prep::new(s.a, s.b, s.ic, &pen, width, height) {
                        draw_rows(data, width, 0, height as i64, &p, &pen);
                    }
                }
                assert_eq!(&data[..], &want.data[..], "width {width}, w {w}");
            }
        }
        // SAFETY: the mapping made above, no slice of it alive.
        assert_eq!(unsafe { libc::munmap(base.cast(), 2 * page) }, 0);
    }

    /// Each kernel path's raster kernel: AVX-512 falls back to AVX2 where the CPU lacks
    /// IFMA (or AVX-512), AVX2 never takes AVX-512, the others take none.
    #[test]
    fn each_path_takes_its_kernel() {
        use crate::num::vector::Path;
        let all = |l: Lanes| Some(l);
        let no512 = |l: Lanes| (l != Lanes::Avx512).then_some(l);
        assert_eq!(Lanes::for_path(Path::Avx512, all), Some(Lanes::Avx512));
        assert_eq!(Lanes::for_path(Path::Avx512, no512), Some(Lanes::Avx2));
        assert_eq!(Lanes::for_path(Path::Avx2, all), Some(Lanes::Avx2));
        assert_eq!(Lanes::for_path(Path::Avx2, |_| None), None);
        for p in Path::ALL
            .into_iter()
            .filter(|p| !matches!(p, Path::Avx512 | Path::Avx2))
        {
            assert_eq!(Lanes::for_path(p, all), None, "{}", p.name());
        }
        // And on this CPU: the best it has for AVX-512; AVX2 where it has AVX2.
        assert_eq!(Lanes::for_path(Path::Avx512, Lanes::on_cpu), Lanes::best());
        #[cfg(target_arch = "x86_64")]
        {
            let has = std::arch::is_x86_feature_detected!("avx2");
            assert_eq!(
                Lanes::for_path(Path::Avx2, Lanes::on_cpu),
                has.then_some(Lanes::Avx2)
            );
            assert_eq!(Lanes::best().is_some(), has, "AVX2 is the least kernel");
        }
    }

    #[test]
    fn reciprocal_division_is_exact() {
        let mut r = crate::rng::Stream::new(11, 1);
        for _ in 0..200_000 {
            let d = match r.below(4) {
                0 => r.below(64) + 1,
                1 => r.below(1 << 16) + 1,
                2 => r.below(1 << 31) + 1,
                _ => r.below(1 << 62) + 1,
            };
            let n = match r.below(3) {
                0 => r.below(1 << 62),
                1 => (1 << 62) - 1 - r.below(1 << 20),
                _ => r.below(d * 4 + 1).min((1 << 62) - 1),
            };
            assert_eq!(Recip::new(d).div(n), n / d, "{n} / {d}");
        }
        // The AVX-512 kernel's 52-bit reciprocal of w, from the 64-bit one.
        for d in (1..1 << 16).chain((0..10_000).map(|_| r.below(1 << 62) + 1)) {
            assert_eq!(Recip::new(d).m >> 12, ((1u64 << 52) - 1) / d, "{d}");
        }
        for d in [1, 2, 3, 7, 255, 256, 65535, (1 << 31) - 1, 1 << 31] {
            for n in [0, 1, d - 1, d, d + 1, (1 << 62) - 1, (1 << 62) - d] {
                assert_eq!(Recip::new(d).div(n), n / d, "{n} / {d}");
            }
        }
    }
}
