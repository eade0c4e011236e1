//! How a rendered flame looks, measured: whether it is a body of flame or separate dashes,
//! whether its tips move, whether it is white to yellow at its heart and red at its edges,
//! whether smoke is continuous. Each measure reads the frame's flame or smoke layer.

use crate::render::composite::Parts;

/// Ridge height (of 65535) from which a pixel counts as lit: a tenth of full intensity.
pub const LIT: u32 = 6554;

/// The pixels where `layer` is lit.
pub fn mask(layer: &[u32]) -> Vec<bool> {
    layer.iter().map(|&v| v >= LIT).collect()
}

/// The flame's outline taken row by row: in every row, the pixels between its leftmost and
/// rightmost lit pixel. Returns the fraction of those pixels that are lit (1 for a solid
/// body; separate dashes leave gaps) and the number of rows the flame spans.
pub fn filled_fraction(m: &[bool], w: usize) -> (f64, usize) {
    let (mut inside, mut lit, mut rows) = (0usize, 0usize, 0usize);
    for row in m.chunks(w) {
        let (Some(a), Some(b)) = (row.iter().position(|&v| v), row.iter().rposition(|&v| v)) else {
            continue;
        };
        rows += 1;
        inside += b - a + 1;
        lit += row[a..=b].iter().filter(|&&v| v).count();
    }
    (lit as f64 / inside.max(1) as f64, rows)
}

/// The highest lit row of every column (None where the column holds no flame), rows
/// counted from the top of the frame.
pub fn tops(m: &[bool], w: usize) -> Vec<Option<usize>> {
    (0..w)
        .map(|x| (0..m.len() / w).find(|&y| m[y * w + x]))
        .collect()
}

/// How far the flame's top moved between two frames: the mean absolute change of the top
/// over the columns lit in both, in pixels.
pub fn tip_change(a: &[Option<usize>], b: &[Option<usize>]) -> f64 {
    let d: Vec<f64> = a
        .iter()
        .zip(b)
        .filter_map(|(p, q)| Some((p.as_ref()?.abs_diff(*q.as_ref()?)) as f64))
        .collect();
    d.iter().sum::<f64>() / d.len().max(1) as f64
}

/// Where a frame's flame keeps its base width: (the rows from its lowest lit row up to
/// where its width first falls below 4/5 of its base width, that base width, the rows
/// from its lowest lit row to its highest). A row's width is its lit pixels, the mean over
/// the 5 rows around it (fewer at the ends); the base width is the widest such mean in the
/// lowest fifth. None for a frame with no flame.
fn kept_width(m: &[bool], w: usize) -> Option<(usize, f64, usize)> {
    if w == 0 {
        return None;
    }
    debug_assert_eq!(m.len() % w, 0, "a mask of whole rows");
    // Rows from the bottom of the frame up, from the lowest lit row to the highest.
    let mut counts: Vec<usize> = m
        .chunks(w)
        .rev()
        .map(|row| row.iter().filter(|&&v| v).count())
        .skip_while(|&c| c == 0)
        .collect();
    while counts.last() == Some(&0) {
        counts.pop();
    }
    let n = counts.len();
    let width = |at: usize| {
        let rows = &counts[at.saturating_sub(2)..(at + 3).min(n)];
        rows.iter().sum::<usize>() as f64 / rows.len() as f64
    };
    let base = (0..n.div_ceil(5)).map(width).reduce(f64::max)?;
    let from = (0..n).find(|&y| width(y) == base).unwrap_or(0);
    let kept = (from..n)
        .find(|&y| width(y) * 5.0 < base * 4.0)
        .unwrap_or(n);
    Some((kept, base, n))
}

/// How high the flame keeps its base width (the widest 5-row mean width in its lowest
/// fifth): the rows from its lowest lit row up to where its width first falls below 4/5
/// of that, in base widths. A column keeps it to its top: its height over its width,
/// above 1. The paper's tongues, whose thin edges cool and end first (eq. (8), rule (3)),
/// narrow from near their base: a triangle keeps it for a fifth of its height, a third of
/// its base width if it is half again as tall as wide. A squat block scores below 1 too:
/// [`straight_share`] tells it. No flame gives infinity (no taper seen).
pub fn straight_sides(m: &[bool], w: usize) -> f64 {
    kept_width(m, w).map_or(f64::INFINITY, |(kept, base, _)| kept as f64 / base)
}

