//! The look of the shipped scenes with their own `[render]`: a campfire is a body of flame
//! whose tips move and whose smoke rises above it, cigarette smoke is blue-grey and one
//! continuous plume, and the board's flames follow its burning front. (The campfire's lit
//! outline and colours are measured by `kaen figures`, tests/figures.rs.)

mod common;
use common::*;
use kaen::num::I16F16;
use kaen::render::composite::{compose, Parts};
use kaen::run::frames::Exposure;
use kaen::run::paper::look::{self, Look};

/// Runs `name` and calls `at` with the frame's parts, its flame-only colours and its look
/// at each of `steps`.
fn frames(name: &str, steps: &[u64], mut at: impl FnMut(u64, &Parts, &[u8], &Look)) {
    let sc = experiment_scene(name);
    let opts = sc.render.clone().expect("every paper scene has [render]");
    let mut eng = engine::<I16F16>(&experiment(name));
    let mut ex = Exposure::new(opts, &eng);
    let last = *steps.iter().max().unwrap();
    for _ in 0..last {
        ex.before_step(&eng.world);
        eng.step();
        ex.after_step(&eng.world);
        let s = eng.world.step;
        if steps.contains(&s) {
            let p = ex.parts(&eng);
            let (own, _) = compose(&p.background, &p.flame, &vec![0; p.flame.len()], &ex.opts);
            let l = look::look(&p, &own, ex.opts.width as usize);
            at(s, &p, &own, &l);
        }
    }
}

#[test]
fn every_paper_scene_has_render() {
    for name in [
        "campfire",
        "smoky",
        "board",
        "torch",
        "pot",
        "pot_moving",
        "cigarette",
        "chimney",
    ] {
        assert!(
            experiment_scene(name).render.is_some(),
            "{name} has no [render]"
        );
    }
}

#[test]
fn a_campfire_is_a_body_of_flame_whose_tips_move() {
    let mut looks = Vec::new();
    frames("campfire", &[300, 320, 340, 360], |_, p, _, l| {
        looks.push((
            l.clone(),
            p.smoke.iter().filter(|&&v| v >= look::LIT).count(),
        ));
    });
    for (l, smoke) in &looks {
        println!(
            "filled {:.3}, rows {}, heart {:.2}, edge {:.2}, straight {:.2} widths, {:.2} of its height, smoke px {smoke}",
            l.filled, l.rows, l.heart_yellow, l.edge_red, l.straight_sides, l.straight_share
        );
        assert!(l.filled > 0.9, "{} of the outline lit", l.filled);
        assert!(l.rows > 100, "the flame is {} rows tall", l.rows);
        // Tongues, not a column: the edges cool and end below the heart (eq. (8), rule 3'),
        // so the flame narrows within a base width of its base (a tall column does not),
        // and within three fifths of its height (a squat block does not).
        assert!(
            l.straight_sides < 1.0 && l.straight_share < 0.6,
            "the flame keeps its base width for {:.2} base widths, {:.2} of its height",
            l.straight_sides,
            l.straight_share
        );
        assert!(*smoke > 2000, "{smoke} smoke pixels");
    }
    for w in looks.windows(2) {
        let d = look::tip_change(&w[0].0.tops, &w[1].0.tops);
        println!("tips moved {d:.1} px");
        assert!(d > 2.0, "the tips moved {d} px in 20 steps");
    }
}

/// Cigarette smoke: blue-grey (blue above red in every lit pixel) and one plume: its
/// largest connected piece holds more than 80 % of the smoke (the rest are wisps where the
/// plume reaches the edge of the frame and its particles leave the domain).
#[test]
fn cigarette_smoke_is_blue_grey_and_continuous() {
    frames("cigarette", &[300], |_, p, _, l| {
        let o = experiment_scene("cigarette").render.unwrap();
        let (rgb, _) = compose(
            &vec![[0, 0, 0]; p.smoke.len()],
            &vec![0; p.smoke.len()],
            &p.smoke,
            &o,
        );
        let lit: Vec<usize> = (0..p.smoke.len())
            .filter(|&i| p.smoke[i] >= look::LIT)
            .collect();
        println!(
            "{} smoke pixels, largest piece {:.3}",
            lit.len(),
            l.smoke_piece
        );
        assert!(lit.len() > 1000);
        assert!(
            lit.iter().all(|&i| rgb[3 * i + 2] > rgb[3 * i]),
            "not blue-grey"
        );
        assert!(
            l.smoke_piece > 0.8,
            "the smoke is in pieces: {}",
            l.smoke_piece
        );
    });
}

/// The board's fire spreads with flames: the flame light's centre moves right with the
/// burning cells.
#[test]
fn the_boards_flames_follow_its_front() {
    let mut centres = Vec::new();
    frames("board", &[150, 300, 450], |s, p, _, _| {
        let w = experiment_scene("board").render.unwrap().width as usize;
        let lit: Vec<usize> = (0..p.flame.len())
            .filter(|&i| p.flame[i] >= look::LIT)
            .collect();
        let cx = lit.iter().map(|&i| (i % w) as f64).sum::<f64>() / lit.len().max(1) as f64;
        println!(
            "step {s}: {} flame pixels centred at x = {cx:.0} px",
            lit.len()
        );
        assert!(lit.len() > 500, "step {s}: {} flame pixels", lit.len());
        centres.push(cx);
    });
    assert!(
        centres.windows(2).all(|w| w[1] > w[0] + 20.0),
        "{centres:?}"
    );
}
