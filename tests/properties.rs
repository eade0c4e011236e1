//! Property tests over random *valid* scenes (issue 14 item 8): a small grammar of scenes
//! (domain, dt, substeps, `[particles]`, one or two sources, obstacles static or on paths, a
//! fuel box at rest or on a path, wind, random and scripted vortices, approximations) is
//! written as TOML text, loaded by the library as `kaen run` loads it, and stepped a few tens
//! of steps. After every step:
//!
//! - nothing panicked;
//! - no particle and no vortex centre is strictly inside an obstacle (where it is at the end
//!   of the step) or a solid fuel cell (ARCHITECTURE.md, "Obstacles and solid cells");
//! - fuel is never below zero and never grows, and what the cells lost is exactly what they
//!   emitted (the step's particle births less the sources' rates);
//! - every particle temperature is within the bound the rules prove (below), and at or above
//!   zero when β >= 0; every fuel temperature within its own bound (below);
//! - the stats.csv row the runner writes (`StatsRow::of`) holds the state's counts (flame,
//!   smoke, vortices, fuel left), the counts balance against the row before (births less
//!   deaths), the particle deaths are the sum of their causes, and the id counters moved by
//!   the births.
//!
//! **The temperature bound.** Eq. (8) is `T' = round(α T) + round(β H)` with
//! `H = Σ_j round(g_j T_j)` summed exactly over the other particles, g_j in [0, 1]
//! (docs/method.md §3.3). So if every |T| <= B before a (sub)step with n particles in it,
//! after it every |T| <= α B + |β| (n-1) (B + u/2) + u, u the format's unit in the last
//! place (each rounding to nearest is within u/2; a saturation only clamps towards zero's
//! side of the bound). New particles start at their source's or region's T0. The bound is
//! carried step by step with the step's own n (the particles alive before the step plus its
//! births: deaths come after motion) and the run's effective α and β (per substep). It is
//! tight when α + β (n-1) <= 1 (then B grows by at most u a substep) and only loose, never
//! wrong, when a dense pile runs away. With β >= 0 every term is non-negative, so T >= 0.
//!
//! **Fuel temperatures** (eq. (14), `src/fuel/heat.rs`): the new temperature is a convex
//! combination of the cell's, its neighbours' and the air's (0) while 1 - (exposed η +
//! N_c κ) >= 0 (the loader's stability condition, checked here on the rounded constants),
//! plus σ Σ T_p of the hits, with at most six roundings of u/2. So the maximum rises by at
//! most σ (n B) + 3u a step (each particle hits at most one cell a step), and the minimum
//! falls by at most 3u (and σ (n B) more when β < 0, where a hit can be colder than 0).
//!
//! A scene the loader refuses is a bug of the generator, and fails the test. The runs are
//! deterministic: the cases come from a fixed seed unless `PROPTEST_RNG_SEED` is set, and
//! `PROPTEST_CASES` sets their number (default below).

use kaen::num::Real;
use kaen::obstacle::{self, Shape};
use kaen::run::stats::StatsRow;
use kaen::scene::params::Params;
use kaen::scene::{self, Kind, Scene};
use kaen::step::Engine;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use std::fmt::Write;

/// Cases per run unless `PROPTEST_CASES` says otherwise.
const CASES: u32 = 256;
/// The fixed seed of the cases unless `PROPTEST_RNG_SEED` says otherwise.
const SEED: u64 = 20_261_217;

fn config() -> Config {
    let base = Config::default(); // reads the PROPTEST_* variables
    Config {
        cases: if std::env::var_os("PROPTEST_CASES").is_some() {
            base.cases
        } else {
            CASES
        },
        rng_seed: if std::env::var_os("PROPTEST_RNG_SEED").is_some() {
            base.rng_seed
        } else {
            RngSeed::Fixed(SEED)
        },
        // The failing scene is printed in full; nothing is written into tests/.
        failure_persistence: None,
        max_shrink_time: 120_000,
        ..base
    }
}

// ---------------------------------------------------------------------------------------
// The grammar. Lengths and times are integers in thousandths (exact decimals in the text);
// positions are percentages of the domain's width and height.

#[derive(Clone, Debug)]
struct Spec {
    numeric: &'static str,
    seed: u32,
    steps: u32,
    /// dt in thousandths of a second.
    dt: i64,
    substeps: u32,
    /// width and height in halves of a unit.
    w2: i64,
    h2: i64,
    wind: Option<WindSpec>,
    random: Option<RandomSpec>,
    scripted: Option<ScriptedSpec>,
    self_buoyancy: Option<bool>,
    particles: Option<ParticlesSpec>,
    sources: Vec<SourceSpec>,
    obstacles: Vec<ObstacleSpec>,
    fuel: Option<FuelSpec>,
    approx: Option<(Option<i64>, Option<i64>, Option<i64>)>,
}

#[derive(Clone, Debug)]
enum WindSpec {
    Constant(i64, i64),
    /// (steps after the previous key, vx, vy)
    Keys(Vec<(i64, i64, i64)>),
}

#[derive(Clone, Debug)]
struct RandomSpec {
    rate: i64,
    radius_min: i64,
    radius_extra: i64,
    size_exponent: Option<i64>,
    v_max_min: i64,
    v_max_extra: i64,
    growth_steps: i64,
    decay_speed: i64,
    death_speed: i64,
    region: Option<(i64, i64, i64, i64)>,
}

