//! Keyframed paths: a value pair at given steps, linear in between, held before the first
//! key and after the last. Used for the laminar wind and for moving sources.

use crate::num::Real;

/// The pair at `step`, or `None` if there are no keys.
pub fn at<N: Real>(keys: &[(u64, N, N)], step: u64) -> Option<(N, N)> {
    let first = keys.first()?;
    if step <= first.0 {
        return Some((first.1, first.2));
    }
    for w in keys.windows(2) {
        let (s0, a0, b0) = w[0];
        let (s1, a1, b1) = w[1];
        if step < s1 {
            // One rounding per coordinate: a0 + (a1 - a0) * (step - s0) / (s1 - s0).
            let num = (step - s0) as i64;
            let den = (s1 - s0) as i64;
            return Some((
                a0.add(a1.sub(a0).mul_ratio(num, den)),
                b0.add(b1.sub(b0).mul_ratio(num, den)),
            ));
        }
    }
    let last = keys.last()?;
    Some((last.1, last.2))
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
    }
}
