//! The pass table: every pass of a step, declared once, in the order it runs.
//!
//! Each entry gives the pass's name, its group (an event on the scene's step, or motion on
//! the substep clock: see `scene::params::MotionClock`), the condition under which it runs
//! with the reason it gives either way, and the function that runs it (`step::passes`).
//! `Engine::step` walks this table; `kaen run --explain` prints it. The order (the paper
//! leaves it open: docs/method.md) keeps every pass that the paper's equations make read the
//! previous step (temperatures, positions, velocities) before the motion pass writes it.
//!
//! To add a pass: one entry here (in its place in the order), its function in `passes.rs`,
//! and its scratch buffers, if any, in `Scratch`.

use super::passes;
use super::{Engine, Tally};
use crate::num::Real;
use crate::scene::params::Params;

/// When a pass runs: once a scene step, or on every substep of the motion clock.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    Event,
    Motion,
}

/// Whether a pass runs for a scene, and why (or why not).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Why {
    pub runs: bool,
    pub reason: String,
}

fn when(runs: bool, yes: &str, no: &str) -> Why {
    Why {
        runs,
        reason: if runs { yes } else { no }.to_string(),
    }
}

/// What a scene has, as the passes' conditions read it.
#[derive(Clone, Copy, Debug)]
pub struct Facts {
    pub vortices: bool,
    pub random_vortices: bool,
    pub scripted_vortices: bool,
    pub emitting_sources: bool,
    pub fuel: bool,
    pub fuel_emits: bool,
    pub particles: bool,
    pub wind: bool,
    /// Eq. (8)'s neighbour sum (β ≠ 0, with particles).
    pub heat: bool,
    /// Eq. (11)'s neighbour sum (S ≠ 0, with particles).
    pub force: bool,
    /// Buoyancy on vortex centres (H ≠ 0, β ≠ 0, vortices and particles present).
    pub vortex_buoyancy: bool,
    pub solids: bool,
    pub moving_bodies: bool,
    pub smoke: bool,
}

impl Facts {
    pub fn of<N: Real>(p: &Params<N>) -> Facts {
        let vortices = p.random.is_some() || !p.scripted.is_empty();
        let fuel_emits = p.fuels.iter().any(|f| f.emit > 0 && f.init_fuel > 0);
        let emitting_sources = p.sources.iter().any(|s| s.rate > 0);
        let particles = emitting_sources || fuel_emits;
        let wind = p.wind.as_ref().is_some_and(|w| w.blows());
        let heat = particles && !p.p.c.beta.is_zero();
        Facts {
            vortices,
            random_vortices: p.random.is_some(),
            scripted_vortices: !p.scripted.is_empty(),
            emitting_sources,
            fuel: !p.fuels.is_empty(),
            fuel_emits,
            particles,
            wind,
            heat,
            force: particles && !(p.p.c.s.is_zero() && p.p.c.smoke_s.is_zero()),
            vortex_buoyancy: vortices && heat && p.vortex_buoyancy && !p.p.c.h.is_zero(),
            solids: !p.obstacles.is_empty() || !p.fuels.is_empty(),
            moving_bodies: p.obstacle_paths.iter().any(|k| !k.is_empty())
                || p.fuels.iter().any(|f| f.moves()),
            smoke: particles && p.p.c.smoke_temp.is_some(),
        }
    }
}

fn neighbours_why(f: &Facts) -> Why {
    let reason = match (f.heat, f.force) {
        (true, true) => "beta != 0 (eq. 8) and S != 0 (eq. 11)",
        (true, false) => "beta != 0 (eq. 8)",
        (false, true) => "S != 0 (eq. 11)",
        (false, false) if !f.particles => "the scene has no particles",
        (false, false) => "beta = 0 and S = 0: neither eq. (8) nor eq. (11) has a term",
    };
    Why {
        runs: f.heat || f.force,
        reason: reason.into(),
    }
}

fn vortex_velocity_why(f: &Facts) -> Why {
    let yes = if f.vortex_buoyancy {
        "vortices move with the field and the particles' buoyancy"
    } else {
        "vortices move with the field"
    };
    when(f.vortices, yes, "the scene has no vortices")
}