#[derive(Clone, Debug)]
struct ScriptedSpec {
    x: i64,
    y: i64,
    radius: i64,
    sign: i64,
    /// Some(v_r): fixed; None: a life cycle.
    v_r: Option<i64>,
    v_max: i64,
    growth_steps: i64,
    decay_speed: i64,
    death_speed: i64,
    start_steps: Option<i64>,
}

#[derive(Clone, Debug)]
struct ParticlesSpec {
    alpha: i64,
    /// β in units of 2^-14 (exact in every format).
    beta: i64,
    d: i64,
    h: i64,
    s: i64,
    smoke_s: Option<i64>,
    d1: Option<i64>,
    flame_death_temp: Option<i64>,
    flame_lifetime_steps: Option<i64>,
    smoke_temp: Option<i64>,
}

#[derive(Clone, Debug)]
struct SourceSpec {
    smoke: bool,
    /// Point (x, y, jitter) or box (x0, x1, y0, y1) in percent (a box's ends sorted later).
    point: bool,
    a: i64,
    b: i64,
    c: i64,
    d: i64,
    jitter: i64,
    rate: i64,
    t0: i64,
    /// Keyframes after the first (which is where the source starts): (steps later, x%, y%).
    path: Vec<(i64, i64, i64)>,
}

#[derive(Clone, Debug)]
struct ObstacleSpec {
    circle: bool,
    a: i64,
    b: i64,
    c: i64,
    d: i64,
    radius: i64,
    path: Vec<(i64, i64, i64)>,
}

#[derive(Clone, Debug)]
struct FuelSpec {
    /// cell side in thousandths
    cell: i64,
    nx: i64,
    ny: i64,
    x: i64,
    y: i64,
    fuel: i64,
    temp: Option<i64>,
    ignition: i64,
    /// C_s, h, lambda in ten-thousandths
    c_s: i64,
    h: i64,
    lambda: i64,
    c_v: i64,
    emit: Option<i64>,
    t0: Option<i64>,
    solid_when_extinguished: Option<bool>,
    /// Cells lit at the start: the first `hot` columns (0: none), at `hot_temp`.
    hot: i64,
    hot_temp: i64,
    /// (steps later, dx, dy in thousandths, angle in degrees)
    path: Option<(i64, i64, i64, i64)>,
}

fn numeric() -> impl Strategy<Value = &'static str> {
    prop_oneof![
        6 => Just("I16F16"),
        2 => Just("I32F32"),
        1 => Just("I48F16"),
        1 => Just("f64"),
    ]
}

fn wind() -> impl Strategy<Value = WindSpec> {
    prop_oneof![
        (-1000i64..=1000, -1000i64..=1000).prop_map(|(x, y)| WindSpec::Constant(x, y)),
        prop::collection::vec((1i64..=15, -1500i64..=1500, -1000i64..=1000), 1..=3)
            .prop_map(WindSpec::Keys),
    ]
}

fn random_vortices() -> impl Strategy<Value = RandomSpec> {
    (
        (
            0i64..=60,
            50i64..=200,
            0i64..=400,
            prop::option::of(-3000i64..=1000),
        ),
        (
            100i64..=800,
            0i64..=800,
            1i64..=20,
            50i64..=500,
            20i64..=200,
        ),
        prop::option::of((0i64..50, 1i64..=50, 0i64..50, 1i64..=50)),
    )
        .prop_map(
            |((rate, rmin, rx, se), (vmin, vx, g, dec, death), region)| RandomSpec {
                rate,
                radius_min: rmin,
                radius_extra: rx,
                size_exponent: se,
                v_max_min: vmin,
                v_max_extra: vx,
                growth_steps: g,
                decay_speed: dec,
                death_speed: death,
                region,
            },
        )
}

fn scripted() -> impl Strategy<Value = ScriptedSpec> {
    (
        (0i64..=100, 0i64..=100, 100i64..=500, prop::bool::ANY),
        prop::option::of(0i64..=800),
        (100i64..=900, 1i64..=20, 50i64..=500, 20i64..=200),
        prop::option::of(0i64..=20),
    )
        .prop_map(
            |((x, y, radius, neg), v_r, (v_max, g, dec, death), start)| ScriptedSpec {
                x,
                y,
                radius,
                sign: if neg { -1 } else { 1 },
                v_r,
                v_max,
                growth_steps: g,
                decay_speed: dec,
                death_speed: death,
                start_steps: start,
            },
        )
}

fn particles() -> impl Strategy<Value = ParticlesSpec> {
    (
        (
            prop_oneof![4 => 850i64..=1000, 1 => 1000i64..=1020],
            prop_oneof![3 => Just(0i64), 3 => 1i64..=16, 1 => -8i64..=-1],
            50i64..=300,
            0i64..=60_000,
        ),
        (
            prop_oneof![2 => Just(0i64), 1 => -2000i64..=2000],
            prop::option::of(-2000i64..=500),
            prop::option::of(50i64..=200),
        ),
        (
            prop::option::of(0i64..=500),
            prop::option::of(1i64..=40),
            prop::option::of(0i64..=800),
        ),
    )
        .prop_map(
            |((alpha, beta, d, h), (s, smoke_s, d1), (fdt, life, st))| ParticlesSpec {
                alpha,
                beta,
                d,
                h,
                s,
                smoke_s,
                d1,
                flame_death_temp: fdt,
                flame_lifetime_steps: life,
                smoke_temp: st,
            },
        )
}

fn path() -> impl Strategy<Value = Vec<(i64, i64, i64)>> {
    prop_oneof![
        2 => Just(Vec::new()),
        1 => prop::collection::vec((1i64..=30, -10i64..=110, -10i64..=110), 1..=2),
    ]
}

