//! The figures of the paper, built from one or several runs.
//!
//! Each builder returns the figures it could draw, or the reason it drew none. In compare mode
//! (several runs) the series of each run get the run's colour and its label in the legend.

use crate::fig::*;
use crate::load::{AeData, AeFile, Events, Run};
use crate::plot::*;
use crate::table::Table;
use crate::ReportOptions;
use ldem_vtk::VtuMesh;
use plotters::prelude::*;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

type Series = Vec<(f64, f64)>;

/// A figure ready to render, with the text that goes with it in the report.
pub struct Built {
    pub stem: String,
    pub title: String,
    pub caption: String,
    pub fig: Fig,
}

impl Built {
    /// The figure `fig`, written as `stem`; the report shows it under the figure's title.
    pub(crate) fn new(stem: impl Into<String>, caption: String, fig: Fig) -> Self {
        Built {
            stem: stem.into(),
            title: fig.title.clone(),
            caption,
            fig,
        }
    }
}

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

fn run_color(ctx: &Ctx, i: usize) -> RGBColor {
    if ctx.compare() {
        color(i)
    } else {
        color(0)
    }
}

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

fn comp_name(c: char) -> &'static str {
    match c {
        'x' => "x",
        'y' => "y",
        _ => "z",
    }
}

// ---------------------------------------------------------------------------------------------
// load–displacement (3a)

pub fn load_displacement(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let curves: Vec<(usize, &crate::load::LoadCurve)> = ctx
        .runs
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.load.as_ref().map(|l| (i, l)))
        .collect();
    if curves.is_empty() {
        return Err(why_no_history(ctx.runs, "load–displacement figure"));
    }
    let fmax = curves
        .iter()
        .filter_map(|(_, c)| bounds(&c.force))
        .fold(0.0f64, |m, b| m.max(b.1.abs()).max(b.0.abs()));
    let dmax = curves
        .iter()
        .filter_map(|(_, c)| bounds(&c.disp))
        .fold(0.0f64, |m, b| m.max(b.1.abs()).max(b.0.abs()));
    let fu = si_unit(fmax, "N");
    let du = si_unit(dmax, "m");
    let mut layers = Vec::new();
    let mut marks = Vec::new();
    let (mut flo, mut fhi, mut dlo, mut dhi) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut caption_peaks = Vec::new();
    for (i, c) in &curves {
        let run = &ctx.runs[*i];
        let pts = scaled(&c.disp, &c.force, &du, &fu);
        if let Some(b) = bounds(pts.iter().map(|p| &p.0)) {
            dlo = dlo.min(b.0);
            dhi = dhi.max(b.1);
        }
        if let Some(b) = bounds(pts.iter().map(|p| &p.1)) {
            flo = flo.min(b.0);
            fhi = fhi.max(b.1);
        }
        let col = run_color(ctx, *i);
        let label = if ctx.compare() {
            run.label.clone()
        } else {
            format!(
                "{} '{}'",
                if c.platen { "platen" } else { "boundary" },
                c.channel
            )
        };
        layers.push(Layer::line(label, pts, col));
        if let Some(k) = c.peak() {
            let (pd, pf) = (c.disp[k], c.force[k]);
            let text = format!(
                "{}peak {} {} at {} {}",
                run_prefix(ctx, run),
                fmt_num(pf * fu.factor),
                fu.label,
                fmt_num(pd * du.factor),
                du.label
            );
            caption_peaks.push(format!(
                "{}peak {} at a displacement of {} (t = {})",
                run_prefix(ctx, run),
                fmt_si(pf, "N"),
                fmt_si(pd, "m"),
                fmt_si(c.time[k], "s")
            ));
            marks.push(Layer::Marker {
                label: Some(text),
                x: pd * du.factor,
                y: pf * fu.factor,
                color: col,
                size: 5,
            });
        }
    }
    layers.extend(marks);
    let first = curves[0].1;
    let comp = comp_name(first.component);
    let x_label = match &first.against {
        Some(g) => format!("gauge '{g}' ({})", du.label),
        None => format!(
            "displacement u{} of '{}' ({})",
            comp, first.channel, du.label
        ),
    };
    let mut panel = Panel::new(
        x_label,
        format!("load F{} ({})", comp, fu.label),
        from_zero(dlo, dhi),
        from_zero(flo, fhi),
    );
    panel.layers = layers;
    let (what, moved) = match (&first.against, first.platen) {
        (Some(_), true) => ("platen", "the gauge's reading".to_string()),
        (Some(_), false) => ("boundary", "the gauge's reading".to_string()),
        (None, true) => ("platen", "its displacement".to_string()),
        (None, false) => ("boundary", "the mean displacement of its nodes".to_string()),
    };
    let caption = format!(
        "Force that the loaded {what} '{}' applies along {} against {moved} along {} \
         (signs chosen so that both are positive; the loaded {what} is the one with the largest peak force{}). {}.",
        first.channel,
        comp,
        comp,
        if ctx.opts.channel.is_some() { ", or the channel asked for" } else { "" },
        caption_peaks.join("; ")
    );
    Ok(vec![Built::new(
        "load_displacement",
        caption,
        Fig::single("Load against displacement", panel),
    )])
}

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

// ---------------------------------------------------------------------------------------------
// energy balance (3b)

