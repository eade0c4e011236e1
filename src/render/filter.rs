//! The 3x3 low-pass filter (docs/method.md §5): weights 1 2 1 / 2 4 2 / 1 2 1 over 16, edges replicated,
//! rounded to nearest.

use super::raster::BAND;
use rayon::prelude::*;

const K: [[u64; 3]; 3] = [[1, 2, 1], [2, 4, 2], [1, 2, 1]];

/// Filters `src` (`w` x `h`) into `out`, in parallel bands of rows (each output pixel is a
/// function of `src` alone, so any thread count gives the same bits).
pub fn low_pass(src: &[u32], w: usize, h: usize, out: &mut Vec<u32>) {
    // Every pixel is written below: the old values need no clearing.
    out.resize(w * h, 0);
    if w == 0 || h == 0 {
        return;
    }
    let src = &src[..w * h];
    out.par_chunks_mut(BAND * w)
        .enumerate()
        .for_each(|(k, band)| {
            let y0 = k * BAND;
            let rows = band.len() / w;
            // Below 2^28 the 16 weighted values and the rounding fit in u32.
            let (s0, s1) = (y0.saturating_sub(1), (y0 + rows + 1).min(h));
            // (Every value below 2^28 when their bitwise or is: a fold the compiler
            // vectorises, where `all` stops at each value.)
            let small = src[s0 * w..s1 * w].iter().fold(0, |a, &v| a | v) < 1 << 28;
            for (r, out_row) in band.chunks_mut(w).enumerate() {
                let y = y0 + r;
                let row = |yy: usize| &src[yy * w..(yy + 1) * w];
                let rows = [row(y.saturating_sub(1)), row(y), row((y + 1).min(h - 1))];
                filter_row(rows, out_row, small);
            }
        });
}

/// One output row from the rows above, at and below it (edges replicated).
#[inline]
fn filter_row(rows: [&[u32]; 3], out: &mut [u32], small: bool) {
    let w = out.len();
    // The general formula (u64), for the two edge columns and for large values.
    let px = |x: usize| -> u32 {
        let mut acc = 0u64;
        for (row, k) in rows.iter().zip(K) {
            for (dx, k) in k.iter().enumerate() {
                let xx = (x + dx).saturating_sub(1).min(w - 1);
                acc += k * row[xx] as u64;
            }
        }
        ((acc + 8) / 16) as u32
    };
    if !small || w < 3 {
        for (x, o) in out.iter_mut().enumerate() {
            *o = px(x);
        }
        return;
    }
    out[0] = px(0);
    out[w - 1] = px(w - 1);
    let n = w - 2;
    let [r0, r1, r2] = rows;
    let (a0, a1, a2) = (&r0[..n], &r0[1..n + 1], &r0[2..n + 2]);
    let (b0, b1, b2) = (&r1[..n], &r1[1..n + 1], &r1[2..n + 2]);
    let (c0, c1, c2) = (&r2[..n], &r2[1..n + 1], &r2[2..n + 2]);
    let o = &mut out[1..n + 1];
    for i in 0..n {
        let top = a0[i] + 2 * a1[i] + a2[i];
        let mid = b0[i] + 2 * b1[i] + b2[i];
        let bot = c0[i] + 2 * c1[i] + c2[i];
        o[i] = (top + 2 * mid + bot + 8) >> 4;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impulse_gives_the_kernel() {
        let (w, h) = (5, 5);
        let mut img = vec![0u32; w * h];
        img[2 * w + 2] = 1600;
        let mut out = Vec::new();
        low_pass(&img, w, h, &mut out);
        let want = [[100, 200, 100], [200, 400, 200], [100, 200, 100]];
        for y in 0..h {
            for x in 0..w {
                let inside = (1..=3).contains(&x) && (1..=3).contains(&y);
                let expect = if inside { want[y - 1][x - 1] } else { 0 };
                assert_eq!(out[y * w + x], expect, "({x}, {y})");
            }
        }
        assert_eq!(out.iter().sum::<u32>(), 1600, "the filter keeps the total");
    }

    /// The filter as first written: the reference for the banded one.
    fn reference(src: &[u32], w: usize, h: usize) -> Vec<u32> {
        let mut out = vec![0; w * h];
        for y in 0..h {
            for x in 0..w {
                let mut acc = 0u64;
                for (dy, row) in K.iter().enumerate() {
                    let yy = (y + dy).saturating_sub(1).min(h - 1);
                    for (dx, k) in row.iter().enumerate() {
                        let xx = (x + dx).saturating_sub(1).min(w - 1);
                        acc += k * src[yy * w + xx] as u64;
                    }
                }
                out[y * w + x] = ((acc + 8) / 16) as u32;
            }
        }
        out
    }

    /// Random images of every small size and a few large ones, with values below and above
    /// 2^28 (the u32 path and the u64 one), equal the reference at 1 and 3 threads.
    #[test]
    fn equals_the_reference_at_any_thread_count() {
        let mut r = crate::rng::Stream::new(5, 2);
        let mut sizes: Vec<(usize, usize)> =
            (1..6).flat_map(|w| (1..6).map(move |h| (w, h))).collect();
        sizes.extend([(64, 40), (33, 17), (100, 3), (3, 100)]);
        for (w, h) in sizes {
            for top in [1u64 << 16, 1 << 28, 1 << 32] {
                let src: Vec<u32> = (0..w * h)
                    .map(|_| {
                        if r.below(3) == 0 {
                            0
                        } else {
                            r.below(top) as u32
                        }
                    })
                    .collect();
                let want = reference(&src, w, h);
                for threads in [1, 3] {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .unwrap();
                    let mut out = Vec::new();
                    pool.install(|| low_pass(&src, w, h, &mut out));
                    assert_eq!(out, want, "{w}x{h}, values below {top}, {threads} threads");
                }
            }
        }
    }
}
