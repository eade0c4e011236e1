//! Which passes a step runs: only those the scene calls for.
//!
//! The order within a step (SPEC 3.2 leaves it open) is fixed here and every pass reads the
//! state of the previous step where the paper's equations do:
//!
//! 0. `moving-bodies`   obstacles and fuel regions on paths placed at t and t + dt
//! 1. `vortex-life`     growth (3), decay (4) and death of existing vortices
//! 2. `vortex-births`   random births (2); `scripted-vortices` the scene's own at their step
//! 3. `emission`        sources emit particles at T0; `fuel-emission` burning fuel cells emit
//! 4. `field-view`      per-vortex constants of eq. (1) for this step
//! 5. `grid`            neighbour grid over the particles at x(t)
//! 6. `particle-field`  field velocity u(x(t)) at every particle
//! 7. `neighbours`      sums of eq. (8) (heat) and eq. (11) (forces) at t
//! 8. `vortex-velocity` field and buoyancy at each vortex centre at t
//! 9. `particle-motion` Euler step (5)-(8), (10) for every particle
//! 10. `vortex-motion`  centres move; out of the domain they die; obstacles bounce them
//! 11. `collisions`     particles bounce off obstacles (static or moving) and solid fuel cells;
//!     flame particles that hit a fuel cell heat it
//! 12. `fuel-heat`      eq. (14) for every fuel cell
//! 13. `smoke`          rule (3)': flames below the smoke temperature become smoke
//! 14. `deaths`         flames below their death temperature or past their lifetime, and all
//!     particles outside the domain, are removed

use crate::num::Real;
use crate::scene::params::Params;

#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Pass {
    MovingBodies,
    VortexLife,
    VortexBirths,
    ScriptedVortices,
    Emission,
    FuelEmission,
    FieldView,
    Grid,
    ParticleField,
    Neighbours,
    VortexVelocity,
    ParticleMotion,
    VortexMotion,
    Collisions,
    FuelHeat,
    Smoke,
    Deaths,
}

impl Pass {
    pub const ALL: [Pass; 17] = [
        Pass::MovingBodies,
        Pass::VortexLife,
        Pass::VortexBirths,
        Pass::ScriptedVortices,
        Pass::Emission,
        Pass::FuelEmission,
        Pass::FieldView,
        Pass::Grid,
        Pass::ParticleField,
        Pass::Neighbours,
        Pass::VortexVelocity,
        Pass::ParticleMotion,
        Pass::VortexMotion,
        Pass::Collisions,
        Pass::FuelHeat,
        Pass::Smoke,
        Pass::Deaths,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Pass::MovingBodies => "moving-bodies",
            Pass::VortexLife => "vortex-life",
            Pass::VortexBirths => "vortex-births",
            Pass::ScriptedVortices => "scripted-vortices",
            Pass::Emission => "emission",
            Pass::FuelEmission => "fuel-emission",
            Pass::FieldView => "field-view",
            Pass::Grid => "grid",
            Pass::ParticleField => "particle-field",
            Pass::Neighbours => "neighbours",
            Pass::VortexVelocity => "vortex-velocity",
            Pass::ParticleMotion => "particle-motion",
            Pass::VortexMotion => "vortex-motion",
            Pass::Collisions => "collisions",
            Pass::FuelHeat => "fuel-heat",
            Pass::Smoke => "smoke",
            Pass::Deaths => "deaths",
        }
    }

    pub fn index(self) -> usize {
        self as usize
    }
}

/// The passes of a scene, each with the reason it runs.
#[derive(Clone, Debug)]
pub struct Plan {
    pub passes: Vec<(Pass, String)>,
    /// Eq. (8)'s neighbour sum (β ≠ 0).
    pub heat: bool,
    /// Eq. (11)'s neighbour sum (S ≠ 0).
    pub force: bool,
    /// Buoyancy on vortex centres (H ≠ 0, β ≠ 0, vortices and particles present).
    pub vortex_buoyancy: bool,
}

impl Plan {
    pub fn has(&self, p: Pass) -> bool {
        self.passes.iter().any(|(q, _)| *q == p)
    }

    pub fn of<N: Real>(p: &Params<N>) -> Plan {
        Self::build(p, false)
    }