/// Declares the passes once: the `Pass` enum, its names and groups, the conditions, and
/// the dispatch to the functions that run them, all from one ordered list.
macro_rules! pass_table {
    ($( $(#[$doc:meta])* $variant:ident = $name:literal, $group:ident, $why:expr, $run:path; )*) => {
        /// A pass of the step, in the order the step runs them.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum Pass { $( $(#[$doc])* $variant ),* }

        impl Pass {
            /// Every pass, in execution order.
            pub const ALL: [Pass; [$(Pass::$variant),*].len()] = [$(Pass::$variant),*];
            pub const COUNT: usize = Pass::ALL.len();

            pub fn name(self) -> &'static str {
                match self { $( Pass::$variant => $name ),* }
            }

            pub fn group(self) -> Group {
                match self { $( Pass::$variant => Group::$group ),* }
            }

            /// Whether it runs for a scene with these facts, and why.
            pub fn why(self, f: &Facts) -> Why {
                let cond: fn(&Facts) -> Why = match self { $( Pass::$variant => $why ),* };
                cond(f)
            }

            pub(super) fn run<N: Real>(self, e: &mut Engine<N>) -> Tally {
                match self { $( Pass::$variant => $run(e) ),* }
            }
        }
    };
}

pass_table! {
    /// Obstacles and fuel regions on paths, placed at t and t + dt.
    MovingBodies = "moving-bodies", Event,
        |f| when(f.moving_bodies, "obstacles or fuel regions move along paths", "nothing moves along a path"),
        passes::moving_bodies;
    /// Growth (3), decay (4) and death of existing vortices.
    VortexLife = "vortex-life", Event,
        |f| when(f.vortices, "the scene has vortices", "the scene has no vortices"),
        passes::vortex_life;
    /// Random births by eq. (2).
    VortexBirths = "vortex-births", Event,
        |f| when(f.random_vortices, "[vortices.random] is set", "no [vortices.random]"),
        passes::vortex_births;
    /// The scene's own vortices, at their start steps.
    ScriptedVortices = "scripted-vortices", Event,
        |f| when(f.scripted_vortices, "[[vortices.scripted]] is set", "no [[vortices.scripted]]"),
        passes::scripted_vortices;
    /// Sources emit particles at T0.
    Emission = "emission", Event,
        |f| when(f.emitting_sources, "a source emits particles", "no source emits particles"),
        passes::emission;
    /// Burning fuel cells emit flame particles (and lose fuel).
    FuelEmission = "fuel-emission", Event,
        |f| when(f.fuel_emits, "burning fuel cells emit flame particles", "no fuel region emits (no fuel regions, or emit = 0 or fuel = 0)"),
        passes::fuel_emission;
    /// Per-vortex constants of eq. (1) for this substep.
    FieldView = "field-view", Motion,
        |f| when(f.vortices, "the scene has vortices", "the scene has no vortices"),
        passes::field_view;
    /// The neighbour grid over the particles at x(t).
    Grid = "grid", Motion,
        |f| when(f.heat || f.force || f.vortex_buoyancy, "a neighbour sum is needed (beta, S or vortex buoyancy)", "no neighbour sum is needed (beta = 0 and S = 0)"),
        passes::grid;
    /// The field velocity u(x(t)) at every particle.
    ParticleField = "particle-field", Motion,
        |f| when(f.particles && (f.vortices || f.wind), "particles move in a vortex field or wind", if f.particles { "no vortices and no wind: the field is zero" } else { "the scene has no particles" }),
        passes::particle_field;
    /// The sums of eq. (8) (heat) and eq. (11) (forces) at t.
    Neighbours = "neighbours", Motion, neighbours_why, passes::neighbours;
    /// Field and buoyancy at each vortex centre at t.
    VortexVelocity = "vortex-velocity", Motion, vortex_velocity_why, passes::vortex_velocity;
    /// The Euler step (5)-(8), (10) for every particle.
    ParticleMotion = "particle-motion", Motion,
        |f| when(f.particles, "the scene has particles", "the scene has no particles"),
        passes::particle_motion;
    /// Vortex centres move; out of the domain they die; obstacles bounce them.
    VortexMotion = "vortex-motion", Motion,
        |f| when(f.vortices, "the scene has vortices", "the scene has no vortices"),
        passes::vortex_motion;
    /// Particles bounce off obstacles and solid fuel cells; flame hits heat the cells.
    Collisions = "collisions", Motion,
        |f| when(f.particles && f.solids, "the scene has obstacles or fuel regions", if f.particles { "no obstacles and no fuel regions" } else { "the scene has no particles" }),
        passes::collisions;
    /// Eq. (14) for every fuel cell.
    FuelHeat = "fuel-heat", Event,
        |f| when(f.fuel, "the scene has fuel regions (eq. 14)", "no fuel regions"),
        passes::fuel_heat;
    /// Rule (3)': flames below the smoke temperature become smoke.
    Smoke = "smoke", Event,
        |f| when(f.smoke, "particles.smoke_temp is set (rule 3')", if f.particles { "particles.smoke_temp is not set" } else { "the scene has no particles" }),
        passes::smoke;
    /// Flames below their death temperature or past their lifetime, and every particle
    /// outside the domain, are removed.
    Deaths = "deaths", Event,
        |f| when(f.particles, "particles die (flame temperature, lifetime, domain edge)", "the scene has no particles"),
        passes::deaths;
}

impl Pass {
    pub fn index(self) -> usize {
        self as usize
    }
}

/// The passes of a scene, each with the reason it runs, and those left out with theirs.
#[derive(Clone, Debug)]
pub struct Plan {
    pub passes: Vec<(Pass, String)>,
    pub skipped: Vec<(Pass, String)>,
    /// Eq. (8)'s neighbour sum (β ≠ 0).
    pub heat: bool,
    /// Eq. (11)'s neighbour sum (S ≠ 0).
    pub force: bool,
    /// Buoyancy on vortex centres (H ≠ 0, β ≠ 0, vortices and particles present).
    pub vortex_buoyancy: bool,
}

impl Plan {
    /// The neighbour sums the motion pass needs.
    pub fn wanted(&self) -> crate::particle::interaction::Wanted {
        crate::particle::interaction::Wanted {
            heat: self.heat,
            force: self.force,
        }
    }

    pub fn has(&self, p: Pass) -> bool {
        self.passes.iter().any(|(q, _)| *q == p)
    }

    pub fn of<N: Real>(p: &Params<N>) -> Plan {
        Self::build(&Facts::of(p), false)
    }

    /// Every pass, whether needed or not: for tests that show a skipped pass changes nothing.
    pub fn everything<N: Real>(p: &Params<N>) -> Plan {
        Self::build(&Facts::of(p), true)
    }

    fn build(f: &Facts, all: bool) -> Plan {
        let (mut passes, mut skipped) = (Vec::new(), Vec::new());
        for p in Pass::ALL {
            let why = p.why(f);
            if why.runs {
                passes.push((p, why.reason));
            } else if all {
                passes.push((p, format!("every pass is asked for ({})", why.reason)));
            } else {
                skipped.push((p, why.reason));
            }
        }
        Plan {
            passes,
            skipped,
            heat: all || f.heat,
            force: all || f.force,
            vortex_buoyancy: all || f.vortex_buoyancy,
        }
    }

    /// The listing of `kaen run --explain`: the table, each pass with its reason.
    pub fn explain(&self) -> String {
        let mut s = String::new();
        for (i, (p, why)) in self.passes.iter().enumerate() {
            let clock = match p.group() {
                Group::Event => "step",
                Group::Motion => "substep",
            };
            s.push_str(&format!(
                "{:>2}. {:<18} {:<8} {}\n",
                i + 1,
                p.name(),
                clock,
                why
            ));
        }
        if !self.skipped.is_empty() {
            s.push_str("not run:\n");
            for (p, why) in &self.skipped {
                s.push_str(&format!("    {:<18} {}\n", p.name(), why));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The step runs the motion group as one block (k times a step): its passes must stand
    /// together in the table, after the births and emission and before the fuel's heat.
    #[test]
    fn the_motion_passes_stand_together() {
        let groups: Vec<Group> = Pass::ALL.iter().map(|p| p.group()).collect();
        let first = groups.iter().position(|g| *g == Group::Motion).unwrap();
        let last = groups.iter().rposition(|g| *g == Group::Motion).unwrap();
        assert!(groups[first..=last].iter().all(|g| *g == Group::Motion));
        assert_eq!(Pass::ALL[first], Pass::FieldView);
        assert_eq!(Pass::ALL[last], Pass::Collisions);
    }

    #[test]
    fn names_are_unique_and_indices_follow_the_order() {
        for (i, p) in Pass::ALL.iter().enumerate() {
            assert_eq!(p.index(), i);
            assert!(Pass::ALL[..i].iter().all(|q| q.name() != p.name()));
        }
    }
}
