//! The vector kernels change no bit: every experiment, in each 32-bit format, hashes the
//! same on every kernel path this CPU runs (AVX-512, AVX2, NEON) as on the scalar code (the
//! golden hashes are checked with whichever path the machine takes; this file checks the
//! others), and the neighbour sums equal the brute-force ones, saturations included, on
//! states made to saturate. The kernels are an engine's (or a call's) configuration, so the
//! paths run side by side with no global switch. Each test names the paths it skipped.

mod common;
use common::*;
use kaen::num::vector::{Kernels, Path};
use kaen::num::{sat, Numeric, Real, I16F16};
use kaen::particle::interaction::{
    grid_sums, neighbour_sums, AllPairs, Layout, Sorted, Sums, Wanted,
};
use kaen::step::final_hash;

/// The vector paths this CPU runs, printing those it does not.
fn vector_paths() -> Vec<Kernels> {
    for p in Path::ALL.into_iter().filter(|p| !p.available()) {
        kaen::skip::skipped(format_args!(
            "kernels {} (this CPU does not run them)",
            p.name()
        ));
    }
    Kernels::available()
        .into_iter()
        .filter(|k| k.vector())
        .collect()
}

#[test]
fn vector_kernels_change_no_bit() {
    let paths = vector_paths();
    if paths.is_empty() {
        kaen::skip::skipped("no vector kernels on this machine, only the scalar path exists");
        return;
    }
    let names = experiment_names();
    assert!(names.len() >= 10, "{names:?}");
    for name in &names {
        for numeric in [Numeric::I16F16, Numeric::I24F8] {
            let mut sc = experiment_scene(name);
            sc.numeric = numeric;
            sc.steps = if name == "campfire_100k" { 15 } else { 90 };
            let off = final_hash(&sc, Kernels::scalar());
            for &k in &paths {
                let on = final_hash(&sc, k);
                let what = format!("{name} in {} on {}", numeric.name(), k.name());
                match (&on, &off) {
                    (Ok(a), Ok(b)) => assert_eq!(a, b, "{what}"),
                    // I24F8 refuses the scenes' dt (8 fractional bits): nothing to compare.
                    (Err(_), Err(_)) if numeric == Numeric::I24F8 => {}
                    (a, b) => panic!("{what}: {a:?} {b:?}"),
                }
            }
        }
    }
}

/// The neighbour sums by the grid, with the kernels on and off, against all pairs: on a
/// burning campfire (where AVX-512 and AVX2 run the tiles), then with particles moved off the grid
/// (clamped into the bottom row, where far pairs saturate s and the cut of the runs is off),
/// with temperatures that saturate the heat sums (off the grid, and on it: tiles whose sums
/// saturate), and with some at i32::MIN's raw bits (which turn the kernel's term checks back
/// on; off the grid, and on it, where the cut applies but the tiles do not), with
/// negative temperatures, with coarse kernel tables (cells of several values of s, the
/// tiles again), and with particles 20000 units off the grid (beyond the kernels'
/// coordinate bound: the scalar rules alone, whose s saturates). Sums and saturation counts
/// must agree.
#[test]
fn neighbour_sums_equal_brute_force_with_saturations() {
    let mut e = engine::<I16F16>(&experiment("campfire"));
    for _ in 0..60 {
        e.step();
    }
    let want = Wanted {
        heat: true,
        force: true,
    };
    let mut saturating_cases = 0;
    for case in 0..9 {
        let mut params = e.params.clone();
        if case == 7 {
            params.set_kernel_table_bits(Some(10));
            assert!(params
                .p
                .k
                .tables
                .columns()
                .is_some_and(|(bits, ..)| bits == 10));
        }
        let p = &params;
        let mut ps = e.world.particles.clone();
        let n = ps.len();
        assert!(n > 500);
        if (1..=3).contains(&case) {
            // Off the grid below, and on its bottom row: the same cells, 25 units apart.
            for i in (0..n).step_by(37) {
                ps.y[i] = I16F16::from_int(-25).add(I16F16::ratio(i as i64, 1000));
            }
            for i in (5..n).step_by(41) {
                ps.y[i] = I16F16::ratio(1, 100);
            }
        }
        if case == 2 || case == 4 {
            for i in (0..n).step_by(3) {
                ps.temp[i] = I16F16::MAX.mul_ratio(1, 2);
            }
        }
        if case == 6 {
            // Negative temperatures (no term saturates): the tiles' signed rounding.
            for i in (0..n).step_by(4) {
                ps.temp[i] = ps.temp[i].neg().sub(I16F16::ratio(1, 3));
            }
        }
        if case == 8 {
            // As in cases 1-3, but 20000 units below the grid.
            for i in (0..n).step_by(37) {
                ps.y[i] = I16F16::from_int(-20_000).add(I16F16::ratio(i as i64, 1000));
            }
            for i in (5..n).step_by(41) {
                ps.y[i] = I16F16::ratio(1, 100);
            }
        }
        if case == 3 || case == 5 {
            for i in (0..n).step_by(5) {
                ps.temp[i] = I16F16::MIN;
            }
        }
        // Sums: all pairs. Saturations: the scalar grid's (all pairs saturate on others).
        let mut reference = Sums::new();
        neighbour_sums(&ps, &AllPairs(n), &p.p, want, &mut reference);
        let mut grid = kaen::grid::Grid::new();
        grid.configure(
            Real::max(p.p.c.d, p.p.c.d1),
            p.domain.width,
            p.domain.height,
        );
        grid.build(&ps.x, &ps.y);
        let mut counts = Vec::new();
        for kernels in Kernels::available() {
            let mut sorted = Sorted::new();
            let mut got = Sums::new();
            let ((), n) =
                sat::measure(|| grid_sums(&ps, &grid, &p.p, want, kernels, &mut sorted, &mut got));
            let on = kernels.name();
            // The tiles where they apply, the half blocks elsewhere (the same sums).
            let tiled = matches!(kernels.path(), Path::Avx512 | Path::Avx2);
            let tiles = [0, 4, 6, 7].contains(&case) && tiled;
            let layout = if tiles {
                Layout::Tiles
            } else {
                Layout::HalfBlocks
            };
            assert_eq!(sorted.layout(), layout, "case {case}, kernels {on}");
            assert_eq!(got.heat, reference.heat, "case {case}, kernels {on}");
            assert_eq!(got.fx, reference.fx, "case {case}, kernels {on}");
            assert_eq!(got.fy, reference.fy, "case {case}, kernels {on}");
            counts.push(n);
        }
        assert!(
            counts.iter().all(|&c| c == counts[0]),
            "case {case}: {counts:?}"
        );
        // The same count whichever threads run the chunks, the calling one included.
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for kernels in Kernels::available() {
                let ((), n) = pool.install(|| {
                    let (mut sorted, mut got) = (Sorted::new(), Sums::new());
                    sat::measure(|| {
                        grid_sums(&ps, &grid, &p.p, want, kernels, &mut sorted, &mut got)
                    })
                });
                let on = kernels.name();
                assert_eq!(n, counts[0], "case {case}, {threads} threads, {on}");
            }
        }
        let want_sats = counts[0];
        if want_sats > 0 {
            saturating_cases += 1;
        }
    }
    assert!(
        saturating_cases >= 3,
        "the off-grid and hot cases must saturate"
    );
}
