//! The simulation's bar-event catalogue: grouping bar events into AE events by a space–time
//! window, and the magnitude of an AE event from the energy it released.
//!
//! ## Clustering
//!
//! Like Yade's clustering of broken bonds into AE events: a bar event joins a cluster when it is
//! within the distance `R` (m, between bar midpoints) **and** the time `T` (s) of any member of
//! the cluster (single linkage, so clusters chain; an event that links two clusters merges them).
//! The AE event's time is its first member's, its position the mean of its members' positions,
//! its energy the sum of their `energy_j`, and `bars` the number of distinct bars in it.
//!
//! ## Magnitude
//!
//! `m = ½·log10(E / 1 J)`, with `E` the AE event's energy in joules. The factor ½ puts the
//! catalogue on the scale of the AE amplitude magnitude `A_dB/20 = log10(A / 1 µV) + const`:
//! the energy of a wave goes as the square of its amplitude, so `log10 A = ½·log10 E + const`,
//! and the b-values of the two views can be compared. (Seismology's `log10 E = 1.5 M + 4.8`
//! would give `M = ⅔·log10 E − 3.2`, i.e. b-values ⅔/½ = 4/3 times larger for the same data.)
//! A non-positive energy gives a NaN magnitude, which the b-value leaves out.

use serde::{Deserialize, Serialize};

use crate::AeError;

/// The kind of a bar event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// The bar reached its critical strain (onset of damage); `energy_j` is the elastic energy
    /// stored in it then.
    Damage,
    /// The bar broke; `energy_j` is the energy it dissipated.
    Rupture,
}

/// One row of a run's `events.csv`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BarEvent {
    /// Time, s.
    pub time_s: f64,
    /// Normalised time (see the run's `summary.json`); NaN when absent.
    pub t_norm: f64,
    /// Bar id.
    pub bar: u64,
    /// Damage or rupture.
    pub kind: EventKind,
    /// `normal` or `diagonal` (empty when absent).
    pub bar_type: String,
    /// Bar midpoint, m.
    pub position: [f64; 3],
    /// Critical strain of the bar; NaN when absent.
    pub critical_strain: f64,
    /// Energy of the event, J.
    pub energy_j: f64,
}

/// Which bar events enter the clustering.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KindFilter {
    /// Damage and rupture events.
    #[default]
    All,
    /// Damage events only.
    Damage,
    /// Rupture events only.
    Rupture,
}

impl KindFilter {
    /// Whether `kind` passes the filter.
    pub fn accepts(self, kind: EventKind) -> bool {
        match self {
            KindFilter::All => true,
            KindFilter::Damage => kind == EventKind::Damage,
            KindFilter::Rupture => kind == EventKind::Rupture,
        }
    }

    /// `"all"`, `"damage"` or `"rupture"`: the word of the options' `catalogue_kinds` and of
    /// the catalogue's `kinds_used` in `ae_summary.json`.
    pub fn name(self) -> &'static str {
        match self {
            KindFilter::All => "all",
            KindFilter::Damage => "damage",
            KindFilter::Rupture => "rupture",
        }
    }
}

/// The space–time window of the clustering.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClusterParams {
    /// Distance R between bar midpoints, m (>= 0).
    pub radius_m: f64,
    /// Time window T, s (>= 0).
    pub time_s: f64,
}

/// An AE event of the catalogue: a cluster of bar events.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AeEvent {
    /// Time of the first member, s.
    pub time_s: f64,
    /// Mean position of the members, m.
    pub position: [f64; 3],
    /// Number of distinct bars.
    pub bars: usize,
    /// Sum of the members' energies, J.
    pub energy_j: f64,
    /// `½·log10(energy_j / 1 J)` (NaN for a non-positive energy).
    pub magnitude: f64,
    /// Indices of the members in the input slice, in time order.
    pub members: Vec<usize>,
}

/// The catalogue magnitude of an energy `energy_j` (J): `½·log10(E / 1 J)`; NaN when `E <= 0`.
pub fn event_magnitude(energy_j: f64) -> f64 {
    if energy_j > 0.0 {
        0.5 * energy_j.log10()
    } else {
        f64::NAN
    }
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Groups `events` into AE events with the window `params`, keeping only the kinds `filter`
/// accepts. The result is in time order of the events' first members.
pub fn cluster_events(
    events: &[BarEvent],
    params: &ClusterParams,
    filter: KindFilter,
) -> Result<Vec<AeEvent>, AeError> {
    if !(params.radius_m.is_finite() && params.radius_m >= 0.0) {
        return Err(AeError::param(
            "cluster_radius_m",
            params.radius_m,
            "must be a finite distance >= 0 m",
        ));
    }
    if !(params.time_s.is_finite() && params.time_s >= 0.0) {
        return Err(AeError::param(
            "cluster_time_s",
            params.time_s,
            "must be a finite time >= 0 s",
        ));
    }
    let mut idx: Vec<usize> = (0..events.len())
        .filter(|i| filter.accepts(events[*i].kind))
        .collect();
    if let Some(i) = idx.iter().find(|i| {
        let e = &events[**i];
        !e.time_s.is_finite() || e.position.iter().any(|v| !v.is_finite())
    }) {
        return Err(AeError::NonFinite {
            what: "bar event time or position".into(),
            index: *i,
        });
    }
    idx.sort_by(|a, b| events[*a].time_s.total_cmp(&events[*b].time_s));
    let n = idx.len();
    let mut parent: Vec<usize> = (0..n).collect();
    let r2 = params.radius_m * params.radius_m;
    for j in 0..n {
        let ej = &events[idx[j]];
        let mut i = j;
        while i > 0 {
            i -= 1;
            let ei = &events[idx[i]];
            if ej.time_s - ei.time_s > params.time_s {
                break;
            }
            let d2: f64 = (0..3)
                .map(|k| (ej.position[k] - ei.position[k]).powi(2))
                .sum();
            if d2 <= r2 {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
    }
    // Roots are the earliest members (union keeps the smaller index), so grouping by root in
    // index order gives clusters in time order of their first members.
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut slot = vec![usize::MAX; n];
    for j in 0..n {
        let r = find(&mut parent, j);
        if slot[r] == usize::MAX {
            slot[r] = groups.len();
            groups.push(Vec::new());
        }
        groups[slot[r]].push(j);
    }
    let mut out = Vec::with_capacity(groups.len());
    for g in groups {
        let members: Vec<usize> = g.iter().map(|k| idx[*k]).collect();
        let mut position = [0.0; 3];
        let mut energy = 0.0;
        let mut bars: Vec<u64> = Vec::with_capacity(members.len());
        for m in &members {
            let e = &events[*m];
            for (p, q) in position.iter_mut().zip(&e.position) {
                *p += q / members.len() as f64;
            }
            energy += e.energy_j;
            bars.push(e.bar);
        }
        bars.sort_unstable();
        bars.dedup();
        out.push(AeEvent {
            time_s: events[members[0]].time_s,
            position,
            bars: bars.len(),
            energy_j: energy,
            magnitude: event_magnitude(energy),
            members,
        });
    }
    Ok(out)
}
