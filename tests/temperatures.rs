//! Temperatures stay where the paper has them in every shipped scene: the hottest particle
//! within 2 T0 over the run, the mean flame temperature falling with height above the
//! source, and few flames leaving through the top of the domain (docs/method.md §3.3 has
//! the analysis of eq. (8) behind the scenes' constants).

mod common;
use common::*;
use kaen::num::{Real, I16F16};
use kaen::scene::Kind;
use kaen::step::Engine;

/// What a short run of a scene shows.
struct Measured {
    hottest: f64,
    t0: f64,
    flame_births: u64,
    left_top: u64,
    /// Mean flame temperature and share of flame samples per height bin above the sources.
    profile: Vec<(f64, f64)>,
}

fn measure(name: &str, steps: u64) -> Measured {
    measure_scene(&experiment_scene(name), steps)
}

fn measure_scene(sc: &kaen::scene::Scene, steps: u64) -> Measured {
    let p = kaen::scene::params::Params::<I16F16>::from_scene(sc).unwrap();
    let t0 = p
        .sources
        .iter()
        .map(|s| s.t0.to_f64())
        .chain(p.fuels.iter().map(|f| f.t0.to_f64()))
        .fold(0.0, f64::max);
    let smoke_rate: u64 = p
        .sources
        .iter()
        .filter(|s| s.kind == Kind::Smoke)
        .map(|s| s.rate as u64)
        .sum();
    let base = sc
        .sources
        .iter()
        .filter(|s| s.kind == Kind::Flame)
        .map(|s| match &s.shape {
            kaen::particle::emission::SourceShape::Box(r) => r.y_max.d.to_f64(),
            kaen::particle::emission::SourceShape::Point { y, .. } => y.d.to_f64(),
        })
        .fold(f64::INFINITY, f64::min);
    let h = p.domain.height.to_f64();
    let mut e = Engine::new(p);
    let bins = 12;
    let (mut sum, mut cnt) = (vec![0.0; bins], vec![0u64; bins]);
    let mut m = Measured {
        hottest: 0.0,
        t0,
        flame_births: 0,
        left_top: 0,
        profile: Vec::new(),
    };
    for s in 0..steps {
        let r = e.step();
        m.flame_births += r.particle_births as u64 - smoke_rate.min(r.particle_births as u64);
        m.left_top += r.deaths.top_flame as u64;
        let ps = &e.world.particles;
        for i in 0..ps.len() {
            let t = ps.temp[i].to_f64();
            m.hottest = m.hottest.max(t);
            let y = ps.y[i].to_f64();
            if ps.kind[i] == Kind::Flame && s >= steps / 3 && y >= base {
                let b = (((y - base) / (h - base)) * bins as f64) as usize;
                sum[b.min(bins - 1)] += t;
                cnt[b.min(bins - 1)] += 1;
            }
        }
    }
    let total: u64 = cnt.iter().sum();
    m.profile = (0..bins)
        .map(|b| {
            (
                sum[b] / cnt[b].max(1) as f64,
                cnt[b] as f64 / total.max(1) as f64,
            )
        })
        .collect();
    m
}

#[test]
fn temperatures_stay_bounded_and_flames_end_in_the_domain() {
    for name in experiment_names() {
        let steps = experiment_scene(&name).steps.min(300);
        let m = measure(&name, steps);
        println!(
            "{name}: hottest {:.2} T0, {} of {} flames left through the top",
            m.hottest / m.t0,
            m.left_top,
            m.flame_births
        );
        assert!(
            m.hottest <= 2.0 * m.t0,
            "{name}: hottest {} > 2 T0",
            m.hottest
        );
        assert!(
            m.left_top * 20 < m.flame_births.max(1),
            "{name}: {} of {} flames left through the top",
            m.left_top,
            m.flame_births
        );
    }
}

/// The campfire's heart sits at a heat sum of about 27, below the 41 where eq. (8) gains
/// heat; a clump the vortices press together can pass it. Over eight seeds and the whole
/// run no particle passes 2 T0 (the scene's earlier constants, a heart at 0.99 a step,
/// reached 2.07 T0 at seed 5).
#[test]
fn the_campfire_stays_below_2_t0_at_every_seed() {
    let mut sc = experiment_scene("campfire");
    for seed in 1..=8 {
        sc.seed = seed;
        let m = measure_scene(&sc, sc.steps);
        println!("seed {seed}: hottest {:.3} T0", m.hottest / m.t0);
        assert!(
            m.hottest <= 2.0 * m.t0,
            "seed {seed}: hottest {}",
            m.hottest
        );
    }
}

/// Above a flame source the flame cools as it rises: the mean temperature of the height
/// bins that hold a real share of the flame (2 % or more) falls bin by bin (within 0.03)
/// and ends well below where it starts. Not `pot_moving`: from step 200 its pot crosses the
/// flame and drags a sheet of it out of the heart into its wake, where it rises still hot
/// (figure 13), so over its run the upper bins are hotter than the plume's own; the
/// standing `pot` is here.
#[test]
fn flames_cool_as_they_rise() {
    for name in ["campfire", "smoky", "pot", "campfire_100k"] {
        let steps = if name == "campfire_100k" { 200 } else { 300 };
        let m = measure(name, steps);
        let held: Vec<f64> = m
            .profile
            .iter()
            .filter(|b| b.1 >= 0.02)
            .map(|b| b.0)
            .collect();
        println!("{name}: mean flame temperature by height {held:.2?}");
        assert!(
            held.len() >= 3,
            "{name}: the flame is {} bins tall",
            held.len()
        );
        for w in held.windows(2) {
            assert!(w[1] <= w[0] + 0.03, "{name}: {held:?} rises with height");
        }
        assert!(held[held.len() - 1] < 0.8 * held[0], "{name}: {held:?}");
    }
}
