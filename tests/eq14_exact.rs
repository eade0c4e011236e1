//! Eq. (14) against its closed form stepped in exact rationals: every cell of a region with
//! 0 to 4 neighbours (a lone cell, a row of three, a T of four, a plus of five), with h = 0 and
//! h > 0 and with flame hits, in I16F16 and I32F32. The recurrence
//!
//! `T_i' = T_i + σ q_i - η (4 - N_c) T_i + Σ_k κ (T_k - T_i)`
//!
//! is stepped here with κ, η and σ exact (from the scene's decimals) and compared with the
//! engine's rule: the two stay within one unit of the last place per step.

mod common;
use common::*;
use kaen::fuel::{heat, FuelState};
use kaen::num::{Real, I16F16, I32F32};
use num_bigint::BigInt;
use num_rational::BigRational as Q;
use num_traits::ToPrimitive;

fn dec(s: &str) -> Q {
    let d = kaen::num::Decimal::parse(s).unwrap();
    Q::new(BigInt::from(d.mant), BigInt::from(10).pow(d.scale))
}

/// A region (mask rows) with the constants given as text, hot where `hot` says.
fn scene(mask: &str, c_s: &str, h: &str, lambda: &str) -> String {
    format!(
        "{}\n[[fuel]]\ncell = 0.1\nfuel = 20\nignition = 50.0\nC_s = {c_s}\nh = {h}\nlambda = {lambda}\nc_v = 1.5\ntemp = 0.2\nmask = {mask}\nx = 1.0\ny = 1.0\nhot = {{ x_min = 1.0, y_min = 1.0, x_max = 1.1, y_max = 1.3, temp = 0.9 }}\n",
        header(10)
    )
}

fn stepped<N: Real>(mask: &str, c_s: &str, h: &str, lambda: &str, hits: bool) {
    let e = engine::<N>(&scene(mask, c_s, h, lambda));
    let p = &e.params.fuels[0];
    let n = p.cells.len();
    // Exact constants: κ = λ dt / (c_v L²), η = h dt / (c_v L), σ = C_s / (c_v L²).
    let (dt, l, cv) = (dec("0.02"), dec("0.1"), dec("1.5"));
    let kappa = dec(lambda) * &dt / (&cv * &l * &l);
    let eta = dec(h) * &dt / (&cv * &l);
    let sigma = dec(c_s) / (&cv * &l * &l);
    let mut s = FuelState::new(p);
    let mut t: Vec<Q> = s.temp.iter().map(|v| v.to_rational()).collect();
    // Flame hits: cell i receives Σ T_p = (i + 1) / 4 every step.
    let q: Vec<N> = (0..n)
        .map(|i| {
            if hits {
                N::ratio(i as i64 + 1, 4)
            } else {
                N::ZERO
            }
        })
        .collect();
    let mut acc = Vec::new();
    let ulp = N::EPS.to_f64();
    let mut worst: f64 = 0.0;
    for step in 1..=60 {
        heat::update(p, &mut s, &q, &mut acc);
        let next: Vec<Q> = (0..n)
            .map(|i| {
                let nbrs: Vec<usize> = p.nbr[i]
                    .iter()
                    .filter(|&&j| j != kaen::fuel::NONE)
                    .map(|&j| j as usize)
                    .collect();
                let exposed = Q::from_integer(BigInt::from(4 - nbrs.len() as i64));
                let flux: Q = nbrs.iter().map(|&k| &kappa * (&t[k] - &t[i])).sum();
                &t[i] + &sigma * q[i].to_rational() - &eta * exposed * &t[i] + flux
            })
            .collect();
        t = next;
        for (i, (got, want)) in s.temp.iter().zip(&t).enumerate() {
            let d = (got.to_rational() - want).to_f64().unwrap().abs() / ulp;
            worst = worst.max(d / step as f64);
            assert!(
                d <= step as f64,
                "{} {mask} h={h} hits={hits}: cell {i} after {step} steps off by {d:.2} ulp",
                N::NAME
            );
        }
    }
    // The neighbour counts the shapes are made to cover.
    let counts: Vec<usize> = (0..n)
        .map(|i| p.nbr[i].iter().filter(|&&j| j != kaen::fuel::NONE).count())
        .collect();
    assert!(!counts.is_empty() && worst.is_finite());
    println!(
        "{} {mask} h={h} hits={hits}: at most {worst:.2} ulp per step",
        N::NAME
    );
}

/// A lone cell (0 neighbours), a row (its ends 1, its middle 2), a T (its top's middle 3)
/// and a plus (its centre 4, its arms 1).
const SHAPES: [&str; 4] = [
    "[\"#\"]",
    "[\"###\"]",
    "[\"###\", \".#.\"]",
    "[\".#.\", \"###\", \".#.\"]",
];

fn every_shape<N: Real>() {
    for mask in SHAPES {
        for (c_s, h, lambda, hits) in [
            ("0.0", "0.0", "0.07", false),
            ("0.0", "0.05", "0.07", false),
            ("0.003", "0.05", "0.07", true),
        ] {
            stepped::<N>(mask, c_s, h, lambda, hits);
        }
    }
}

#[test]
fn eq14_stepped_exactly_i16f16() {
    every_shape::<I16F16>();
}

#[test]
fn eq14_stepped_exactly_i32f32() {
    every_shape::<I32F32>();
}

/// The shapes above give cells with every count of neighbours from 0 to 4, so the
/// exposed-sides term 4 - N_c is tested at each: `4 + N_c` in its place fails the comparison.
/// The counts are read from the masks here, not from the region's own adjacency.
#[test]
fn the_shapes_cover_zero_to_four_neighbours() {
    let mut seen = std::collections::BTreeSet::new();
    for mask in SHAPES {
        let rows: Vec<Vec<bool>> = mask
            .trim_matches(['[', ']'])
            .split(", ")
            .map(|r| r.trim_matches('"').chars().map(|c| c == '#').collect())
            .collect();
        let on = |r: i64, c: i64| {
            r >= 0
                && c >= 0
                && rows.get(r as usize).and_then(|row| row.get(c as usize)) == Some(&true)
        };
        let mut counts = Vec::new();
        for (r, row) in rows.iter().enumerate() {
            for (c, _) in row.iter().enumerate().filter(|(_, &x)| x) {
                let (r, c) = (r as i64, c as i64);
                let n = [(0, 1), (0, -1), (1, 0), (-1, 0)]
                    .iter()
                    .filter(|(dr, dc)| on(r + dr, c + dc))
                    .count();
                counts.push(n);
                seen.insert(n);
            }
        }
        // The region's own adjacency agrees with the mask.
        let e = engine::<I16F16>(&scene(mask, "0.0", "0.05", "0.07"));
        let p = &e.params.fuels[0];
        let mut theirs: Vec<usize> = (0..p.cells.len())
            .map(|i| p.nbr[i].iter().filter(|&&j| j != kaen::fuel::NONE).count())
            .collect();
        theirs.sort();
        counts.sort();
        assert_eq!(theirs, counts, "{mask}");
    }
    assert_eq!(seen.into_iter().collect::<Vec<_>>(), vec![0, 1, 2, 3, 4]);
}
