//! The figures of the paper, built from one or several runs.
//!
//! | part | figures |
//! |---|---|
//! | `curves` | load against displacement (the paper's 3a), the energy balance (3b) |
//! | `signals` | the sensors' records (4, 10, 15a) |
//! | `damage` | critical strain against time (5, 9a, 16), where and when bars reached `ε_p` (6, 9b–d), one coordinate against time (15b) |
//! | `damage_state` | the damage state on the deformed specimen (7, 12, 14) |
//! | `events` | cumulative bar events and their energy, with the load |
//! | `hits` | the AE analysis: cumulative hits and hit energy, b-value over time, RA–AF |
//! | `projection` | the specimen's bounds and its projections, which the damage figures share |
//! | `hit_stream` | hit amplitude against time, located events over the catalogue |
//! | `amplitudes` | the amplitude distribution of the hits, with their b-values |
//!
//! Each builder fills in the figure description of `fig` ([`Figure`]) for each figure it can
//! draw, or returns the reason it drew none. In compare mode (several runs) the series of each
//! run get the run's colour and its label in the legend.

use crate::fig::*;
use crate::load::{AeData, AeFile, Events, Run};
use crate::plot::*;
use crate::ReportOptions;
use ldem_format::Table;
use ldem_vtk::VtuMesh;
use plotters::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

mod amplitudes;
mod curves;
mod damage;
mod damage_state;
mod events;
mod hit_stream;
mod hits;
mod projection;
mod signals;

pub use amplitudes::ae_amplitude_distribution;
pub use curves::{energy_balance, load_displacement};
pub use damage::{critical_strain_time, damage_coordinate_time, damage_locations};
pub use damage_state::damage_state;
pub use events::events_cumulative;
pub use hit_stream::{ae_amplitude_time, ae_located_events};
pub use hits::{ae_bvalue, ae_cumulative, ae_ra_af};
pub use signals::ae_signals;

type Series = Vec<(f64, f64)>;

/// What a builder returns: the figures it drew, or why it drew none.
pub type Built = Result<Vec<Figure>, String>;

/// What the builders share: the runs, the options, and the snapshot meshes read so far.
pub struct Ctx<'a> {
    pub runs: &'a [Run],
    pub opts: &'a ReportOptions,
    pub meshes: HashMap<PathBuf, Result<std::sync::Arc<VtuMesh>, String>>,
    pub problems: Vec<String>,
}

impl Ctx<'_> {
    fn compare(&self) -> bool {
        self.runs.len() > 1
    }

    /// Reads a snapshot once.
    fn mesh(&mut self, p: &Path) -> Result<std::sync::Arc<VtuMesh>, String> {
        if let Some(m) = self.meshes.get(p) {
            return m.clone();
        }
        let m = ldem_vtk::read_vtu(p)
            .map(std::sync::Arc::new)
            .map_err(|e| e.to_string());
        self.meshes.insert(p.to_path_buf(), m.clone());
        m
    }
}

/// What goes before a run's text in compare mode: its label (nothing for a single run).
pub(crate) fn run_prefix(ctx: &Ctx, run: &Run) -> String {
    if ctx.compare() {
        format!("{}: ", run.label)
    } else {
        String::new()
    }
}

/// The points (x, y) of two columns, in the display units `xu` and `yu`.
fn scaled(xs: &[f64], ys: &[f64], xu: &Unit, yu: &Unit) -> Series {
    xs.iter()
        .zip(ys)
        .map(|(x, y)| (x * xu.factor, y * yu.factor))
        .collect()
}

/// The colour of run `i` (the first colour for a single run).
fn run_color(ctx: &Ctx, i: usize) -> RGBColor {
    if ctx.compare() {
        color(i)
    } else {
        color(0)
    }
}

/// The time unit that suits the runs' durations.
pub(crate) fn time_unit(runs: &[Run]) -> Unit {
    let mut tmax: f64 = 0.0;
    for r in runs {
        if let Some(t) = r.history.as_ref().and_then(|h| h.col("time_s")) {
            tmax = tmax.max(bounds(t).map(|b| b.1).unwrap_or(0.0));
        }
        if let Some(e) = &r.events {
            tmax = tmax.max(bounds(&e.time).map(|b| b.1).unwrap_or(0.0));
        }
        if let Some(t) = r.sensors.as_ref().and_then(|h| h.col("time_s")) {
            tmax = tmax.max(bounds(t).map(|b| b.1).unwrap_or(0.0));
        }
    }
    si_unit(tmax, "s")
}

