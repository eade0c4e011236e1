//! The law of eq. (2), n(R) ∝ R^p on [a, b]: its distribution function, a maximum-likelihood
//! fit of p to observed birth radii, and a chi-square statistic. Output-side analysis in f64
//! (it reads the state, never feeds it).

/// P(R < r) for the law with exponent p on [a, b].
pub fn cdf(p: f64, a: f64, b: f64, r: f64) -> f64 {
    let r = r.clamp(a, b);
    let q = p + 1.0;
    if q.abs() < 1e-12 {
        (r / a).ln() / (b / a).ln()
    } else {
        (r.powf(q) - a.powf(q)) / (b.powf(q) - a.powf(q))
    }
}

/// Density of the law (integrates to 1 over [a, b]).
pub fn density(p: f64, a: f64, b: f64, r: f64) -> f64 {
    let q = p + 1.0;
    if q.abs() < 1e-12 {
        1.0 / (r * (b / a).ln())
    } else {
        q * r.powf(p) / (b.powf(q) - a.powf(q))
    }
}

/// E[ln R] under exponent p: increasing in p, so the likelihood equation has one root.
fn mean_log(p: f64, a: f64, b: f64) -> f64 {
    let q = p + 1.0;
    let (la, lb) = (a.ln(), b.ln());
    if q.abs() < 1e-9 {
        return 0.5 * (la + lb);
    }
    let (aq, bq) = (a.powf(q), b.powf(q));
    (bq * lb - aq * la) / (bq - aq) - 1.0 / q
}

/// The maximum-likelihood exponent for radii on [a, b], searched in [-10, 10].
pub fn fit_exponent(radii: &[f64], a: f64, b: f64) -> Option<f64> {
    if radii.len() < 2 || b <= a {
        return None;
    }
    let target = radii.iter().map(|r| r.ln()).sum::<f64>() / radii.len() as f64;
    let (mut lo, mut hi) = (-10.0, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mean_log(mid, a, b) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// How many radii fall in each bin [e_k, e_k+1) (the last bin closed; outside values go to
/// the nearest end bin).
pub fn bin_counts(radii: &[f64], edges: &[f64]) -> Vec<usize> {
    let bins = edges.len() - 1;
    let mut counts = vec![0usize; bins];
    for &r in radii {
        let k = edges.partition_point(|e| *e <= r).saturating_sub(1);
        counts[k.min(bins - 1)] += 1;
    }
    counts
}

/// Pearson's chi-square of the radii against the law over the bins `edges`; returns the
/// statistic and its degrees of freedom (bins - 1).
pub fn chi_square(radii: &[f64], p: f64, edges: &[f64]) -> (f64, usize) {
    let (a, b) = (edges[0], edges[edges.len() - 1]);
    let n = radii.len() as f64;
    let counts = bin_counts(radii, edges);
    let mut chi = 0.0;
    for (k, &c) in counts.iter().enumerate() {
        let e = n * (cdf(p, a, b, edges[k + 1]) - cdf(p, a, b, edges[k]));
        if e > 0.0 {
            chi += (c as f64 - e).powi(2) / e;
        }
    }
    (chi, counts.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_recovers_exponent_of_exact_quantiles() {
        for p in [-2.0, -1.0, -0.5, 1.0] {
            let (a, b) = (0.05, 0.5);
            let n = 20000;
            // Radii at the law's quantiles (a deterministic "perfect sample").
            let radii: Vec<f64> = (0..n)
                .map(|i| {
                    let u = (i as f64 + 0.5) / n as f64;
                    let (mut lo, mut hi) = (a, b);
                    for _ in 0..80 {
                        let m = 0.5 * (lo + hi);
                        if cdf(p, a, b, m) < u {
                            lo = m
                        } else {
                            hi = m
                        }
                    }
                    lo
                })
                .collect();
            let fit = fit_exponent(&radii, a, b).unwrap();
            assert!((fit - p).abs() < 0.01, "p={p} fit={fit}");
        }
    }
}