pub fn energy_balance(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let tu = time_unit(ctx.runs);
    let with: Vec<usize> = (0..ctx.runs.len())
        .filter(|&i| {
            ctx.runs[i]
                .history
                .as_ref()
                .is_some_and(|h| h.col("external_work_j").is_some())
        })
        .collect();
    if with.is_empty() {
        return Err(if ctx.runs.iter().any(|r| r.history.is_some()) {
            "history.csv has no energy columns: no energy-balance figure".into()
        } else {
            why_no_history(ctx.runs, "energy-balance figure")
        });
    }
    let names: [(&str, &str); 5] = [
        ("external_work_j", "external work W"),
        ("elastic_j", "elastic energy U"),
        ("kinetic_j", "kinetic energy K"),
        ("damping_j", "damping dissipation"),
        ("damage_j", "damage dissipation"),
    ];
    let colors = [BLACK, color(0), color(2), color(3), color(1)];
    // the unit from the largest value
    let mut emax: f64 = 0.0;
    let mut tmax: f64 = 0.0;
    for &i in &with {
        let h = ctx.runs[i].history.as_ref().unwrap();
        for (n, _) in names {
            if let Some(c) = h.col(n) {
                emax = emax.max(bounds(c).map(|b| b.1.abs().max(b.0.abs())).unwrap_or(0.0));
            }
        }
        tmax = tmax.max(h.col("time_s").and_then(bounds).map(|b| b.1).unwrap_or(0.0));
    }
    let eu = si_unit(emax, "J");
    let mut layers = Vec::new();
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    let mut notes = Vec::new();
    for &i in &with {
        let run = &ctx.runs[i];
        let h = run.history.as_ref().unwrap();
        let t = h.col("time_s").unwrap();
        let series = |n: &str| h.col(n).map(|c| scaled(t, c, &tu, &eu));
        let mut upd = |pts: &[(f64, f64)]| {
            if let Some(b) = bounds(pts.iter().map(|p| &p.1)) {
                lo = lo.min(b.0);
                hi = hi.max(b.1);
            }
        };
        if ctx.compare() {
            let c = color(i);
            for (n, lab, dashed) in [
                ("external_work_j", "external work", false),
                ("damage_j", "damage dissipation", true),
            ] {
                if let Some(pts) = series(n) {
                    upd(&pts);
                    let l = Layer::time_line(format!("{}: {}", run.label, lab), pts, c);
                    layers.push(if dashed { l.dashed() } else { l });
                }
            }
        } else {
            for (k, (n, lab)) in names.iter().enumerate() {
                if let Some(pts) = series(n) {
                    upd(&pts);
                    layers.push(Layer::time_line(*lab, pts, colors[k]));
                }
            }
            // closure error W - (K + U + Dd + Dg)
            let cols: Vec<Option<&[f64]>> = names.iter().map(|(n, _)| h.col(n)).collect();
            if cols.iter().all(|c| c.is_some()) {
                let c: Vec<&[f64]> = cols.into_iter().map(|c| c.unwrap()).collect();
                let pts: Vec<(f64, f64)> = (0..h.rows)
                    .map(|r| {
                        (
                            t[r] * tu.factor,
                            (c[0][r] - (c[1][r] + c[2][r] + c[3][r] + c[4][r])) * eu.factor,
                        )
                    })
                    .collect();
                upd(&pts);
                layers.push(
                    Layer::time_line("closure error W − (U+K+damping+damage)", pts, color(7))
                        .dashed(),
                );
            } else {
                notes.push("the closure error needs all five energy columns".to_string());
            }
        }
        if let Some(be) = run
            .summary
            .as_ref()
            .and_then(|s| s.pointer("/energy/balance_error"))
            .and_then(|v| v.as_f64())
        {
            notes.push(format!(
                "{}balance error |W − (K+U+D)| / max W = {:.2} %",
                run_prefix(ctx, run),
                be * 100.0
            ));
        }
    }
    let mut panel = Panel::new(
        format!("time ({})", tu.label),
        format!("energy ({})", eu.label),
        0.0..(tmax * tu.factor).max(1e-300),
        from_zero(lo, hi),
    );
    if panel.xr.end <= 0.0 {
        panel.xr = 0.0..1.0;
    }
    panel.layers = layers;
    let caption = format!(
        "Work of the boundaries and loads on the body against the energy stored (elastic, kinetic) and dissipated \
         (viscous damping, damage), over time{}.{}",
        if ctx.compare() { "; solid: external work, dashed: damage dissipation" } else { "; dashed grey: the closure error" },
        if notes.is_empty() { String::new() } else { format!(" {}.", notes.join("; ")) }
    );
    Ok(vec![Built::new(
        "energy_balance",
        caption,
        Fig::single("Energy balance", panel),
    )])
}

// ---------------------------------------------------------------------------------------------
// AE signals (4, 10, 15a)

pub fn ae_signals(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let tu = time_unit(ctx.runs);
    let mut panels_src: Vec<(usize, String)> = Vec::new(); // (run, column)
    for (i, r) in ctx.runs.iter().enumerate() {
        if let Some(s) = &r.sensors {
            for n in &s.names {
                if n != "time_s" {
                    panels_src.push((i, n.clone()));
                }
            }
        }
    }
    if panels_src.is_empty() {
        return Err(if ctx.runs.iter().any(|r| r.sensors.is_some()) {
            "sensors.csv has no sensor column: no AE-signal figure".into()
        } else if ctx.runs.len() == 1 {
            "sensors.csv missing or unreadable: no AE-signal figure".into()
        } else {
            "no run has sensors.csv: no AE-signal figure".into()
        });
    }
    let mut note = String::new();
    let max_panels = 6;
    if panels_src.len() > max_panels {
        if ctx.compare() {
            // one sensor per run: the first
            let mut seen = std::collections::HashSet::new();
            panels_src.retain(|(i, _)| seen.insert(*i));
            note = " Only the first sensor of each run is shown.".into();
        }
        if panels_src.len() > max_panels {
            note = format!(
                " Only the first {} of {} signals are shown.",
                max_panels,
                panels_src.len()
            );
            panels_src.truncate(max_panels);
        }
    }
    // amplitude per panel, and the global one
    let amp = |i: usize, n: &str| -> f64 {
        ctx.runs[i]
            .sensors
            .as_ref()
            .and_then(|s| s.col(n))
            .and_then(bounds)
            .map(|b| b.0.abs().max(b.1.abs()))
            .unwrap_or(0.0)
    };
    let amps: Vec<f64> = panels_src.iter().map(|(i, n)| amp(*i, n)).collect();
    let gmax = amps.iter().cloned().fold(0.0, f64::max);
    let au = pow10_unit(gmax, "m/s²");
    let tmax = panels_src
        .iter()
        .filter_map(|(i, _)| {
            ctx.runs[*i]
                .sensors
                .as_ref()
                .and_then(|s| s.col("time_s"))
                .and_then(bounds)
        })
        .fold(0.0f64, |m, b| m.max(b.1));
    let same_scale = ctx.compare();
    let mut panels = Vec::new();
    let np = panels_src.len();
    // short panels: the quantity goes into the panel title, the axis keeps only the unit
    let short = np > 2;
    for (k, (i, n)) in panels_src.iter().enumerate() {
        let s = ctx.runs[*i].sensors.as_ref().unwrap();
        let t = s.col("time_s").unwrap();
        let v = s.col(n).unwrap();
        let pts = scaled(t, v, &tu, &au);
        let a = if same_scale { gmax } else { amps[k] } * au.factor;
        let a = if a > 0.0 { a * 1.08 } else { 1.0 };
        let x_label = if k + 1 == np {
            format!("time ({})", tu.label)
        } else {
            String::new()
        };
        let y_label = if short {
            au.label.clone()
        } else {
            format!("acceleration ({})", au.label)
        };
        let mut p = Panel::new(x_label, y_label, 0.0..(tmax * tu.factor).max(1e-300), -a..a);
        let name = if ctx.compare() {
            format!("{} — sensor {}", ctx.runs[*i].label, n)
        } else {
            format!("sensor {}", n)
        };
        p.title = Some(if short {
            format!("{}: acceleration along its direction", name)
        } else {
            name
        });
        p.layers
            .push(Layer::time_line("", pts, run_color(ctx, *i)).width(1));
        panels.push(p);
    }
    let title = if same_scale {
        "AE signals (one vertical scale)"
    } else {
        "AE signals"
    }
    .to_string();
    let caption = format!(
        "Acceleration recorded by each virtual sensor along its direction, every time step (drawn as the minimum and \
         maximum of each pixel column, so every peak shows). {}{}",
        if same_scale {
            "All panels share one vertical scale, so that the runs can be compared."
        } else {
            "Each panel has its own vertical scale."
        },
        note
    );
    Ok(vec![Built::new(
        "ae_signals",
        caption,
        Fig::grid(title, panels, 1),
    )])
}