fn source() -> impl Strategy<Value = SourceSpec> {
    (
        (prop::bool::weighted(0.2), prop::bool::weighted(0.6)),
        (0i64..=100, 0i64..=100, 0i64..=100, 0i64..=100, 0i64..=200),
        (1i64..=6, prop_oneof![1 => Just(0i64), 6 => 200i64..=2000]),
        path(),
    )
        .prop_map(
            |((smoke, point), (a, b, c, d, jitter), (rate, t0), path)| SourceSpec {
                smoke,
                point,
                a,
                b,
                c,
                d,
                jitter,
                rate,
                t0,
                path,
            },
        )
}

fn obstacle() -> impl Strategy<Value = ObstacleSpec> {
    (
        prop::bool::ANY,
        (0i64..=100, 0i64..=100, 0i64..=100, 0i64..=100, 100i64..=800),
        path(),
    )
        .prop_map(|(circle, (a, b, c, d, radius), path)| ObstacleSpec {
            circle,
            a,
            b,
            c,
            d,
            radius,
            path,
        })
}

fn fuel() -> impl Strategy<Value = FuelSpec> {
    (
        (
            prop::sample::select(vec![50i64, 100, 125, 250]),
            1i64..=8,
            1i64..=3,
            0i64..=80,
            0i64..=60,
            0i64..=30,
        ),
        (
            prop::option::of(0i64..=1000),
            100i64..=1000,
            0i64..=20,
            0i64..=100,
            0i64..=100,
            1000i64..=3000,
        ),
        (
            prop::option::of(0i64..=3),
            prop::option::of(500i64..=1500),
            prop::option::of(prop::bool::ANY),
            0i64..=3,
            0i64..=1500,
        ),
        prop::option::of((1i64..=30, -1000i64..=1000, -500i64..=500, -90i64..=90)),
    )
        .prop_map(
            |(
                (cell, nx, ny, x, y, fuel),
                (temp, ignition, c_s, h, lambda, c_v),
                (emit, t0, solid, hot, hot_temp),
                path,
            )| FuelSpec {
                cell,
                nx,
                ny,
                x,
                y,
                fuel,
                temp,
                ignition,
                c_s,
                h,
                lambda,
                c_v,
                emit,
                t0,
                solid_when_extinguished: solid,
                hot,
                hot_temp,
                path,
            },
        )
}

fn spec() -> impl Strategy<Value = Spec> {
    (
        (
            numeric(),
            0u32..1000,
            20u32..=40,
            prop::sample::select(vec![10i64, 20, 25, 40, 50]),
            prop_oneof![3 => Just(1u32), 1 => 2u32..=3],
            4i64..=16,
            4i64..=16,
        ),
        (
            prop::option::weighted(0.3, wind()),
            prop::option::weighted(0.5, random_vortices()),
            prop::option::weighted(0.3, scripted()),
            prop::option::weighted(0.2, prop::bool::ANY),
            prop::option::weighted(0.9, particles()),
        ),
        (
            prop::collection::vec(source(), 1..=2),
            prop::collection::vec(obstacle(), 0..=2),
            prop::option::weighted(0.45, fuel()),
            prop::option::weighted(
                0.2,
                (
                    prop::option::of(1i64..=20),
                    prop::option::of(4i64..=16),
                    prop::option::of(5i64..=30),
                ),
            ),
        ),
    )
        .prop_map(
            |(
                (numeric, seed, steps, dt, substeps, w2, h2),
                (wind, random, scripted, self_buoyancy, particles),
                (sources, obstacles, fuel, approx),
            )| Spec {
                numeric,
                seed,
                steps,
                dt,
                substeps,
                w2,
                h2,
                wind,
                random,
                scripted,
                self_buoyancy,
                particles,
                sources,
                obstacles,
                fuel,
                approx,
            },
        )
}

// ---------------------------------------------------------------------------------------
// Writing a spec as scene text.

/// Thousandths as an exact decimal.
fn d3(v: i64) -> String {
    let sign = if v < 0 { "-" } else { "" };
    format!("{sign}{}.{:03}", v.abs() / 1000, v.abs() % 1000)
}

/// Ten-thousandths as an exact decimal.
fn d4(v: i64) -> String {
    let sign = if v < 0 { "-" } else { "" };
    format!("{sign}{}.{:04}", v.abs() / 10000, v.abs() % 10000)
}

/// k · 2^-14 as an exact decimal (2^-14 = 0.00006103515625).
fn beta_text(k: i64) -> String {
    let v = k.abs() as i128 * 6_103_515_625; // in units of 10^-14
    let sign = if k < 0 { "-" } else { "" };
    format!(
        "{sign}{}.{:014}",
        v / 100_000_000_000_000,
        v % 100_000_000_000_000
    )
}

/// The axis-aligned box (x0, y0, x1, y1) of an obstacle where it starts, in thousandths.
type Bbox = (i64, i64, i64, i64);

fn overlaps(a: Bbox, b: Bbox, margin: i64) -> bool {
    a.0 < b.2 + margin && b.0 < a.2 + margin && a.1 < b.3 + margin && b.1 < a.3 + margin
}

impl Spec {
    fn w(&self) -> i64 {
        self.w2 * 500
    }
    fn h(&self) -> i64 {
        self.h2 * 500
    }
    fn px(&self, pct: i64) -> i64 {
        self.w() * pct / 100
    }
    fn py(&self, pct: i64) -> i64 {
        self.h() * pct / 100
    }
    fn time(&self, steps: i64) -> String {
        d3(steps * self.dt)
    }

