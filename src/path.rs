//! Keyframed paths: values at given steps, linear in between, held before the first key and
//! after the last. Used for the laminar wind, moving sources, obstacles and fuel regions.

use crate::num::Real;

/// Where a step falls on a path of `n` keys whose steps `key(i)` increase.
enum Segment {
    Hold(usize),
    /// Between key i and i + 1, (step - s_i) / (s_{i+1} - s_i) = num / den.
    Lerp(usize, i64, i64),
}

fn segment(n: usize, key: impl Fn(usize) -> u64, step: u64) -> Option<Segment> {
    if n == 0 {
        return None;
    }
    if step <= key(0) {
        return Some(Segment::Hold(0));
    }
    for i in 0..n - 1 {
        let (s0, s1) = (key(i), key(i + 1));
        if step < s1 {
            return Some(Segment::Lerp(i, (step - s0) as i64, (s1 - s0) as i64));
        }
    }
    Some(Segment::Hold(n - 1))
}

/// a + (b - a) * num / den, with one rounding.
#[inline]
fn lerp<N: Real>(a: N, b: N, num: i64, den: i64) -> N {
    a.add(b.sub(a).mul_ratio(num, den))
}

/// The pair at `step`, or `None` if there are no keys.
pub fn at<N: Real>(keys: &[(u64, N, N)], step: u64) -> Option<(N, N)> {
    Some(match segment(keys.len(), |i| keys[i].0, step)? {
        Segment::Hold(i) => (keys[i].1, keys[i].2),
        Segment::Lerp(i, n, d) => (
            lerp(keys[i].1, keys[i + 1].1, n, d),
            lerp(keys[i].2, keys[i + 1].2, n, d),
        ),
    })
}

/// The triple at `step` (a pose: x, y, angle), or `None` if there are no keys.
pub fn at3<N: Real>(keys: &[(u64, N, N, N)], step: u64) -> Option<(N, N, N)> {
    Some(match segment(keys.len(), |i| keys[i].0, step)? {
        Segment::Hold(i) => (keys[i].1, keys[i].2, keys[i].3),
        Segment::Lerp(i, n, d) => (
            lerp(keys[i].1, keys[i + 1].1, n, d),
            lerp(keys[i].2, keys[i + 1].2, n, d),
            lerp(keys[i].3, keys[i + 1].3, n, d),
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::I16F16;

    #[test]
    fn interpolates_and_holds() {
        let k = |s, a: i64, b: i64| (s, I16F16::from_int(a), I16F16::from_int(b));
        let keys = vec![k(10, 0, 4), k(20, 10, 0)];
        assert_eq!(at(&keys, 0), Some((keys[0].1, keys[0].2)));
        assert_eq!(
            at(&keys, 15),
            Some((I16F16::from_int(5), I16F16::from_int(2)))
        );
        assert_eq!(at(&keys, 20), Some((keys[1].1, keys[1].2)));
        assert_eq!(at(&keys, 99), Some((keys[1].1, keys[1].2)));
        assert_eq!(at::<I16F16>(&[], 3), None);
        let k3 = vec![
            (0, I16F16::ZERO, I16F16::ZERO, I16F16::ZERO),
            (4, I16F16::ONE, I16F16::ONE, I16F16::from_int(8)),
        ];
        assert_eq!(at3(&k3, 1).map(|p| p.2), Some(I16F16::from_int(2)));
    }
}