/// The share of its height over which the flame keeps its base width (as in
/// [`straight_sides`]): 1 for a block or a column of any width, and for a flame that widens
/// upwards; a fifth for a triangle. A tall flame with a thin wisp above a column scores
/// low too: [`straight_sides`] tells it. No flame gives 1 (no taper seen).
pub fn straight_share(m: &[bool], w: usize) -> f64 {
    kept_width(m, w).map_or(1.0, |(kept, _, n)| kept as f64 / n as f64)
}

/// Colour classes of a pixel.
fn yellow_white(c: &[u8]) -> bool {
    c[0] >= 230 && c[1] >= 170
}

fn red(c: &[u8]) -> bool {
    c[0] >= 90 && (c[1] as u32) * 10 < (c[0] as u32) * 7
}

/// The fraction of the lit pixels of the flame's lowest fifth (its dense, hot heart above
/// the source) that are yellow to white, and the fraction of its edge pixels (lit, with an
/// unlit 4-neighbour) outside that heart that are red.
pub fn colours(rgb: &[u8], m: &[bool], w: usize) -> (f64, f64) {
    let h = m.len() / w;
    let rows: Vec<usize> = (0..h)
        .filter(|&y| m[y * w..(y + 1) * w].iter().any(|&v| v))
        .collect();
    let (Some(&top), Some(&bottom)) = (rows.first(), rows.last()) else {
        return (0.0, 0.0);
    };
    let heart_from = bottom - (bottom - top) / 5;
    let (mut heart, mut hot, mut edge, mut reds) = (0usize, 0usize, 0usize, 0usize);
    for y in top..=bottom {
        for x in 0..w {
            let i = y * w + x;
            if !m[i] {
                continue;
            }
            let c = &rgb[3 * i..3 * i + 3];
            if y >= heart_from {
                heart += 1;
                hot += yellow_white(c) as usize;
                continue;
            }
            let unlit = |xx: i64, yy: i64| {
                xx < 0
                    || yy < 0
                    || xx >= w as i64
                    || yy >= h as i64
                    || !m[yy as usize * w + xx as usize]
            };
            let (xi, yi) = (x as i64, y as i64);
            if unlit(xi - 1, yi) || unlit(xi + 1, yi) || unlit(xi, yi - 1) || unlit(xi, yi + 1) {
                edge += 1;
                reds += red(c) as usize;
            }
        }
    }
    (
        hot as f64 / heart.max(1) as f64,
        reds as f64 / edge.max(1) as f64,
    )
}