    /// A percentage range [lo, hi] with hi > lo.
    fn span(a: i64, b: i64) -> (i64, i64) {
        let (lo, hi) = (a.min(b), a.max(b));
        if hi - lo < 2 {
            (lo.min(98), lo.min(98) + 2)
        } else {
            (lo, hi)
        }
    }

    fn fuel_bbox(&self, f: &FuelSpec) -> Bbox {
        let (x0, y0) = (self.px(f.x), self.py(f.y));
        (x0, y0, x0 + f.nx * f.cell, y0 + f.ny * f.cell)
    }

    fn obstacle_bbox(&self, o: &ObstacleSpec) -> Bbox {
        if o.circle {
            let (x, y) = (self.px(o.a), self.py(o.b));
            (x - o.radius, y - o.radius, x + o.radius, y + o.radius)
        } else {
            let (x0, x1) = Self::span(o.a, o.b);
            let (y0, y1) = Self::span(o.c, o.d);
            (self.px(x0), self.py(y0), self.px(x1), self.py(y1))
        }
    }

    /// The obstacles the scene keeps: none may overlap the fuel region where both start
    /// (the loader refuses that), so those that would are left out.
    fn kept_obstacles(&self) -> Vec<&ObstacleSpec> {
        self.obstacles
            .iter()
            .filter(|o| match &self.fuel {
                Some(f) => !overlaps(self.obstacle_bbox(o), self.fuel_bbox(f), 10),
                None => true,
            })
            .collect()
    }

    fn moving_obstacles(&self) -> bool {
        self.kept_obstacles().iter().any(|o| !o.path.is_empty())
    }