// ---------------------------------------------------------------------------------------------
// events: critical strain vs normalized time (5, 9a, 16)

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

fn damage_idx(e: &Events) -> Vec<usize> {
    (0..e.len()).filter(|&k| !e.rupture[k]).collect()
}

pub fn critical_strain_time(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let mut emax: f64 = 0.0;
    let mut tnmax: f64 = 1.0;
    let mut any = false;
    for r in ctx.runs {
        if let Some(e) = &r.events {
            for k in damage_idx(e) {
                if e.eps[k].is_finite() {
                    emax = emax.max(e.eps[k].abs());
                    any = true;
                }
                if e.t_norm[k].is_finite() {
                    tnmax = tnmax.max(e.t_norm[k]);
                }
            }
        }
    }
    if !any {
        return Err(no_events_reason(ctx.runs, "critical-strain figure"));
    }
    let su = pow10_unit(emax, "");
    let mut layers = Vec::new();
    let mut counts = Vec::new();
    let total: usize = ctx
        .runs
        .iter()
        .filter_map(|r| r.events.as_ref())
        .map(|e| e.len())
        .sum();
    let sz = if total > 20_000 { 1 } else { 2 };
    for (i, r) in ctx.runs.iter().enumerate() {
        let Some(e) = &r.events else { continue };
        let idx = damage_idx(e);
        let pt = |k: &usize| (e.t_norm[*k], e.eps[*k] * su.factor);
        if ctx.compare() {
            layers.push(Layer::points(
                format!("{} ({} bars)", r.label, idx.len()),
                idx.iter().map(pt).collect(),
                color(i),
                sz,
            ));
        } else {
            let of_type = |diagonal: bool| -> Vec<(f64, f64)> {
                idx.iter()
                    .filter(|k| e.diagonal[**k] == diagonal)
                    .map(pt)
                    .collect()
            };
            let (normal, diag) = (of_type(false), of_type(true));
            counts.push(format!(
                "{} normal and {} diagonal bars",
                normal.len(),
                diag.len()
            ));
            for (name, pts, c) in [("normal", normal, color(0)), ("diagonal", diag, color(3))] {
                if !pts.is_empty() {
                    layers.push(Layer::points(
                        format!("{} bars ({})", name, pts.len()),
                        pts,
                        c,
                        sz,
                    ));
                }
            }
        }
    }
    let ylab = if su.label.trim().is_empty() {
        "critical strain ε_p".to_string()
    } else {
        format!("critical strain ε_p ({})", su.label.trim())
    };
    let mut panel = Panel::new(
        "normalized time t/T",
        ylab,
        0.0..tnmax * 1.02,
        0.0..emax * su.factor * 1.08,
    );
    panel.layers = layers;
    let caption = format!(
        "Each point is one bar, at the normalized time t/T at which its strain reached its critical strain ε_p \
         (its damage event){}. Vertical lines of points are avalanches: many bars reaching ε_p at once.",
        if counts.is_empty() { String::new() } else { format!("; {}", counts.join(", ")) }
    );
    Ok(vec![Built::new(
        "critical_strain_time",
        caption,
        Fig::single("Critical strain against the time it was reached", panel),
    )])
}

// ---------------------------------------------------------------------------------------------
// geometry: specimen bounds and projections

/// (min, max) of the specimen along x, y, z: from a snapshot when there is one, else the events.
fn specimen_bounds(ctx: &mut Ctx, i: usize) -> Option<[(f64, f64); 3]> {
    let run = &ctx.runs[i];
    let snap = run.snapshots.last().map(|s| s.1.clone());
    if let Some(p) = snap {
        if let Some(b) = ctx.mesh(&p).ok().and_then(|m| bounds3(&m.points)) {
            return Some(b);
        }
    }
    bounds3(&ctx.runs[i].events.as_ref()?.pos)
}

/// (min, max) of the finite coordinates along x, y, z; None without a finite x.
fn bounds3(pts: &[[f64; 3]]) -> Option<[(f64, f64); 3]> {
    let mut b = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for q in pts {
        for a in 0..3 {
            if q[a].is_finite() {
                b[a].0 = b[a].0.min(q[a]);
                b[a].1 = b[a].1.max(q[a]);
            }
        }
    }
    (b[0].0 <= b[0].1).then_some(b)
}

/// Axes ordered by extent, longest first (ties keep x, y, z order).
fn axes_by_extent(b: &[(f64, f64); 3]) -> [usize; 3] {
    let mut ax = [0usize, 1, 2];
    ax.sort_by(|&a, &c| {
        let ea = b[a].1 - b[a].0;
        let ec = b[c].1 - b[c].0;
        ec.partial_cmp(&ea).unwrap_or(std::cmp::Ordering::Equal)
    });
    // near-ties (within 1 %) keep the natural order
    let e = |a: usize| b[a].1 - b[a].0;
    if (e(ax[0]) - e(ax[1])).abs() <= 0.01 * e(ax[0]) && ax[0] > ax[1] {
        ax.swap(0, 1);
    }
    if (e(ax[1]) - e(ax[2])).abs() <= 0.01 * e(ax[0]) && ax[1] > ax[2] {
        ax.swap(1, 2);
    }
    ax
}

const AXIS: [&str; 3] = ["x", "y", "z"];

/// A panel of the specimen `b` projected on axes `h` (horizontal) and `v`, one metre as long on
/// both, with `pad` (horizontal, vertical) of room around it.
fn projection_panel(b: &[(f64, f64); 3], h: usize, v: usize, lu: &Unit, pad: (f64, f64)) -> Panel {
    let f = lu.factor;
    let mut p = Panel::new(
        format!("{} ({})", AXIS[h], lu.label),
        format!("{} ({})", AXIS[v], lu.label),
        padded(b[h].0 * f, b[h].1 * f, pad.0),
        padded(b[v].0 * f, b[v].1 * f, pad.1),
    );
    p.equal_aspect = true;
    p
}

fn outline(b: &[(f64, f64); 3], h: usize, v: usize, f: f64) -> Layer {
    let (x0, x1, y0, y1) = (b[h].0 * f, b[h].1 * f, b[v].0 * f, b[v].1 * f);
    Layer::line(
        "",
        vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
        RGBColor(150, 150, 150),
    )
    .width(1)
}

