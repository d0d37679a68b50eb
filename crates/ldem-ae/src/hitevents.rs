//! AE events from the hits of several sensors, located as a laboratory locates them, and checked
//! against the bar events of a simulation, which a laboratory cannot do.
//!
//! **Grouping.** The hits of all sensors, in time order, are grouped into events: an event opens
//! at the earliest hit not yet taken and gathers the first hit of each other sensor that starts
//! within `window` of it — the longest travel between two sensors, `span / speed` — and no hit
//! of a sensor already in it. **Location.** An event seen by at least 4 sensors is located from its
//! hits' start times (first threshold crossings) with [`crate::locate::locate`], in 2-D when
//! the sensors lie within 5 % of their span of a plane (in the plane's coordinates) and 3-D
//! otherwise. **Truth.** Each located event is matched with the catalogue events (bar
//! events clustered in space and time, [`crate::catalogue`]) whose time lies within `window`
//! before its origin time to `window` after it; the nearest of them in space gives the location
//! error.

use crate::catalogue::AeEvent;
use crate::locate::{locate, sensor_span};
use std::path::Path;

/// The location of the hit events and how it compares with the bar events (the `location` of
/// `ae_summary.json`).
pub use ldem_format::LocationSummary;

/// One hit for the grouping: its sensor and start time.
#[derive(Clone, Copy, Debug)]
pub struct HitTime {
    /// Index of the sensor.
    pub sensor: usize,
    /// Start of the hit, s.
    pub time_s: f64,
}

/// A located event.
#[derive(Clone, Debug, PartialEq)]
pub struct Located {
    /// Origin time, s.
    pub origin_time_s: f64,
    /// Position, m (z of a 2-D location: the sensors' mean).
    pub position: [f64; 3],
    /// Sensors that saw it.
    pub sensors: usize,
    /// RMS residual of the arrival times, s.
    pub residual_s: f64,
    /// Index of the nearest catalogue event within the time window, and the distance to it (m).
    pub matched: Option<(usize, f64)>,
}

/// Groups `hits` (any order) into events of at most one hit per sensor, within `window` s of
/// the first; returns each event's hits, in time order.
pub fn group(hits: &[HitTime], window: f64) -> Vec<Vec<HitTime>> {
    let mut sorted = hits.to_vec();
    sorted.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let mut taken = vec![false; sorted.len()];
    let mut events = Vec::new();
    for i in 0..sorted.len() {
        if taken[i] {
            continue;
        }
        taken[i] = true;
        let mut event = vec![sorted[i]];
        for j in i + 1..sorted.len() {
            if sorted[j].time_s - sorted[i].time_s > window {
                break;
            }
            if !taken[j] && event.iter().all(|h| h.sensor != sorted[j].sensor) {
                taken[j] = true;
                event.push(sorted[j]);
            }
        }
        events.push(event);
    }
    events
}

/// Out-of-plane scatter, as a fraction of their span, below which sensors count as coplanar.
pub const PLANE_TOLERANCE: f64 = 0.05;

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// The largest distance between two of `points`, m.
fn span(points: &[[f64; 3]]) -> f64 {
    points
        .iter()
        .flat_map(|a| points.iter().map(move |b| dist(*a, *b)))
        .fold(0.0, f64::max)
}

/// The coordinates of `p` in the plane of `sensors` (their first point as origin, two
/// orthonormal directions in the plane), for a 2-D location, and back.
pub struct Plane {
    origin: [f64; 3],
    e: [[f64; 3]; 2],
}

impl Plane {
    fn of(sensors: &[[f64; 3]]) -> Option<Plane> {
        let o = sensors[0];
        let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let unit = |a: [f64; 3]| {
            let n = dot(a, a).sqrt();
            (n > 0.0).then(|| a.map(|v| v / n))
        };
        let e0 = sensors.iter().find_map(|p| unit(sub(*p, o)))?;
        let e1 = sensors.iter().find_map(|p| {
            let d = sub(*p, o);
            let k = dot(d, e0);
            let r = [d[0] - k * e0[0], d[1] - k * e0[1], d[2] - k * e0[2]];
            (dot(r, r).sqrt() > 1e-9 * dot(d, d).sqrt().max(1e-300))
                .then(|| unit(r))
                .flatten()
        })?;
        Some(Plane {
            origin: o,
            e: [e0, e1],
        })
    }