    fn toml(&self) -> String {
        let mut s = String::new();
        let substeps = if self.fuel.is_some() || self.moving_obstacles() {
            1
        } else {
            self.substeps
        };
        writeln!(s, "name = \"prop\"\nseed = {}", self.seed).unwrap();
        writeln!(s, "numeric = \"{}\"", self.numeric).unwrap();
        writeln!(s, "steps = {}\ndt = {}", self.steps, d3(self.dt)).unwrap();
        if substeps > 1 {
            writeln!(s, "substeps = {substeps}").unwrap();
        }
        writeln!(
            s,
            "\n[domain]\nwidth = {}\nheight = {}",
            d3(self.w()),
            d3(self.h())
        )
        .unwrap();
        match &self.wind {
            None => {}
            Some(WindSpec::Constant(vx, vy)) => {
                writeln!(s, "\n[wind]\nvx = {}\nvy = {}", d3(*vx), d3(*vy)).unwrap();
            }
            Some(WindSpec::Keys(keys)) => {
                writeln!(s, "\n[wind]\nkeys = [").unwrap();
                let mut t = 0;
                for (i, (later, vx, vy)) in keys.iter().enumerate() {
                    if i > 0 {
                        t += later;
                    }
                    writeln!(
                        s,
                        "  {{ time = {}, vx = {}, vy = {} }},",
                        self.time(t),
                        d3(*vx),
                        d3(*vy)
                    )
                    .unwrap();
                }
                writeln!(s, "]").unwrap();
            }
        }
        if self.random.is_some() || self.scripted.is_some() || self.self_buoyancy.is_some() {
            writeln!(s, "\n[vortices]").unwrap();
            if let Some(b) = self.self_buoyancy {
                writeln!(s, "self_buoyancy = {b}").unwrap();
            }
        }
        if let Some(r) = &self.random {
            writeln!(s, "\n[vortices.random]").unwrap();
            writeln!(s, "rate = {}", d3(r.rate * 1000)).unwrap();
            writeln!(s, "radius_min = {}", d3(r.radius_min)).unwrap();
            writeln!(s, "radius_max = {}", d3(r.radius_min + r.radius_extra)).unwrap();
            if let Some(e) = r.size_exponent {
                writeln!(s, "size_exponent = {}", d3(e)).unwrap();
            }
            writeln!(s, "v_max_min = {}", d3(r.v_max_min)).unwrap();
            writeln!(s, "v_max_max = {}", d3(r.v_max_min + r.v_max_extra)).unwrap();
            writeln!(s, "growth_time = {}", self.time(r.growth_steps)).unwrap();
            writeln!(s, "decay_speed = {}", d3(r.decay_speed)).unwrap();
            writeln!(s, "death_speed = {}", d3(r.death_speed)).unwrap();
            if let Some((x, xw, y, yh)) = r.region {
                writeln!(
                    s,
                    "region = {{ x_min = {}, y_min = {}, x_max = {}, y_max = {} }}",
                    d3(self.px(x)),
                    d3(self.py(y)),
                    d3(self.px(x + xw)),
                    d3(self.py(y + yh))
                )
                .unwrap();
            }
        }
        if let Some(v) = &self.scripted {
            writeln!(s, "\n[[vortices.scripted]]").unwrap();
            writeln!(s, "x = {}\ny = {}", d3(self.px(v.x)), d3(self.py(v.y))).unwrap();
            writeln!(s, "radius = {}\nsign = {}", d3(v.radius), v.sign).unwrap();
            match v.v_r {
                Some(vr) => writeln!(s, "v_r = {}", d3(vr)).unwrap(),
                None => {
                    writeln!(s, "v_max = {}", d3(v.v_max)).unwrap();
                    writeln!(s, "growth_time = {}", self.time(v.growth_steps)).unwrap();
                    writeln!(s, "decay_speed = {}", d3(v.decay_speed)).unwrap();
                    writeln!(s, "death_speed = {}", d3(v.death_speed)).unwrap();
                }
            }
            if let Some(st) = v.start_steps {
                writeln!(s, "start_time = {}", self.time(st)).unwrap();
            }
        }
        if let Some(p) = &self.particles {
            writeln!(s, "\n[particles]\nalpha = {}", d3(p.alpha)).unwrap();
            writeln!(s, "beta = {}", beta_text(p.beta)).unwrap();
            writeln!(s, "D = {}\nH = {}\nS = {}", d3(p.d), d3(p.h), d3(p.s)).unwrap();
            if let Some(v) = p.smoke_s {
                writeln!(s, "smoke_S = {}", d3(v)).unwrap();
            }
            if let Some(v) = p.d1 {
                writeln!(s, "D1 = {}", d3(v)).unwrap();
            }
            if let Some(v) = p.flame_death_temp {
                writeln!(s, "flame_death_temp = {}", d3(v)).unwrap();
            }
            if let Some(v) = p.flame_lifetime_steps {
                writeln!(s, "flame_lifetime = {}", self.time(v)).unwrap();
            }
            if let Some(v) = p.smoke_temp {
                writeln!(s, "smoke_temp = {}", d3(v)).unwrap();
            }
        }
        for src in &self.sources {
            writeln!(s, "\n[[source]]").unwrap();
            if src.smoke {
                writeln!(s, "kind = \"smoke\"").unwrap();
            }
            let (cx, cy) = if src.point {
                let (x, y) = (self.px(src.a), self.py(src.b));
                writeln!(s, "shape = \"point\"\nx = {}\ny = {}", d3(x), d3(y)).unwrap();
                writeln!(s, "jitter = {}", d3(src.jitter)).unwrap();
                (x * 10, y * 10)
            } else {
                let (x0, x1) = Self::span(src.a, src.b);
                let (y0, y1) = Self::span(src.c, src.d);
                let (x0, x1, y0, y1) = (self.px(x0), self.px(x1), self.py(y0), self.py(y1));
                writeln!(
                    s,
                    "shape = \"box\"\nx_min = {}\nx_max = {}\ny_min = {}\ny_max = {}",
                    d3(x0),
                    d3(x1),
                    d3(y0),
                    d3(y1)
                )
                .unwrap();
                ((x0 + x1) * 5, (y0 + y1) * 5)
            };
            writeln!(s, "rate = {}\nT0 = {}", src.rate, d3(src.t0)).unwrap();
            self.write_path(&mut s, (cx, cy), &src.path);
        }
        for o in self.kept_obstacles() {
            writeln!(s, "\n[[obstacle]]").unwrap();
            let (x0, y0, x1, y1) = self.obstacle_bbox(o);
            if o.circle {
                writeln!(
                    s,
                    "shape = \"circle\"\nx = {}\ny = {}\nradius = {}",
                    d3(x0 + o.radius),
                    d3(y0 + o.radius),
                    d3(o.radius)
                )
                .unwrap();
            } else {
                writeln!(
                    s,
                    "shape = \"box\"\nx_min = {}\nx_max = {}\ny_min = {}\ny_max = {}",
                    d3(x0),
                    d3(x1),
                    d3(y0),
                    d3(y1)
                )
                .unwrap();
            }
            self.write_path(&mut s, ((x0 + x1) * 5, (y0 + y1) * 5), &o.path);
        }
        if let Some(f) = &self.fuel {
            self.write_fuel(&mut s, f);
        }
        if let Some((tail, bits, grid)) = self.approx {
            writeln!(s, "\n[approximations]").unwrap();
            if let Some(v) = tail {
                writeln!(s, "tail_cutoff = {v}").unwrap();
            }
            if let Some(v) = bits {
                writeln!(s, "kernel_table_bits = {v}").unwrap();
            }
            if let Some(v) = grid {
                writeln!(s, "field_grid = {v}").unwrap();
            }
        }
        s
    }

    /// A path that starts where the thing is (its centre, in ten-thousandths: a box's is a
    /// multiple of half a thousandth) and visits the given points.
    fn write_path(&self, s: &mut String, start: (i64, i64), keys: &[(i64, i64, i64)]) {
        if keys.is_empty() {
            return;
        }
        writeln!(s, "path = [").unwrap();
        writeln!(
            s,
            "  {{ time = 0.0, x = {}, y = {} }},",
            d4(start.0),
            d4(start.1)
        )
        .unwrap();
        let mut t = 0;
        for (later, x, y) in keys {
            t += later;
            writeln!(
                s,
                "  {{ time = {}, x = {}, y = {} }},",
                self.time(t),
                d3(self.px(*x)),
                d3(self.py(*y))
            )
            .unwrap();
        }
        writeln!(s, "]").unwrap();
    }

