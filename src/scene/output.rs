//! `[output]`: what a run records besides stats.csv (radius bins, traces, fuel rows).

use crate::input::{Check, Conv, Convert, SceneError, Tab, Val};
use crate::num::Real;

/// The most bins of a histogram.
const MAX_BINS: i64 = 1000;

/// Which ids to trace.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Trace {
    None,
    All,
    Ids(Vec<u64>),
}

impl Trace {
    pub fn wants(&self, id: u64) -> bool {
        match self {
            Trace::None => false,
            Trace::All => true,
            Trace::Ids(v) => v.binary_search(&id).is_ok(),
        }
    }
    pub fn is_none(&self) -> bool {
        matches!(self, Trace::None)
    }

    fn load(t: &Tab, key: &str) -> Result<Trace, SceneError> {
        let Some((r, at)) = t.all_or_ids(key) else {
            return Ok(Trace::None);
        };
        match r {
            Ok(None) => Ok(Trace::All),
            Ok(Some(mut ids)) => {
                ids.sort_unstable();
                ids.dedup();
                Ok(Trace::Ids(ids))
            }
            Err(()) => Err(t.doc().err_at(
                at,
                &t.key(key),
                "must be \"all\" or a list of non-negative ids",
            )),
        }
    }
}

impl Convert for Trace {
    type In<N: Real> = Trace;
    fn convert<N: Real>(&self, _: &Conv<'_>) -> Result<Trace, SceneError> {
        Ok(self.clone())
    }
}

crate::section! {
    /// `[output]`.
    pub struct OutputOpts<V> {
        pub radius_bins: u32,
        /// Explicit bin edges of radius.csv (else `radius_bins` logarithmic bins).
        pub radius_edges: Option<Vec<V>>,
        pub trace_particles: Trace,
        pub trace_vortices: Trace,
        pub temp_bins: u32,
        /// Steps between rows of fuel.csv.
        pub fuel_every: u32,
    }
}

impl OutputOpts<Val> {
    pub fn load(t: Option<Tab>) -> Result<Self, SceneError> {
        let Some(t) = t else {
            return Ok(OutputOpts {
                radius_bins: 12,
                radius_edges: None,
                trace_particles: Trace::None,
                trace_vortices: Trace::None,
                temp_bins: 40,
                fuel_every: 10,
            });
        };
        t.exclusive("radius_bins", "radius_edges")?;
        Ok(OutputOpts {
            radius_bins: t.int_or("radius_bins", 12, 1, MAX_BINS)? as u32,
            radius_edges: radius_edges(&t)?,
            trace_particles: Trace::load(&t, "trace_particles")?,
            trace_vortices: Trace::load(&t, "trace_vortices")?,
            temp_bins: t.int_or("temp_bins", 40, 1, MAX_BINS)? as u32,
            fuel_every: t.int_or("fuel_every", 10, 1, crate::scene::MAX_STEPS)? as u32,
        })
    }
}

/// At least two positive edges, increasing.
fn radius_edges(t: &Tab) -> Result<Option<Vec<Val>>, SceneError> {
    let Some(edges) = t.nums("radius_edges", Check::Positive)? else {
        return Ok(None);
    };
    for w in edges.windows(2) {
        if w[1].d.cmp_exact(w[0].d) != std::cmp::Ordering::Greater {
            return Err(t.doc().err_loc(w[1].loc, &w[1].key, "edges must increase"));
        }
    }
    if edges.len() < 2 {
        let at = t.loc_of("radius_edges");
        let msg = format!("{} edge(s): needs at least two", edges.len());
        return Err(t.doc().err_loc(at, &t.key("radius_edges"), msg));
    }
    Ok(Some(edges))
}