    /// The plane of `sensors` when they all lie within [`PLANE_TOLERANCE`] of the span of it
    /// (the sensors on the faces of a thin specimen, on the rim of a disk at mid-thickness).
    pub fn fitting(sensors: &[[f64; 3]]) -> Option<Plane> {
        if sensor_span(sensors) < 2 {
            return None;
        }
        let pl = Plane::of(sensors)?;
        let limit = PLANE_TOLERANCE * span(sensors);
        let off = |p: [f64; 3]| dist(p, pl.point(pl.coords(p)));
        sensors.iter().all(|p| off(*p) <= limit).then_some(pl)
    }

    fn coords(&self, p: [f64; 3]) -> [f64; 2] {
        let d = [
            p[0] - self.origin[0],
            p[1] - self.origin[1],
            p[2] - self.origin[2],
        ];
        self.e.map(|e| d[0] * e[0] + d[1] * e[1] + d[2] * e[2])
    }

    fn point(&self, c: [f64; 2]) -> [f64; 3] {
        std::array::from_fn(|i| self.origin[i] + c[0] * self.e[0][i] + c[1] * self.e[1][i])
    }
}

/// Sensors an event needs to be located ([`crate::locate::locate`] in 2-D and 3-D).
pub const MIN_SENSORS: usize = 4;