    fn write_fuel(&self, s: &mut String, f: &FuelSpec) {
        let (x0, y0, x1, y1) = self.fuel_bbox(f);
        writeln!(s, "\n[[fuel]]\ncell = {}", d3(f.cell)).unwrap();
        writeln!(
            s,
            "x_min = {}\nx_max = {}\ny_min = {}\ny_max = {}",
            d3(x0),
            d3(x1),
            d3(y0),
            d3(y1)
        )
        .unwrap();
        writeln!(s, "fuel = {}", f.fuel).unwrap();
        if let Some(t) = f.temp {
            writeln!(s, "temp = {}", d3(t)).unwrap();
        }
        // Eq. (14)'s groups must not round to zero unless they are zero (the loader
        // refuses that): κ = λ dt / (c_v L²) and η = h dt / (c_v L) at least 2^-14.
        let (l, dt, cv) = (
            f.cell as f64 / 1e3,
            self.dt as f64 / 1e3,
            f.c_v as f64 / 1e3,
        );
        let tiny = (2f64).powi(-14);
        let lambda = if (f.lambda as f64 / 1e4) * dt / (cv * l * l) < tiny {
            0
        } else {
            f.lambda
        };
        let h = if (f.h as f64 / 1e4) * dt / (cv * l) < tiny {
            0
        } else {
            f.h
        };
        let c_s = if (f.c_s as f64 / 1e4) / (cv * l * l) < tiny {
            0
        } else {
            f.c_s
        };
        writeln!(s, "ignition = {}", d3(f.ignition)).unwrap();
        writeln!(
            s,
            "C_s = {}\nh = {}\nlambda = {}\nc_v = {}",
            d4(c_s),
            d4(h),
            d4(lambda),
            d3(f.c_v)
        )
        .unwrap();
        if let Some(e) = f.emit {
            writeln!(s, "emit = {e}").unwrap();
        }
        if let Some(t) = f.t0 {
            writeln!(s, "T0 = {}", d3(t)).unwrap();
        }
        if let Some(b) = f.solid_when_extinguished {
            writeln!(s, "solid_when_extinguished = {b}").unwrap();
        }
        if f.hot > 0 {
            let hx1 = x0 + f.hot.min(f.nx) * f.cell;
            writeln!(
                s,
                "hot = {{ x_min = {}, y_min = {}, x_max = {}, y_max = {}, temp = {} }}",
                d3(x0),
                d3(y0),
                d3(hx1),
                d3(y1),
                d3(f.hot_temp)
            )
            .unwrap();
        }
        if let Some((later, dx, dy, angle)) = f.path {
            // The centre is a multiple of half a thousandth: in ten-thousandths.
            let (cx, cy) = ((x0 + x1) * 5, (y0 + y1) * 5);
            writeln!(s, "path = [").unwrap();
            writeln!(
                s,
                "  {{ time = 0.0, x = {}, y = {}, angle = 0.0 }},",
                d4(cx),
                d4(cy)
            )
            .unwrap();
            writeln!(
                s,
                "  {{ time = {}, x = {}, y = {}, angle = {angle}.0 }},",
                self.time(later),
                d4(cx + dx * 10),
                d4(cy + dy * 10)
            )
            .unwrap();
            writeln!(s, "]").unwrap();
        }
    }
}

// ---------------------------------------------------------------------------------------
// The run and its checks.

fn load(text: &str) -> Scene {
    scene::load_str("prop.toml", text)
        .unwrap_or_else(|e| panic!("the generator wrote a scene the loader refuses: {e}\n{text}"))
}