/// The light silhouette of the undeformed specimen: its bars, as covered pixels.
fn silhouette(ctx: &mut Ctx, i: usize, h: usize, v: usize, f: f64) -> Option<Layer> {
    let p = ctx.runs[i].snapshots.last()?.1.clone();
    let m = ctx.mesh(&p).ok()?;
    let q = |k: u32| {
        let p = m.points[k as usize];
        (p[h] * f, p[v] * f)
    };
    let segs: Vec<[(f64, f64); 2]> = m.lines.iter().map(|l| [q(l[0]), q(l[1])]).collect();
    (!segs.is_empty()).then_some(Layer::Raster {
        label: None,
        segs,
        color: RGBColor(228, 228, 228),
    })
}

// ---------------------------------------------------------------------------------------------
// where and when bars reached eps_p (6, 9b-d) and one coordinate against time (15b)

pub fn damage_locations(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let mut out = Vec::new();
    let mut reasons = Vec::new();
    for i in 0..ctx.runs.len() {
        let Some(e) = ctx.runs[i].events.as_ref() else {
            reasons.push(format!("{}: events.csv missing", ctx.runs[i].label));
            continue;
        };
        let mut idx = damage_idx(e);
        if idx.is_empty() {
            reasons.push(format!("{}: no damage event", ctx.runs[i].label));
            continue;
        }
        idx.sort_by(|a, b| e.t_norm[*a].total_cmp(&e.t_norm[*b]));
        let pos: Vec<[f64; 3]> = idx.iter().map(|&k| e.pos[k]).collect();
        let tn: Vec<f64> = idx.iter().map(|&k| e.t_norm[k]).collect();
        let label = ctx.runs[i].label.clone();
        let Some(b) = specimen_bounds(ctx, i) else {
            continue;
        };
        let ax = axes_by_extent(&b);
        let ext = |a: usize| b[a].1 - b[a].0;
        let lu = si_unit(ext(ax[0]), "m");
        let f = lu.factor;
        let thin3 = ext(ax[2]) <= 1e-9 * ext(ax[0]).max(1e-300);
        let projections: Vec<(usize, usize)> = if thin3 {
            vec![(ax[0], ax[1])]
        } else {
            vec![(ax[0], ax[1]), (ax[0], ax[2])]
        };
        let mut panels = Vec::new();
        let mut weights = Vec::new();
        for &(h, v) in &projections {
            let pts: Vec<(f64, f64, f64)> = pos
                .iter()
                .zip(&tn)
                .map(|(p, t)| (p[h] * f, p[v] * f, t.clamp(0.0, 1.0)))
                .collect();
            let mut p = projection_panel(&b, h, v, &lu, (0.03, 0.06));
            p.title = Some(format!("{}–{} projection", AXIS[h], AXIS[v]));
            match silhouette(ctx, i, h, v, f) {
                Some(s) => p.layers.push(s),
                None => p.layers.push(outline(&b, h, v, f)),
            }
            p.layers.push(Layer::ColorPoints { pts, size: 2 });
            panels.push(p);
            weights.push(ext(v).max(0.3 * ext(h)).max(1e-300));
        }
        // stack when the long axis is horizontal in every panel and the panels are wide
        let wide = weights.iter().all(|w| *w <= ext(ax[0]) * 0.75);
        let (cols, row_weights) = if panels.len() == 1 || wide {
            (1, Some(weights.clone()))
        } else {
            (2, None)
        };
        let title = if ctx.compare() {
            format!("Where and when bars reached ε_p — {}", label)
        } else {
            "Where and when bars reached ε_p".into()
        };
        let stem = if ctx.compare() {
            format!("damage_locations_{}", i + 1)
        } else {
            "damage_locations".into()
        };
        let caption = format!(
            "Midpoints of the {} bars that reached their critical strain ε_p{}, in {}, coloured by the normalized time t/T \
             at which they reached it (later points drawn on top; in grey the undeformed lattice, when a snapshot exists).",
            idx.len(),
            if ctx.compare() { format!(" in run '{}'", label) } else { String::new() },
            projections.iter().map(|(h, v)| format!("the {}–{} plane", AXIS[*h], AXIS[*v])).collect::<Vec<_>>().join(" and ")
        );
        out.push(Built::new(
            stem,
            caption,
            Fig {
                row_weights,
                colorbar: Some("normalized time t/T".into()),
                ..Fig::grid(title, panels, cols)
            },
        ));
    }
    if out.is_empty() {
        return Err(if reasons.iter().all(|r| r.contains("missing")) {
            no_events_reason(ctx.runs, "damage-location figure")
        } else {
            format!("no damage-location figure: {}", reasons.join("; "))
        });
    }
    Ok(out)
}

pub fn damage_coordinate_time(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let mut layers = Vec::new();
    let mut cmin = f64::INFINITY;
    let mut cmax = f64::NEG_INFINITY;
    let mut tnmax: f64 = 1.0;
    let mut axis_name = None;
    let mut unit = None;
    for i in 0..ctx.runs.len() {
        let Some(b) = specimen_bounds(ctx, i) else {
            continue;
        };
        let Some(e) = ctx.runs[i].events.as_ref() else {
            continue;
        };
        if e.len() == 0 {
            continue;
        }
        let ax = axes_by_extent(&b)[0];
        let u = unit
            .get_or_insert_with(|| si_unit(b[ax].1 - b[ax].0, "m"))
            .clone();
        axis_name.get_or_insert(ax);
        let ax = *axis_name.as_ref().unwrap();
        cmin = cmin.min(b[ax].0 * u.factor);
        cmax = cmax.max(b[ax].1 * u.factor);
        let label = &ctx.runs[i].label;
        let of_kind = |rupture: bool| -> Vec<(f64, f64)> {
            (0..e.len())
                .filter(|&k| e.rupture[k] == rupture)
                .map(|k| (e.t_norm[k], e.pos[k][ax] * u.factor))
                .collect()
        };
        let (dmg, rup) = (of_kind(false), of_kind(true));
        for (k, _) in e.t_norm.iter().enumerate() {
            if e.t_norm[k].is_finite() {
                tnmax = tnmax.max(e.t_norm[k]);
            }
        }
        if ctx.compare() {
            let c = color(i);
            layers.push(Layer::points(
                format!("{}: damage ({})", label, dmg.len()),
                dmg,
                c,
                2,
            ));
            if !rup.is_empty() {
                layers.push(Layer::Points {
                    label: Some(format!("{}: rupture ({})", label, rup.len())),
                    pts: rup,
                    color: c,
                    size: 3,
                    filled: false,
                });
            }
        } else {
            layers.push(Layer::points(
                format!("damage: ε_p reached ({})", dmg.len()),
                dmg,
                color(0),
                2,
            ));
            if !rup.is_empty() {
                layers.push(Layer::points(
                    format!("rupture ({})", rup.len()),
                    rup,
                    BROKEN,
                    2,
                ));
            }
        }
    }
    let (Some(ax), Some(u)) = (axis_name, unit) else {
        return Err(no_events_reason(ctx.runs, "coordinate–time figure"));
    };
    let mut panel = Panel::new(
        "normalized time t/T",
        format!("{} of the bar midpoint ({})", AXIS[ax], u.label),
        0.0..tnmax * 1.02,
        padded(cmin, cmax, 0.03),
    );
    panel.layers = layers;
    let title = format!("Position along {} against normalized time", AXIS[ax]);
    let caption = format!(
        "The {} coordinate (the specimen's longest axis) of every bar event against its normalized time: \
         damage events (a bar reached ε_p) and ruptures (a bar broke); every rupture is drawn.",
        AXIS[ax]
    );
    Ok(vec![Built::new(
        "damage_coordinate_time",
        caption,
        Fig::single(title, panel),
    )])
}