/// The share of the lit pixels of `m` in its largest 8-connected piece: 1 for one
/// continuous plume, small for scattered puffs.
pub fn largest_piece(m: &[bool], w: usize) -> f64 {
    let h = m.len() / w;
    let mut seen = vec![false; m.len()];
    let (mut best, mut total) = (0usize, 0usize);
    for start in 0..m.len() {
        if !m[start] || seen[start] {
            continue;
        }
        let mut stack = vec![start];
        seen[start] = true;
        let mut n = 0;
        while let Some(i) = stack.pop() {
            n += 1;
            let (x, y) = ((i % w) as i64, (i / w) as i64);
            for (dx, dy) in [
                (-1, -1),
                (0, -1),
                (1, -1),
                (-1, 0),
                (1, 0),
                (-1, 1),
                (0, 1),
                (1, 1),
            ] {
                let (xx, yy) = (x + dx, y + dy);
                if xx >= 0 && yy >= 0 && xx < w as i64 && yy < h as i64 {
                    let j = yy as usize * w + xx as usize;
                    if m[j] && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
        }
        best = best.max(n);
        total += n;
    }
    best as f64 / total.max(1) as f64
}

/// The measures of one frame's flame and smoke.
#[derive(Clone, Debug)]
pub struct Look {
    pub filled: f64,
    pub rows: usize,
    pub heart_yellow: f64,
    pub edge_red: f64,
    pub smoke_piece: f64,
    pub smoke_lit: usize,
    pub tops: Vec<Option<usize>>,
    pub straight_sides: f64,
    pub straight_share: f64,
}

/// The look of a frame from its parts; colours are judged on the flame's own light
/// (`flame_rgb`: the frame without smoke in front), since smoke greys what it covers.
pub fn look(p: &Parts, flame_rgb: &[u8], w: usize) -> Look {
    let fm = mask(&p.flame);
    let sm = mask(&p.smoke);
    let (filled, rows) = filled_fraction(&fm, w);
    let (heart_yellow, edge_red) = colours(flame_rgb, &fm, w);
    Look {
        filled,
        rows,
        heart_yellow,
        edge_red,
        smoke_piece: largest_piece(&sm, w),
        smoke_lit: sm.iter().filter(|&&v| v).count(),
        tops: tops(&fm, w),
        straight_sides: straight_sides(&fm, w),
        straight_share: straight_share(&fm, w),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_solid_block_is_filled_and_dashes_are_not() {
        let w = 10;
        let block: Vec<bool> = (0..100).map(|i| (2..8).contains(&(i % w))).collect();
        assert_eq!(filled_fraction(&block, w), (1.0, 10));
        let dashes: Vec<bool> = (0..100).map(|i| i % w == 2 || i % w == 7).collect();
        assert!(filled_fraction(&dashes, w).0 < 0.4);
    }

    #[test]
    fn a_block_keeps_its_width_and_a_triangle_does_not() {
        let w = 40usize;
        // Blocks, 5 empty rows above and below: 20 wide and 60 tall, 36 wide and 20 tall.
        let block = |bw: usize, bh: usize| -> Vec<bool> {
            (0..w * (bh + 10))
                .map(|i| (5..bh + 5).contains(&(i / w)) && (2..2 + bw).contains(&(i % w)))
                .collect()
        };
        for (bw, bh) in [(20, 60), (36, 20)] {
            let b = block(bw, bh);
            assert_eq!(straight_share(&b, w), 1.0);
            let s = straight_sides(&b, w);
            assert!((s - bh as f64 / bw as f64).abs() < 1e-12, "{bw}x{bh}: {s}");
        }
        // Triangles, base 40 at the bottom row, apex at the top, 10 empty rows above: 60
        // and 200 tall (a thin spire is still a taper).
        let tri = |th: usize| -> Vec<bool> {
            (0..w * (th + 10))
                .map(|i| {
                    let (x, y) = (i % w, i / w);
                    let half = (y.saturating_sub(10) * w) / (2 * th);
                    y >= 10 && x + half >= w / 2 && x < w / 2 + half
                })
                .collect()
        };
        for th in [60, 200] {
            let (share, sides) = (straight_share(&tri(th), w), straight_sides(&tri(th), w));
            assert!(
                (0.15..0.3).contains(&share),
                "{th} tall: {share} of its height"
            );
            let want = share * th as f64 / w as f64;
            assert!((sides - want).abs() < 0.1, "{th} tall: {sides} base widths");
        }
        assert!((0.25..0.4).contains(&straight_sides(&tri(60), w)));
        // Upside down (widest at the top) it keeps its width: no taper upwards.
        let flipped: Vec<bool> = tri(60).chunks(w).rev().flatten().copied().collect();
        assert_eq!(straight_share(&flipped, w), 1.0);
        // No flame: no taper seen.
        assert_eq!(straight_share(&vec![false; w * 60], w), 1.0);
        assert_eq!(straight_sides(&vec![false; w * 60], w), f64::INFINITY);
        assert_eq!(straight_share(&[], 0), 1.0);
    }

    #[test]
    fn pieces_and_tips() {
        let w = 10;
        let two: Vec<bool> = (0..100)
            .map(|i| i % w == 0 || (i % w == 9 && i < 30))
            .collect();
        assert!((largest_piece(&two, w) - 10.0 / 13.0).abs() < 1e-12);
        let a = vec![Some(3), None, Some(5)];
        let b = vec![Some(1), Some(2), Some(5)];
        assert_eq!(tip_change(&a, &b), 1.0);
    }
}