/// Steps the scene and checks every property after every step; `Err` names the first
/// failure.
fn check_run<N: Real>(sc: &Scene) -> Result<(), String> {
    let p = Params::<N>::from_scene(sc).map_err(|e| format!("refused by params: {e}"))?;
    let steps = p.steps;
    let mut e = Engine::new(p);
    let fixed = N::FRAC_BITS < 64 && N::NAME != "f64";
    // A unit in the last place, and for f64 a relative one on top.
    let u = if fixed { N::EPS.to_f64() } else { 1e-12 };
    let rel = if fixed { 0.0 } else { 1e-12 };
    let alpha = e.params.motion.alpha.to_f64();
    let beta = e.params.motion.beta.to_f64();
    let substeps = e.params.motion.substeps;
    let t0_max = e
        .params
        .sources
        .iter()
        .map(|s| s.t0.to_f64())
        .chain(e.params.fuels.iter().map(|f| f.t0.to_f64()))
        .fold(0.0, f64::max);
    let rates: u64 = e.params.sources.iter().map(|s| s.rate as u64).sum();
    // Each region's rounded constants keep eq. (14) a convex combination (or the fuel
    // temperature bounds below are not claimed).
    let convex = e.params.fuels.iter().all(|f| {
        (0..=4usize).all(|exposed| {
            let c0 = 1.0 - f.eta_sides[exposed].to_f64() - (4 - exposed) as f64 * f.kappa.to_f64();
            c0 >= 0.0
        })
    });
    let sigma_max = e
        .params
        .fuels
        .iter()
        .map(|f| f.sigma.to_f64())
        .fold(0.0, f64::max);
    let fuel_temps = |e: &Engine<N>| -> (f64, f64) {
        e.world
            .fuels
            .iter()
            .flat_map(|s| s.temp.iter().map(|t| t.to_f64()))
            .fold((0.0, 0.0), |(lo, hi), t| (f64::min(lo, t), f64::max(hi, t)))
    };
    let (mut fuel_lo, mut fuel_hi) = fuel_temps(&e);
    // The bound on every |T| (none before the first particle).
    let mut bound = 0.0f64;
    let mut before = StatsRow::of(&e.world, &e.params, Default::default());
    let mut fuel_before: Vec<Vec<u32>> = e.world.fuels.iter().map(|s| s.fuel.clone()).collect();
    // What the case exercised, for `KAEN_PROP_VERBOSE=1`.
    let (mut most, mut trapped, mut burnt, mut t_max, mut sats) = (0, 0, 0, 0.0f64, 0);
    for step in 1..=steps {
        let n0 = e.world.particles.len() as u64;
        let (pid0, vid0) = (e.world.next_particle_id, e.world.next_vortex_id);
        let r = e.step();
        let w = &e.world;
        let at = |what: String| format!("step {step}: {what}");
        // Counts: the row the runner writes holds the state, and balances.
        let row = StatsRow::of(w, &e.params, r);
        let flame = w
            .particles
            .kind
            .iter()
            .filter(|k| **k == Kind::Flame)
            .count();
        if row.flame != flame || row.smoke != w.particles.len() - flame {
            return Err(at(format!(
                "row flame/smoke {}/{} but the state has {flame}/{}",
                row.flame,
                row.smoke,
                w.particles.len() - flame
            )));
        }
        if row.vortices != w.vortices.len() || row.step != step {
            return Err(at(format!(
                "row vortices {} step {}, state {} {}",
                row.vortices,
                row.step,
                w.vortices.len(),
                step
            )));
        }
        let parts = (before.flame + before.smoke) as i64 + r.particle_births as i64
            - r.particle_deaths as i64;
        if parts != (row.flame + row.smoke) as i64 {
            return Err(at(format!(
                "particles {} + {} born - {} died = {parts}, but {} alive",
                before.flame + before.smoke,
                r.particle_births,
                r.particle_deaths,
                row.flame + row.smoke
            )));
        }
        let vorts = before.vortices as i64 + r.vortex_births as i64 - r.vortex_deaths as i64;
        if vorts != row.vortices as i64 {
            return Err(at(format!(
                "vortices {} + {} - {} != {}",
                before.vortices, r.vortex_births, r.vortex_deaths, row.vortices
            )));
        }
        let d = &r.deaths;
        let causes = d.top_flame + d.top_smoke + d.edge + d.cold + d.old + r.trapped;
        if causes != r.particle_deaths {
            return Err(at(format!(
                "{} particle deaths but their causes add to {causes}",
                r.particle_deaths
            )));
        }
        if w.next_particle_id != pid0 + r.particle_births as u64
            || w.next_vortex_id != vid0 + r.vortex_births as u64
        {
            return Err(at("the id counters did not move by the births".into()));
        }
        if w.particles.id.windows(2).any(|p| p[0] >= p[1])
            || w.vortices.id.windows(2).any(|p| p[0] >= p[1])
        {
            return Err(at("ids are not increasing".into()));
        }
        // Fuel: never below zero, never more, and what was lost was emitted.
        let mut lost = 0u64;
        for (reg, s) in w.fuels.iter().enumerate() {
            for (i, &f) in s.fuel.iter().enumerate() {
                let was = fuel_before[reg][i];
                if f > was {
                    return Err(at(format!(
                        "fuel of region {reg} cell {i} rose {was} -> {f}"
                    )));
                }
                lost += (was - f) as u64;
            }
        }
        let left: u64 = w
            .fuels
            .iter()
            .flat_map(|s| &s.fuel)
            .map(|&f| f as u64)
            .sum();
        if row.fuel.left != left {
            return Err(at(format!("row fuel_left {} but {left}", row.fuel.left)));
        }
        if r.particle_births as u64 != rates + lost {
            return Err(at(format!(
                "{} births, but the sources emit {rates} and the cells lost {lost}",
                r.particle_births
            )));
        }
        fuel_before = w.fuels.iter().map(|s| s.fuel.clone()).collect();
        // No point strictly inside a solid at the end of the step.
        let shapes: Vec<Shape<N>> = e.obstacles_at(w.step);
        let solid = |x: N, y: N| -> Option<String> {
            if let Some(k) = shapes.iter().position(|s| obstacle::inside(s, x, y)) {
                return Some(format!("obstacle {k}"));
            }
            for (reg, f) in e.params.fuels.iter().enumerate() {
                let pose = f.pose_at(w.step);
                if kaen::fuel::collide::inside(f, &w.fuels[reg], &pose, x, y) {
                    return Some(format!("a solid cell of fuel region {reg}"));
                }
            }
            None
        };
        let ps = &w.particles;
        for i in 0..ps.len() {
            if let Some(what) = solid(ps.x[i], ps.y[i]) {
                return Err(at(format!(
                    "particle {} ({:?}) at ({}, {}) is inside {what}",
                    ps.id[i],
                    ps.kind[i],
                    ps.x[i].to_f64(),
                    ps.y[i].to_f64()
                )));
            }
        }
        let vs = &w.vortices;
        for i in 0..vs.len() {
            if let Some(what) = solid(vs.x[i], vs.y[i]) {
                return Err(at(format!(
                    "vortex {} at ({}, {}) is inside {what}",
                    vs.id[i],
                    vs.x[i].to_f64(),
                    vs.y[i].to_f64()
                )));
            }
        }
        // Particle temperatures within the carried bound.
        let n = n0 + r.particle_births as u64;
        if r.particle_births > 0 {
            bound = bound.max(t0_max);
        }
        for _ in 0..substeps {
            let pairs = n.saturating_sub(1) as f64;
            bound = alpha * bound + beta.abs() * pairs * (bound + u / 2.0) + u;
            bound *= 1.0 + rel * (pairs + 2.0);
        }
        for i in 0..ps.len() {
            let t = ps.temp[i].to_f64();
            if t.abs() > bound || (beta >= 0.0 && t < 0.0) {
                return Err(at(format!(
                    "particle {} has T = {t}, outside [{}, {bound}] (alpha {alpha}, beta {beta}, {n} particles)",
                    ps.id[i],
                    if beta >= 0.0 { 0.0 } else { -bound }
                )));
            }
        }
        // Fuel temperatures within theirs.
        if convex && !e.params.fuels.is_empty() {
            // Hits add σ Σ T_p, which is below zero only if some T_p is (β < 0).
            let hits = sigma_max * (n as f64) * bound;
            let cold_hits = if beta < 0.0 { hits } else { 0.0 };
            fuel_lo -= cold_hits + 3.0 * u + rel * fuel_lo.abs();
            fuel_hi += hits + 3.0 * u + rel * fuel_hi.abs();
            let (lo, hi) = fuel_temps(&e);
            if lo < fuel_lo || hi > fuel_hi {
                return Err(at(format!(
                    "fuel temperatures [{lo}, {hi}] outside [{fuel_lo}, {fuel_hi}]"
                )));
            }
        }
        most = most.max(ps.len());
        trapped += r.trapped;
        burnt += lost;
        sats += r.saturations;
        t_max = ps.temp.iter().map(|t| t.to_f64()).fold(t_max, f64::max);
        before = row;
    }
    if std::env::var_os("KAEN_PROP_VERBOSE").is_some() {
        eprintln!(
            "{} {steps} steps: at most {most} particles, {} vortices at the end, {trapped} trapped, {burnt} fuel burnt, {sats} saturations, T max {t_max:.3} <= bound {bound:.3}",
            N::NAME,
            e.world.vortices.len()
        );
    }
    Ok(())
}