// ---------------------------------------------------------------------------------------------
// damage state on the deformed specimen (7, 12, 14)

struct StateView {
    panel: Panel,
    counts: [usize; 3],
}

fn state_panel(
    mesh: &VtuMesh,
    b: &[(f64, f64); 3],
    h: usize,
    v: usize,
    mag: f64,
    lu: &Unit,
) -> Result<StateView, String> {
    let state = mesh
        .cell_field("state")
        .ok_or("snapshot has no cell data 'state'")?;
    let disp = mesh
        .point_field("displacement")
        .filter(|d| d.components == 3);
    let f = lu.factor;
    let pos = |k: usize| -> (f64, f64) {
        let p = mesh.points[k];
        let (dh, dv) = match disp {
            Some(d) => (d.values[3 * k + h], d.values[3 * k + v]),
            None => (0.0, 0.0),
        };
        ((p[h] + mag * dh) * f, (p[v] + mag * dv) * f)
    };
    let mut segs: [Vec<[(f64, f64); 2]>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for (c, l) in mesh.lines.iter().enumerate() {
        let s = state.values.get(c).copied().unwrap_or(0.0);
        let s = if s >= 1.5 {
            2
        } else if s >= 0.5 {
            1
        } else {
            0
        };
        segs[s].push([pos(l[0] as usize), pos(l[1] as usize)]);
    }
    let counts = [segs[0].len(), segs[1].len(), segs[2].len()];
    let mut p = projection_panel(b, h, v, lu, (0.05, 0.08));
    let [intact, damaged, broken] = segs;
    let il = Some(format!("intact ({})", counts[0]));
    if intact.len() > 20_000 {
        p.layers.push(Layer::Raster {
            label: il,
            segs: intact,
            color: INTACT,
        });
    } else {
        p.layers.push(Layer::Segments {
            label: il,
            segs: intact,
            color: INTACT,
            width: 1,
        });
    }
    p.layers.push(Layer::Segments {
        label: Some(format!("damaged ({})", counts[1])),
        segs: damaged,
        color: DAMAGED,
        width: 1,
    });
    p.layers.push(Layer::Segments {
        label: Some(format!("broken ({})", counts[2])),
        segs: broken,
        color: BROKEN,
        width: 2,
    });
    Ok(StateView { panel: p, counts })
}

/// Panels per row that draw `n` specimens of extent `eh` × `ev` at the largest scale.
fn best_cols(n: usize, eh: f64, ev: f64, (w, h): (u32, u32)) -> usize {
    let (w, h) = (w as f64, h as f64 - 40.0);
    let mut best = (1, 0.0);
    for c in 1..=n.max(1) {
        let rows = n.div_ceil(c) as f64;
        let pw = w / c as f64 - 120.0;
        let ph = h / rows - 85.0;
        let scale = (pw / eh.max(1e-300)).min(ph / ev.max(1e-300));
        if scale > best.1 * 1.05 {
            best = (c, scale);
        }
    }
    best.0
}

fn max_disp(mesh: &VtuMesh) -> f64 {
    match mesh
        .point_field("displacement")
        .filter(|d| d.components == 3)
    {
        Some(d) => d
            .values
            .chunks_exact(3)
            .map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max),
        None => 0.0,
    }
}

fn snapshot_time_label(run: &Run, t: f64) -> String {
    match run.t_ref {
        Some(tr) if tr > 0.0 => format!("t = {} (t/T = {:.2})", fmt_si(t, "s"), t / tr),
        _ => format!("t = {}", fmt_si(t, "s")),
    }
}