    /// Every pass, whether needed or not: for tests that show a skipped pass changes nothing.
    pub fn everything<N: Real>(p: &Params<N>) -> Plan {
        Self::build(p, true)
    }

    fn build<N: Real>(p: &Params<N>, all: bool) -> Plan {
        let vortices = p.random.is_some() || !p.scripted.is_empty();
        let fuel = !p.fuels.is_empty();
        let fuel_emits = p.fuels.iter().any(|f| f.emit > 0 && f.init_fuel > 0);
        let particles = p.sources.iter().any(|s| s.rate > 0) || fuel_emits;
        let wind = p.wind.as_ref().is_some_and(|w| {
            !w.vx.is_zero()
                || !w.vy.is_zero()
                || w.keys.iter().any(|k| !k.1.is_zero() || !k.2.is_zero())
        });
        let heat = all || (particles && !p.p.beta.is_zero());
        let force = all || (particles && !p.p.s.is_zero());
        let vortex_buoyancy = all
            || (vortices
                && particles
                && p.vortex_buoyancy
                && !p.p.h.is_zero()
                && !p.p.beta.is_zero());
        let obstacles = !p.obstacles.is_empty() || fuel;
        let mut passes = Vec::new();
        let mut add = |on: bool, pass: Pass, why: &str| {
            if on || all {
                passes.push((pass, why.to_string()));
            }
        };
        add(
            p.obstacle_paths.iter().any(|k| !k.is_empty()) || p.fuels.iter().any(|f| f.moves()),
            Pass::MovingBodies,
            "obstacles or fuel regions move along paths",
        );
        add(vortices, Pass::VortexLife, "the scene has vortices");
        add(
            p.random.is_some(),
            Pass::VortexBirths,
            "[vortices.random] is set",
        );
        add(
            !p.scripted.is_empty(),
            Pass::ScriptedVortices,
            "[[vortices.scripted]] is set",
        );
        add(
            p.sources.iter().any(|s| s.rate > 0),
            Pass::Emission,
            "a source emits particles",
        );
        add(
            fuel_emits,
            Pass::FuelEmission,
            "burning fuel cells emit flame particles",
        );
        add(vortices, Pass::FieldView, "the scene has vortices");
        add(
            heat || force || vortex_buoyancy,
            Pass::Grid,
            "a neighbour sum is needed (beta, S or vortex buoyancy)",
        );
        add(
            particles && (vortices || wind),
            Pass::ParticleField,
            "particles move in a vortex field or wind",
        );
        add(
            heat || force,
            Pass::Neighbours,
            if heat && force {
                "beta != 0 (eq. 8) and S != 0 (eq. 11)"
            } else if heat {
                "beta != 0 (eq. 8)"
            } else {
                "S != 0 (eq. 11)"
            },
        );
        add(
            vortices,
            Pass::VortexVelocity,
            if vortex_buoyancy {
                "vortices move with the field and the particles' buoyancy"
            } else {
                "vortices move with the field"
            },
        );
        add(particles, Pass::ParticleMotion, "the scene has particles");
        add(vortices, Pass::VortexMotion, "the scene has vortices");
        add(
            particles && obstacles,
            Pass::Collisions,
            "the scene has obstacles or fuel regions",
        );
        add(fuel, Pass::FuelHeat, "the scene has fuel regions (eq. 14)");
        add(
            particles && p.p.smoke_temp.is_some(),
            Pass::Smoke,
            "particles.smoke_temp is set (rule 3')",
        );
        add(
            particles,
            Pass::Deaths,
            "particles die (flame temperature, lifetime, domain edge)",
        );
        Plan {
            passes,
            heat,
            force,
            vortex_buoyancy,
        }
    }

    /// The listing of `kaen run --explain`.
    pub fn explain(&self) -> String {
        let mut s = String::new();
        for (i, (p, why)) in self.passes.iter().enumerate() {
            s.push_str(&format!("{:>2}. {:<18} {}\n", i + 1, p.name(), why));
        }
        let skipped: Vec<&str> = Pass::ALL
            .iter()
            .filter(|p| !self.has(**p))
            .map(|p| p.name())
            .collect();
        if !skipped.is_empty() {
            s.push_str(&format!("not run: {}\n", skipped.join(", ")));
        }
        s
    }
}