fn run_scene(text: &str) -> Result<(), TestCaseError> {
    let sc = load(text);
    let outcome =
        std::panic::catch_unwind(|| kaen::with_numeric!(sc.numeric, N => check_run::<N>(&sc)));
    match outcome {
        Ok(Ok(())) => Ok(()),
        Ok(Err(msg)) => Err(TestCaseError::fail(format!("{msg}\n--- scene ---\n{text}"))),
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(TestCaseError::fail(format!(
                "panicked: {msg}\n--- scene ---\n{text}"
            )))
        }
    }
}

proptest! {
    #![proptest_config(config())]

    /// Random valid scenes, stepped: no panic, no point inside a solid, fuel whole and
    /// accounted for, temperatures within their bounds, the stats row equal to the state.
    #[test]
    fn random_valid_scenes_keep_their_invariants(s in spec()) {
        run_scene(&s.toml())?;
    }
}

/// The generator's corner cases load (and run) too: every optional part at once, and none.
#[test]
fn the_generator_writes_scenes_the_loader_takes() {
    let full = Spec {
        numeric: "I16F16",
        seed: 3,
        steps: 20,
        dt: 25,
        substeps: 3,
        w2: 8,
        h2: 6,
        wind: Some(WindSpec::Keys(vec![(1, 100, 0), (5, -200, 300)])),
        random: Some(RandomSpec {
            rate: 40,
            radius_min: 50,
            radius_extra: 0,
            size_exponent: Some(-1000),
            v_max_min: 300,
            v_max_extra: 0,
            growth_steps: 1,
            decay_speed: 300,
            death_speed: 80,
            region: Some((0, 50, 10, 50)),
        }),
        scripted: Some(ScriptedSpec {
            x: 50,
            y: 50,
            radius: 300,
            sign: -1,
            v_r: None,
            v_max: 500,
            growth_steps: 3,
            decay_speed: 200,
            death_speed: 50,
            start_steps: Some(2),
        }),
        self_buoyancy: Some(false),
        particles: Some(ParticlesSpec {
            alpha: 950,
            beta: -3,
            d: 100,
            h: 30_000,
            s: 500,
            smoke_s: Some(-1500),
            d1: Some(80),
            flame_death_temp: Some(250),
            flame_lifetime_steps: Some(10),
            smoke_temp: Some(400),
        }),
        sources: vec![
            SourceSpec {
                smoke: false,
                point: true,
                a: 50,
                b: 10,
                c: 0,
                d: 0,
                jitter: 50,
                rate: 5,
                t0: 1000,
                path: vec![(4, 60, 10)],
            },
            SourceSpec {
                smoke: true,
                point: false,
                a: 70,
                b: 70,
                c: 10,
                d: 5,
                jitter: 0,
                rate: 3,
                t0: 0,
                path: Vec::new(),
            },
        ],
        obstacles: vec![
            ObstacleSpec {
                circle: true,
                a: 50,
                b: 50,
                c: 0,
                d: 0,
                radius: 400,
                path: Vec::new(),
            },
            ObstacleSpec {
                circle: false,
                a: 10,
                b: 20,
                c: 60,
                d: 80,
                radius: 0,
                path: Vec::new(),
            },
        ],
        fuel: None,
        approx: Some((Some(8), Some(10), Some(20))),
    };
    run_scene(&full.toml()).unwrap();
    let mut fire = full.clone();
    fire.fuel = Some(FuelSpec {
        cell: 125,
        nx: 8,
        ny: 3,
        x: 30,
        y: 0,
        fuel: 5,
        temp: Some(100),
        ignition: 500,
        c_s: 20,
        h: 100,
        lambda: 100,
        c_v: 1000,
        emit: Some(3),
        t0: Some(1500),
        solid_when_extinguished: Some(true),
        hot: 2,
        hot_temp: 1000,
        path: Some((10, 500, 300, 45)),
    });
    fire.obstacles[1].path = vec![(5, 90, 90), (5, 10, 90)];
    run_scene(&fire.toml()).unwrap();
    let bare = Spec {
        wind: None,
        random: None,
        scripted: None,
        self_buoyancy: None,
        particles: None,
        obstacles: Vec::new(),
        fuel: None,
        approx: None,
        ..full
    };
    run_scene(&bare.toml()).unwrap();
}
