//! The 3x3 low-pass filter (docs/method.md §5): weights 1 2 1 / 2 4 2 / 1 2 1 over 16, edges replicated,
//! rounded to nearest.

pub fn low_pass(src: &[u32], w: usize, h: usize, out: &mut Vec<u32>) {
    out.clear();
    out.resize(w * h, 0);
    const K: [[u64; 3]; 3] = [[1, 2, 1], [2, 4, 2], [1, 2, 1]];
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
}
