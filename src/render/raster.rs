//! Ridge lines into a max Z-buffer (docs/method.md §5): a unit streamline of intensity ic contributes
//! `ic * max(0, 1 - dist(p, segment) / w)` at pixel centre p (the two skirt quadrilaterals
//! and the end cones in one formula), and each pixel keeps the largest value. Coordinates are
//! pixels with 8 fractional bits, row 0 at the top; distances are exact integer square roots.

use super::SUB;

#[derive(Clone, Debug, PartialEq, Eq)]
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

    /// Draws the ridge of segment a -> b (Q8 pixels) with height `ic` and skirt half-width
    /// `w` (Q8 pixels).
    pub fn segment(&mut self, a: (i64, i64), b: (i64, i64), ic: u32, w: i64) {
        if ic == 0 || w <= 0 || self.width == 0 || self.height == 0 {
            return;
        }
        let px_range = |lo: i64, hi: i64, n: usize| -> Option<(i64, i64)> {
            let first = (lo - w).div_euclid(SUB).max(0);
            let last = (hi + w).div_euclid(SUB).min(n as i64 - 1);
            (first <= last).then_some((first, last))
        };
        let Some((x0, x1)) = px_range(a.0.min(b.0), a.0.max(b.0), self.width) else {
            return;
        };
        let Some((y0, y1)) = px_range(a.1.min(b.1), a.1.max(b.1), self.height) else {
            return;
        };
        let d = ((b.0 - a.0) as i128, (b.1 - a.1) as i128);
        let len2 = d.0 * d.0 + d.1 * d.1;
        let w2 = (w as i128) * (w as i128);
        for py in y0..=y1 {
            for px in x0..=x1 {
                let p = (px * SUB + SUB / 2, py * SUB + SUB / 2);
                let ap = ((p.0 - a.0) as i128, (p.1 - a.1) as i128);
                let dot = ap.0 * d.0 + ap.1 * d.1;
                let dist2 = if len2 == 0 || dot <= 0 {
                    ap.0 * ap.0 + ap.1 * ap.1
                } else if dot >= len2 {
                    let bp = ((p.0 - b.0) as i128, (p.1 - b.1) as i128);
                    bp.0 * bp.0 + bp.1 * bp.1
                } else {
                    // |ap|² minus the squared projection: the squared distance to the line.
                    (ap.0 * ap.0 + ap.1 * ap.1 - dot * dot / len2).max(0)
                };
                if dist2 >= w2 {
                    continue;
                }
                let dist = (dist2 as u128).isqrt() as i64;
                let v = (ic as i64 * (w - dist) / w) as u32;
                let cell = &mut self.data[py as usize * self.width + px as usize];
                if v > *cell {
                    *cell = v;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