/// The name of a vector component `x`, `y` or `z`.
fn comp_name(c: char) -> &'static str {
    match c {
        'x' => "x",
        'y' => "y",
        _ => "z",
    }
}

/// Why no run has the history a figure of `what` needs.
fn why_no_history(runs: &[Run], what: &str) -> String {
    let missing: Vec<&str> = runs
        .iter()
        .filter(|r| r.history.is_none())
        .map(|r| r.label.as_str())
        .collect();
    if runs.len() == 1 {
        if runs[0].history.is_none() {
            format!("history.csv missing or unreadable: no {}", what)
        } else {
            format!("history.csv has no usable boundary columns: no {}", what)
        }
    } else if !missing.is_empty() {
        format!("history.csv missing in {}: no {}", missing.join(", "), what)
    } else {
        format!("no usable history.csv: no {}", what)
    }
}

/// Why no run has the bar events a figure of `what` needs.
fn no_events_reason(runs: &[Run], what: &str) -> String {
    if runs.iter().all(|r| r.events.is_none()) {
        if runs.len() == 1 {
            format!("events.csv missing or unreadable: no {}", what)
        } else {
            format!("no run has events.csv: no {}", what)
        }
    } else {
        format!(
            "no bar reached its critical strain (no damage event in events.csv): no {}",
            what
        )
    }
}

/// The rows of the damage events.
fn damage_idx(e: &Events) -> Vec<usize> {
    (0..e.len()).filter(|&k| !e.rupture[k]).collect()
}

// cumulative events and energy with the load on a second axis

/// The load of run `i` against time, for the right axis: grey for a single run, in the run's
/// colour and with its label in compare mode.
pub(crate) fn load_layer(ctx: &Ctx, i: usize, tu: &Unit, fu: &Unit) -> Option<Layer> {
    let run = &ctx.runs[i];
    let l = run.load.as_ref()?;
    let (label, c) = if ctx.compare() {
        (format!("{}: load", run.label), color(i))
    } else {
        ("load (right axis)".to_string(), RGBColor(90, 90, 90))
    };
    let pts = scaled(&l.time, &l.force, tu, fu);
    Some(Layer::time_line(label, pts, c).dashed().width(1))
}

/// The right axis of the loads of `runs` against time, from zero to `fmax` newtons (none when
/// no run has a load).
pub(crate) fn load_axis(ctx: &Ctx, runs: &[usize], tu: &Unit, fmax: f64) -> Option<Secondary> {
    let fu = si_unit(fmax, "N");
    let layers: Vec<Layer> = (runs.iter())
        .filter_map(|&i| load_layer(ctx, i, tu, &fu))
        .collect();
    (!layers.is_empty()).then(|| Secondary {
        y: Axis::of("load", &fu, from_zero(0.0, fmax * fu.factor)),
        layers,
    })
}

// AE analysis figures (ae/)

/// The clock of the AE figures over time. One run, or runs of one kind: their seconds in the
/// unit that suits them. A laboratory test beside a simulated one (their clocks 10³–10⁴ apart):
/// each one's time over its own end, `t_ref` (a run's duration or failure time, a test's last hit
/// or `--end-time`), so that both span 0 to 1.
pub(crate) struct TimeFrame {
    pub unit: Unit,
    normalised: bool,
}

impl TimeFrame {
    pub fn of(ctx: &Ctx) -> TimeFrame {
        let lab = ctx.runs.iter().filter(|r| r.laboratory).count();
        let normalised = lab > 0 && lab < ctx.runs.len();
        // a laboratory test alone has no history: the unit of its end
        let ends = ctx.runs.iter().filter_map(|r| r.t_ref);
        let unit = match time_unit(ctx.runs) {
            u if u.factor == 1.0 && lab == ctx.runs.len() => si_unit(ends.fold(0.0, f64::max), "s"),
            u => u,
        };
        TimeFrame { unit, normalised }
    }