pub fn damage_state(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let mut out = Vec::new();
    let mut reasons = Vec::new();
    // final state of every run: one panel per run
    let mut finals = Vec::new();
    let mut caption_bits = Vec::new();
    for i in 0..ctx.runs.len() {
        let Some((t, path)) = ctx.runs[i].snapshots.last().cloned() else {
            reasons.push(format!("{}: no snapshot", ctx.runs[i].label));
            continue;
        };
        let mesh = match ctx.mesh(&path) {
            Ok(m) => m,
            Err(e) => {
                reasons.push(e);
                continue;
            }
        };
        let Some(b) = specimen_bounds(ctx, i) else {
            continue;
        };
        let ax = axes_by_extent(&b);
        let size = b[ax[0]].1 - b[ax[0]].0;
        let mag = magnification(max_disp(&mesh), size);
        let lu = si_unit(size, "m");
        match state_panel(&mesh, &b, ax[0], ax[1], mag, &lu) {
            Ok(mut sv) => {
                let run = &ctx.runs[i];
                sv.panel.title = Some(if ctx.compare() {
                    format!(
                        "{}: {}, deformation ×{}",
                        run.label,
                        snapshot_time_label(run, t),
                        fmt_num(mag)
                    )
                } else {
                    snapshot_time_label(run, t)
                });
                caption_bits.push(format!(
                    "{}{} intact, {} damaged and {} broken bars at {}, displacements magnified ×{}",
                    run_prefix(ctx, run),
                    sv.counts[0],
                    sv.counts[1],
                    sv.counts[2],
                    snapshot_time_label(run, t),
                    fmt_num(mag)
                ));
                finals.push((i, sv, b, ax, mag, lu));
            }
            Err(e) => reasons.push(format!("{}: {}", path.display(), e)),
        }
    }
    if finals.is_empty() {
        return Err(format!("no damage-state figure: {}", reasons.join("; ")));
    }
    for r in &reasons {
        ctx.problems.push(format!("damage state: {}", r));
    }
    let n = finals.len();
    let eh = finals
        .iter()
        .map(|f| f.2[f.3[0]].1 - f.2[f.3[0]].0)
        .fold(0.0, f64::max);
    let ev = finals
        .iter()
        .map(|f| f.2[f.3[1]].1 - f.2[f.3[1]].0)
        .fold(0.0, f64::max);
    let cols = best_cols(n, eh, ev, (ctx.opts.width, ctx.opts.height));
    let title = if ctx.compare() {
        "Final damage state".to_string()
    } else {
        format!(
            "Damage state at the end of the run (deformation ×{})",
            fmt_num(finals[0].4)
        )
    };
    let panels: Vec<Panel> = finals.iter().map(|f| f.1.panel.clone()).collect();
    out.push(Built::new(
        "damage_state_final",
        format!(
            "Damaged (orange) and broken (red) bars on the deformed specimen, intact ones light grey, projected on the \
             plane of its two longest axes. {}.",
            caption_bits.join("; ")
        ),
        Fig::grid(title, panels, cols),
    ));

    // the sequence (single run only)
    if !ctx.compare() {
        let (i, _, b, ax, mag, lu) = &finals[0];
        let snaps: Vec<(f64, PathBuf)> = ctx.runs[*i]
            .snapshots
            .iter()
            .filter(|s| s.0 > 0.0)
            .cloned()
            .collect();
        let k = ctx.opts.snapshot_panels.max(2).min(snaps.len());
        if k >= 2 {
            let mut panels = Vec::new();
            let mut times = Vec::new();
            for j in 0..k {
                let idx = ((j + 1) * snaps.len()).div_ceil(k) - 1;
                let (t, p) = &snaps[idx.min(snaps.len() - 1)];
                let mesh = match ctx.mesh(p) {
                    Ok(m) => m,
                    Err(e) => {
                        ctx.problems.push(format!("damage sequence: {}", e));
                        continue;
                    }
                };
                if let Ok(mut sv) = state_panel(&mesh, b, ax[0], ax[1], *mag, lu) {
                    sv.panel.title = Some(snapshot_time_label(&ctx.runs[*i], *t));
                    times.push(fmt_si(*t, "s"));
                    panels.push(sv.panel);
                }
            }
            if panels.len() >= 2 {
                let title = format!("Damage growth (deformation ×{})", fmt_num(*mag));
                let n = panels.len();
                let cols = best_cols(
                    n,
                    b[ax[0]].1 - b[ax[0]].0,
                    b[ax[1]].1 - b[ax[1]].0,
                    (ctx.opts.width, ctx.opts.height),
                );
                out.push(Built::new(
                    "damage_state_sequence",
                    format!(
                        "The damage state at {} snapshots ({}), on the deformed specimen with displacements magnified ×{}: \
                         damaged bars orange, broken bars red, intact bars light grey.",
                        n,
                        times.join(", "),
                        fmt_num(*mag)
                    ),
                    Fig::grid(title, panels, cols),
                ));
            }
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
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

/// The right axis of the loads, from zero to `fmax` newtons.
pub(crate) fn load_axis(fu: &Unit, fmax: f64, layers: Vec<Layer>) -> Secondary {
    Secondary {
        y_label: format!("load ({})", fu.label),
        yr: from_zero(0.0, fmax * fu.factor),
        layers,
    }
}

pub fn events_cumulative(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    if ctx
        .runs
        .iter()
        .all(|r| r.events.as_ref().is_none_or(|e| e.len() == 0))
    {
        return Err(if ctx.runs.iter().all(|r| r.events.is_none()) {
            no_events_reason(ctx.runs, "cumulative-events figure")
        } else {
            "events.csv has no event: no cumulative-events figure".into()
        });
    }
    let tu = time_unit(ctx.runs);
    let fmax = ctx
        .runs
        .iter()
        .filter_map(|r| r.load.as_ref())
        .filter_map(|l| bounds(&l.force))
        .fold(0.0f64, |m, b| m.max(b.1));
    let fu = si_unit(fmax, "N");
    let mut tmax: f64 = 0.0;
    let mut nmax: f64 = 0.0;
    let mut emax: f64 = 0.0;
    let mut count_layers = Vec::new();
    let mut energy_layers = Vec::new();
    let mut load_layers = Vec::new();
    let mut energy_series: Vec<(String, Series, RGBColor, bool)> = Vec::new();
    for (i, r) in ctx.runs.iter().enumerate() {
        let Some(e) = &r.events else { continue };
        let mut order: Vec<usize> = (0..e.len()).filter(|&k| e.time[k].is_finite()).collect();
        order.sort_by(|a, b| e.time[*a].total_cmp(&e.time[*b]));
        tmax = tmax.max(order.last().map(|&k| e.time[k]).unwrap_or(0.0));
        if let Some(l) = &r.load {
            tmax = tmax.max(bounds(&l.time).map(|b| b.1).unwrap_or(0.0));
        }
        for (kind_rupture, name, c_single, dashed) in [
            (false, "damage events", color(0), false),
            (true, "ruptures", BROKEN, false),
        ] {
            let mut n = 0.0;
            let mut en = 0.0;
            let mut cnt = vec![(0.0, 0.0)];
            let mut ene = vec![(0.0, 0.0)];
            for &k in &order {
                if e.rupture[k] != kind_rupture {
                    continue;
                }
                n += 1.0;
                if e.energy[k].is_finite() {
                    en += e.energy[k];
                }
                cnt.push((e.time[k], n));
                ene.push((e.time[k], en));
            }
            nmax = nmax.max(n);
            emax = emax.max(en);
            let (label, c) = if ctx.compare() {
                (format!("{}: {}", r.label, name), color(i))
            } else {
                (name.to_string(), c_single)
            };
            let cnt: Vec<(f64, f64)> = cnt.into_iter().map(|(t, v)| (t * tu.factor, v)).collect();
            let dashed = dashed || (ctx.compare() && !kind_rupture);
            let l = Layer::time_line(label.clone(), cnt, c);
            count_layers.push(if dashed { l.dashed() } else { l });
            energy_series.push((label, ene, c, dashed));
        }
        // in compare mode the loads are in the load–displacement figure: keep this one readable
        if !ctx.compare() {
            load_layers.extend(load_layer(ctx, i, &tu, &fu));
        }
    }
    let eu = si_unit(emax, "J");
    for (label, pts, c, dashed) in energy_series {
        let pts: Vec<(f64, f64)> = pts
            .into_iter()
            .map(|(t, v)| (t * tu.factor, v * eu.factor))
            .collect();
        let l = Layer::time_line(label, pts, c);
        energy_layers.push(if dashed { l.dashed() } else { l });
    }
    let xr = 0.0..(tmax * tu.factor).max(1e-300);
    let sec = |layers: Vec<Layer>| (!layers.is_empty()).then(|| load_axis(&fu, fmax, layers));
    let mut top = Panel::new(
        format!("time ({})", tu.label),
        "cumulative number of events",
        xr.clone(),
        from_zero(0.0, nmax),
    );
    top.layers = count_layers;
    top.secondary = sec(load_layers.clone());
    top.title = Some("Events".into());
    let mut bottom = Panel::new(
        format!("time ({})", tu.label),
        format!("cumulative energy ({})", eu.label),
        xr,
        from_zero(0.0, emax * eu.factor),
    );
    bottom.layers = energy_layers;
    bottom.secondary = sec(load_layers);
    bottom.title = Some("Energy of the events".into());
    let caption = format!(
        "Top: the cumulative number of damage events (a bar reached ε_p) and ruptures (a bar broke). Bottom: their \
         cumulative energy: for damage events the elastic energy stored in the bar at that moment, for ruptures the \
         energy the bar dissipated. {}",
        if ctx.compare() {
            "Dashed: damage events, solid: ruptures, one colour per run."
        } else {
            "The load on the loaded boundary is on the right axis (dashed)."
        }
    );
    Ok(vec![Built::new(
        "events_cumulative",
        caption,
        Fig::grid(
            "Cumulative bar events and their energy",
            vec![top, bottom],
            1,
        ),
    )])
}

// ---------------------------------------------------------------------------------------------
// AE analysis figures (ae/)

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

/// The unit `ae/ae_summary.json` gives the column `key` in (`"units"`), from the first of `runs`
/// that says.
pub(crate) fn ae_unit(ctx: &Ctx, runs: &[usize], key: &str) -> Option<String> {
    runs.iter().find_map(|&i| {
        let summary = ctx.runs[i].ae.as_ref()?.summary.as_ref()?;
        summary
            .pointer(&format!("/units/{key}"))?
            .as_str()
            .map(String::from)
    })
}

/// `ae_cumulative_hits` and `ae_cumulative_energy`: the cumulative count of the hits of each
/// source over time, and the log10 of the sensors' cumulative hit energy (the catalogue's, in
/// J, is another quantity and left out), each with the load on the right axis. The energy is on
/// a log scale because the split of a specimen holds nearly all of it (10⁸–10¹⁰ times what came
/// before on the Brazilian disk), and it follows the sources where a saturated count does not
/// (docs/user-guide.md, "Read the hits' energy, not their count").
pub fn ae_cumulative(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let runs = ae_runs(ctx);
    let tu = time_unit(ctx.runs);
    let (mut counts, mut energies) = (Vec::new(), Vec::new());
    let (mut tmax, mut nmax, mut fmax) = (0.0f64, 0.0f64, 0.0f64);
    let (mut elo, mut ehi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut k = 0;
    for &i in &runs {
        let r = &ctx.runs[i];
        let Some(c) = r.ae.as_ref().unwrap().cumulative.as_ref() else {
            continue;
        };
        let (Some(t), Some(n)) = (c.col("time_s"), c.col("cumulative_hits")) else {
            continue;
        };
        let energy = c.col("cumulative_energy");
        let src = sources(c);
        for s in distinct(&src) {
            let mut rows: Vec<usize> = (0..c.rows).filter(|&j| src[j] == s).collect();
            rows.sort_by(|&a, &b| t[a].total_cmp(&t[b]));
            let pts: Vec<(f64, f64)> = rows.iter().map(|&j| (t[j] * tu.factor, n[j])).collect();
            if let Some(&j) = rows.last() {
                tmax = tmax.max(t[j]);
            }
            nmax = nmax.max(bounds(pts.iter().map(|p| &p.1)).map(|b| b.1).unwrap_or(0.0));
            let label = format!("{}{}", run_prefix(ctx, r), s);
            if let Some(e) = energy.filter(|_| s != "catalogue") {
                let logs: Vec<(f64, f64)> = (rows.iter())
                    .filter(|&&j| e[j] > 0.0 && e[j].is_finite())
                    .map(|&j| (t[j] * tu.factor, e[j].log10()))
                    .collect();
                if let Some(b) = bounds(logs.iter().map(|p| &p.1)) {
                    (elo, ehi) = (elo.min(b.0), ehi.max(b.1));
                    energies.push(Layer::time_line(label.clone(), logs, color(k)));
                }
            }
            counts.push(Layer::time_line(label, pts, color(k)));
            k += 1;
        }
        if let Some(l) = &r.load {
            fmax = fmax.max(bounds(&l.force).map(|b| b.1).unwrap_or(0.0));
        }
    }
    if counts.is_empty() {
        return Err(why_no_ae(ctx, AeFile::Cumulative));
    }
    let fu = si_unit(fmax, "N");
    let with_load = |mut p: Panel| {
        let load_layers: Vec<Layer> = (runs.iter())
            .filter_map(|&i| load_layer(ctx, i, &tu, &fu))
            .collect();
        if !load_layers.is_empty() && fmax > 0.0 {
            p.secondary = Some(load_axis(&fu, fmax, load_layers));
        }
        p
    };
    let xr = 0.0..(tmax * tu.factor).max(1e-300);
    let time = format!("time ({})", tu.label);
    let mut p = Panel::new(&time, "cumulative hits", xr.clone(), from_zero(0.0, nmax));
    p.layers = counts;
    let mut out = vec![Built::new(
        "ae_cumulative_hits",
        "Cumulative number of AE hits of each source (a sensor, or the bar-event catalogue) over time, from \
         ae/cumulative.csv, with the load on the right axis."
            .into(),
        Fig::single("Cumulative AE hits", with_load(p)),
    )];
    if !energies.is_empty() {
        let unit = ae_unit(ctx, &runs, "cumulative_energy").unwrap_or_else(|| "energy unit".into());
        let pad = 0.05 * (ehi - elo).max(1.0);
        let mut p = Panel::new(
            time,
            format!("log10 of the cumulative hit energy ({unit})"),
            xr,
            (elo - pad)..(ehi + pad),
        );
        p.layers = energies;
        out.push(Built::new(
            "ae_cumulative_energy",
            "The log10 of each sensor's cumulative hit energy over time, from ae/cumulative.csv, \
             with the load on the right axis. Read activity here rather than in the hit count: \
             under a continuous emission the count follows the acquisition's timing (at most one \
             hit per HDT + HLT), the energy the sources."
                .into(),
            Fig::single("Cumulative AE hit energy", with_load(p)),
        ));
    }
    Ok(out)
}

pub fn ae_bvalue(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let tu = time_unit(ctx.runs);
    let mut layers = Vec::new();
    let (mut tmax, mut blo, mut bhi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    let mut k = 0;
    for &i in &ae_runs(ctx) {
        let r = &ctx.runs[i];
        let Some(c) = r.ae.as_ref().unwrap().bvalue.as_ref() else {
            continue;
        };
        let (Some(t), Some(b)) = (c.col("window_end_time_s"), c.col("b")) else {
            continue;
        };
        let sig = c.col("sigma");
        let src = sources(c);
        for s in distinct(&src) {
            let mut pts: Vec<(f64, f64, f64)> = (0..c.rows)
                .filter(|&j| src[j] == s && b[j].is_finite() && t[j].is_finite())
                .map(|j| {
                    (
                        t[j] * tu.factor,
                        b[j],
                        sig.map(|x| x[j]).unwrap_or(f64::NAN),
                    )
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            for p in &pts {
                tmax = tmax.max(p.0);
                let s = if p.2.is_finite() { p.2 } else { 0.0 };
                blo = blo.min(p.1 - s);
                bhi = bhi.max(p.1 + s);
            }
            let c = color(k);
            k += 1;
            let label = format!("{}{}", run_prefix(ctx, r), s);
            layers.push(Layer::line("", pts.iter().map(|p| (p.0, p.1)).collect(), c).width(1));
            let many = pts.len() > 300;
            if many {
                layers.push(Layer::points(
                    label,
                    pts.iter().map(|p| (p.0, p.1)).collect(),
                    c,
                    2,
                ));
            } else {
                layers.push(Layer::ErrorBars {
                    label: Some(label),
                    pts,
                    color: c,
                });
            }
        }
    }
    if layers.is_empty() {
        return Err(why_no_ae(ctx, AeFile::Bvalue));
    }
    let mut p = Panel::new(
        format!("end of the window ({})", tu.label),
        "b-value",
        0.0..tmax.max(1e-300) * 1.03,
        padded(blo.min(bhi), bhi, 0.08),
    );
    p.layers = layers;
    Ok(vec![Built::new(
        "ae_bvalue",
        "The b-value of the hits in a sliding window, at the end time of each window, with its uncertainty σ as \
         error bars (ae/bvalue_time.csv). A falling b-value means that larger events take a growing share: \
         damage localising into a macro-crack."
            .into(),
        Fig::single("b-value over time", p),
    )])
}

/// The slope k of the RA–AF dividing line AF = k·RA (AF in Hz, RA in s per signal unit).
fn ra_af_slope(
    ae: &AeData,
    ra: &[f64],
    af: &[f64],
    class: Option<&[String]>,
) -> Option<(f64, &'static str)> {
    fn find(v: &serde_json::Value) -> Option<f64> {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let kl = k.to_ascii_lowercase();
                    if kl.contains("slope") || kl.contains("af_ra") || kl.contains("ra_af_ratio") {
                        if let Some(f) = x.as_f64() {
                            return Some(f);
                        }
                    }
                }
                m.values().find_map(find)
            }
            _ => None,
        }
    }
    if let Some(k) = ae.summary.as_ref().and_then(find) {
        if k > 0.0 {
            return Some((k, "ae/ae_summary.json"));
        }
    }
    // from the classes: between the largest AF/RA of one class and the smallest of the other
    let class = class?;
    let names = distinct(class);
    if names.len() != 2 {
        return None;
    }
    let ratio = |name: &str| -> Vec<f64> {
        (0..ra.len())
            .filter(|&j| class[j] == name && ra[j] > 0.0 && af[j].is_finite())
            .map(|j| af[j] / ra[j])
            .collect()
    };
    let a = ratio(&names[0]);
    let b = ratio(&names[1]);
    let (amin, amax) = bounds(&a)?;
    let (bmin, bmax) = bounds(&b)?;
    let k = if amin >= bmax {
        (amin * bmax).sqrt()
    } else if bmin >= amax {
        (bmin * amax).sqrt()
    } else {
        return None;
    };
    (k > 0.0).then_some((k, "the classes of ae/hits.csv"))
}

pub fn ae_ra_af(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let mut sets: Vec<(String, Series, RGBColor)> = Vec::new();
    let (mut ramax, mut afmax) = (0.0f64, 0.0f64);
    let mut slope = None;
    let mut k = 0;
    for &i in &ae_runs(ctx) {
        let r = &ctx.runs[i];
        let ae = r.ae.as_ref().unwrap();
        let Some(h) = ae.hits.as_ref() else { continue };
        let (Some(ra), Some(af)) = (h.col("ra"), h.col("af_hz")) else {
            continue;
        };
        let class = h.text("class");
        if slope.is_none() {
            slope = ra_af_slope(ae, ra, af, class);
        }
        let groups: Vec<String> = match class {
            Some(c) if !ctx.compare() => distinct(c),
            _ => vec![String::new()],
        };
        for g in groups {
            let pts: Vec<(f64, f64)> = (0..h.rows)
                .filter(|&j| g.is_empty() || class.is_some_and(|c| c[j] == g))
                .filter(|&j| ra[j].is_finite() && af[j].is_finite())
                .map(|j| (ra[j], af[j]))
                .collect();
            for p in &pts {
                ramax = ramax.max(p.0);
                afmax = afmax.max(p.1);
            }
            let label = if ctx.compare() {
                format!("{} ({} hits)", r.label, pts.len())
            } else {
                format!(
                    "{} ({} hits)",
                    if g.is_empty() { "hits" } else { &g },
                    pts.len()
                )
            };
            let c = if ctx.compare() {
                color(i)
            } else if g.to_ascii_lowercase().contains("shear") {
                color(1)
            } else if g.to_ascii_lowercase().contains("tens") {
                color(0)
            } else {
                color(k + 2)
            };
            k += 1;
            sets.push((label, pts, c));
        }
    }
    if sets.iter().all(|s| s.1.is_empty()) {
        return Err(why_no_ae(ctx, AeFile::Hits));
    }
    let rau = pow10_unit(ramax, "s/unit");
    let afu = si_unit(afmax, "Hz");
    let xr = from_zero(0.0, ramax * rau.factor);
    let yr = from_zero(0.0, afmax * afu.factor);
    let mut p = Panel::new(
        format!("RA = rise time / amplitude ({})", rau.label),
        format!("AF = counts / duration ({})", afu.label),
        xr.clone(),
        yr.clone(),
    );
    for (label, pts, c) in sets {
        let pts = pts
            .into_iter()
            .map(|(a, b)| (a * rau.factor, b * afu.factor))
            .collect();
        p.layers.push(Layer::points(label, pts, c, 3));
    }
    let mut slope_text =
        "No dividing line: neither ae/ae_summary.json nor the classes give its slope.".to_string();
    if let Some((s, from)) = slope {
        // AF[Hz] = s * RA[s/unit]  →  in display units
        let kd = s * afu.factor / rau.factor;
        let x_end = xr.end.min(if kd > 0.0 { yr.end / kd } else { xr.end });
        p.layers.push(
            Layer::line(
                format!("dividing line AF = k·RA, k = {}", fmt_num(s)),
                vec![(0.0, 0.0), (x_end, kd * x_end)],
                BLACK,
            )
            .dashed(),
        );
        slope_text = format!(
            "The dashed line AF = k·RA with k = {} Hz per (s/unit), from {}, divides tensile cracks (above: high AF, low RA) \
             from shear cracks (below).",
            fmt_num(s),
            from
        );
    }
    Ok(vec![Built::new(
        "ae_ra_af",
        format!(
            "Average frequency (AF) against rise angle (RA) of every AE hit (ae/hits.csv). {}",
            slope_text
        ),
        Fig::single("RA–AF crack classification", p),
    )])
}