/// Locates the events of `groups` seen by enough sensors at `sensors` (m) for the wave
/// `speed` (m/s) — in `plane` ([`Plane::fitting`] of the sensors) when they lie in one, else in
/// 3-D — and matches each with `catalogue` within `window` s.
pub fn locate_events(
    groups: &[Vec<HitTime>],
    sensors: &[[f64; 3]],
    plane: Option<&Plane>,
    speed: f64,
    catalogue: &[AeEvent],
    window: f64,
) -> Vec<Located> {
    let mut out = Vec::new();
    for g in groups.iter().filter(|g| g.len() >= MIN_SENSORS) {
        let times: Vec<f64> = g.iter().map(|h| h.time_s).collect();
        let found = match plane {
            Some(pl) => {
                let pos: Vec<[f64; 2]> = g.iter().map(|h| pl.coords(sensors[h.sensor])).collect();
                locate::<2>(&pos, &times, speed)
                    .ok()
                    .map(|l| (pl.point(l.position), l.origin_time_s, l.residual_s))
            }
            None => {
                let pos: Vec<[f64; 3]> = g.iter().map(|h| sensors[h.sensor]).collect();
                locate::<3>(&pos, &times, speed)
                    .ok()
                    .map(|l| (l.position, l.origin_time_s, l.residual_s))
            }
        };
        let Some((position, origin, residual)) = found else {
            continue;
        };
        let matched = catalogue
            .iter()
            .enumerate()
            .filter(|(_, c)| (c.time_s - origin).abs() <= window)
            .map(|(k, c)| (k, dist(c.position, position)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        out.push(Located {
            origin_time_s: origin,
            position,
            sensors: g.len(),
            residual_s: residual,
            matched,
        });
    }
    out
}

/// The `q`-quantile (0–1) of `v` by linear interpolation, NaN when empty.
pub fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if s.is_empty() {
        return f64::NAN;
    }
    s.sort_by(f64::total_cmp);
    let x = q * (s.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    s[i] + f * (s[(i + 1).min(s.len() - 1)] - s[i])
}

/// The sensors' positions of `run_dir/model.json` in the order of `names`, and its P-wave
/// speed; `None` without the file or a sensor of `names`.
fn sensor_geometry(run_dir: &Path, names: &[String]) -> Option<(Vec<[f64; 3]>, Option<f64>)> {
    let m = ldem_format::json::read_value(&run_dir.join("model.json"), "model.json").ok()?;
    let list = m.get("sensors")?.as_array()?;
    let pos = names
        .iter()
        .map(|n| {
            let s = list
                .iter()
                .find(|s| s.get("name").and_then(|v| v.as_str()) == Some(n))?;
            let p = s.get("position_m")?.as_array()?;
            Some([
                p.first()?.as_f64()?,
                p.get(1)?.as_f64()?,
                p.get(2)?.as_f64()?,
            ])
        })
        .collect::<Option<Vec<_>>>()?;
    Some((pos, m.get("p_wave_speed_m_per_s").and_then(|v| v.as_f64())))
}

/// Groups, locates and matches the hits `times` of the sensors `names` of the run folder
/// `run_dir` (their positions and the P-wave speed from its model.json, unless `speed`).
pub fn locate_run(
    run_dir: &Path,
    names: &[String],
    times: &[HitTime],
    clusters: &[AeEvent],
    speed: Option<f64>,
) -> (LocationSummary, Vec<Located>) {
    let Some((pos, model_speed)) = sensor_geometry(run_dir, names) else {
        return unlocated("no sensor positions (model.json of an ldem run)");
    };
    let Some(speed) = speed.or(model_speed) else {
        return unlocated("no wave speed (model.json p_wave_speed_m_per_s or --speed)");
    };
    locate_at(&pos, speed, times, clusters)
}

/// The summary of an analysis that located nothing, and why.
pub fn unlocated(why: &str) -> (LocationSummary, Vec<Located>) {
    let summary = LocationSummary {
        speed_m_per_s: f64::NAN,
        sensors: 0,
        dimension: 3,
        window_s: f64::NAN,
        hit_events: 0,
        located: 0,
        matched: 0,
        matched_fraction: None,
        error_median_m: None,
        error_p90_m: None,
        note: Some(why.to_string()),
        clusters_located: 0,
    };
    (summary, Vec::new())
}

/// Groups, locates and matches the hits `times` of sensors at `pos` (by `HitTime::sensor`)
/// at the wave speed `speed`, m/s; `clusters` the catalogue to match (none for a laboratory's).
pub fn locate_at(
    pos: &[[f64; 3]],
    speed: f64,
    times: &[HitTime],
    clusters: &[AeEvent],
) -> (LocationSummary, Vec<Located>) {
    let window = span(pos) / speed;
    let plane = Plane::fitting(pos);
    let groups = group(times, window);
    let located = locate_events(&groups, pos, plane.as_ref(), speed, clusters, window);
    let errors: Vec<f64> = located
        .iter()
        .filter_map(|l| l.matched.map(|m| m.1))
        .collect();
    let mut matched: Vec<usize> = located
        .iter()
        .filter_map(|l| l.matched.map(|m| m.0))
        .collect();
    matched.sort_unstable();
    matched.dedup();
    let summary = LocationSummary {
        clusters_located: matched.len(),
        speed_m_per_s: speed,
        sensors: pos.len(),
        dimension: if plane.is_some() { 2 } else { 3 },
        window_s: window,
        hit_events: groups.len(),
        located: located.len(),
        matched: errors.len(),
        matched_fraction: (!located.is_empty()).then(|| errors.len() as f64 / located.len() as f64),
        error_median_m: (!errors.is_empty()).then(|| quantile(&errors, 0.5)),
        error_p90_m: (!errors.is_empty()).then(|| quantile(&errors, 0.9)),
        note: (pos.len() < MIN_SENSORS).then(|| {
            format!(
                "{} sensors: locating needs {} or more",
                pos.len(),
                MIN_SENSORS
            )
        }),
    };
    (summary, located)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hits of three sensors: two events 1 ms apart, the second missing a sensor, and a repeat
    /// hit of one sensor inside the first event's window, which opens an event of its own.
    #[test]
    fn hits_group_by_window_one_per_sensor() {
        let h = |sensor, time_s| HitTime { sensor, time_s };
        let hits = [
            h(0, 1.0e-3),
            h(1, 1.02e-3),
            h(0, 1.03e-3),
            h(2, 1.04e-3),
            h(2, 2.0e-3),
            h(0, 2.01e-3),
        ];
        let g = group(&hits, 5e-5);
        let sizes: Vec<usize> = g.iter().map(|e| e.len()).collect();
        assert_eq!(sizes, vec![3, 1, 2]);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.5), 2.5);
    }
}