    /// Whether each run's time is over its own end.
    pub fn normalised(&self) -> bool {
        self.normalised
    }

    /// The factor from the seconds of run `r` to the axis (NaN for a run with no end, which
    /// a normalised axis cannot place).
    pub fn factor(&self, r: &Run) -> f64 {
        match (self.normalised, r.t_ref) {
            (false, _) => self.unit.factor,
            (true, Some(t)) if t > 0.0 => 1.0 / t,
            _ => f64::NAN,
        }
    }

    /// The axis of `quantity` (a time) from 0 to `max`, in the axis's units.
    pub fn axis(&self, quantity: &str, max: f64) -> Axis {
        let range = 0.0..max.max(1e-300);
        if self.normalised {
            Axis::new(
                format!("normalised {quantity} (t / t_end of each test)"),
                range,
            )
        } else {
            Axis::of(quantity, &self.unit, range)
        }
    }

    /// The loads of `runs` on the right axis, on a clock of seconds only (a normalised one
    /// would put a run's load beside another test's hits).
    pub fn load_axis(&self, ctx: &Ctx, runs: &[usize], fmax: f64) -> Option<Secondary> {
        (!self.normalised && fmax > 0.0)
            .then(|| load_axis(ctx, runs, &self.unit, fmax))
            .flatten()
    }
}

/// The runs with an AE analysis (`ae/`).
pub(crate) fn ae_runs(ctx: &Ctx) -> Vec<usize> {
    (0..ctx.runs.len())
        .filter(|&i| ctx.runs[i].ae.is_some())
        .collect()
}

/// The source of each row of an `ae/` table ("all" without a `source` column).
fn sources(t: &Table) -> Vec<String> {
    t.text("source")
        .map(|s| s.to_vec())
        .unwrap_or_else(|| vec!["all".into(); t.rows])
}

/// Why the figure drawn from `file` has nothing to draw, for each run with an `ae/` folder: the
/// file is missing or unreadable (the problems of loading it say which), it holds only its header
/// (a run cut short before its first hit), or none of its rows can be drawn.
fn why_no_ae(ctx: &Ctx, file: AeFile) -> String {
    let (what, unusable) = match file {
        AeFile::Cumulative => ("cumulative-hits or hit-energy figure", "has no usable row"),
        AeFile::Bvalue => ("b-value figure", "has no window with a finite b-value"),
        AeFile::Hits => ("RA–AF figure", "has no hit with both ra and af_hz"),
    };
    why_no_ae_figure(ctx, file, what, unusable)
}

/// Why no figure `what` could be drawn from `ae/FILE` of any run (`unusable`: what a file with
/// rows lacked).
pub(crate) fn why_no_ae_figure(ctx: &Ctx, file: AeFile, what: &str, unusable: &str) -> String {
    let reasons: Vec<String> = ae_runs(ctx)
        .into_iter()
        .map(|i| {
            let run = &ctx.runs[i];
            let why = match run.ae.as_ref().and_then(|ae| ae.table(file)) {
                None => "missing or unreadable",
                Some(t) if t.rows == 0 => "has no rows",
                Some(_) => unusable,
            };
            format!("{}ae/{} {}", run_prefix(ctx, run), file.name(), why)
        })
        .collect();
    format!("{}: no {}", reasons.join("; "), what)
}

/// Distinct values of a text column, in order of first appearance.
pub(crate) fn distinct(v: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for s in v {
        if !out.contains(s) {
            out.push(s.clone());
        }
    }
    out
}

/// The unit `ae/ae_summary.json` gives the column `key` in (`"units"`), from the runs of `runs`
/// that say: one, or each distinct one in turn joined by " | " (a run in m/s² beside a test in
/// volts).
pub(crate) fn ae_unit(ctx: &Ctx, runs: &[usize], key: &str) -> Option<String> {
    let units: Vec<String> = distinct(
        &(runs.iter())
            .filter_map(|&i| {
                let summary = ctx.runs[i].ae.as_ref()?.summary.as_ref()?;
                summary.units.get(key).cloned()
            })
            .collect::<Vec<_>>(),
    );
    (!units.is_empty()).then(|| units.join(" | "))
}
