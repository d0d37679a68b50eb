//! The load against displacement of each loaded channel (the paper's Fig. 3a) and the energy
//! balance (Fig. 3b).

use super::*;
use crate::load::LoadCurve;

/// The load against displacement (or against a gauge) of each run.
pub fn load_displacement(ctx: &mut Ctx) -> Built {
    let curves: Vec<(usize, &LoadCurve)> = (ctx.runs.iter().enumerate())
        .filter_map(|(i, r)| r.load.as_ref().map(|l| (i, l)))
        .collect();
    if curves.is_empty() {
        return Err(why_no_history(ctx.runs, "load–displacement figure"));
    }
    let fmax = (curves.iter()).fold(0.0f64, |m, c| m.max(max_abs(&c.1.force)));
    let dmax = (curves.iter()).fold(0.0f64, |m, c| m.max(max_abs(&c.1.disp)));
    let (fu, du) = (si_unit(fmax, "N"), si_unit(dmax, "m"));
    let mut layers = Vec::new();
    let (mut marks, mut peaks) = (Vec::new(), Vec::new());
    for &(i, c) in &curves {
        let pts = scaled(&c.disp, &c.force, &du, &fu);
        layers.push(Layer::line(curve_label(ctx, i, c), pts, run_color(ctx, i)));
        if let Some((mark, peak)) = peak_mark(ctx, i, c, &du, &fu) {
            marks.push(mark);
            peaks.push(peak);
        }
    }
    let (ex, ey) = lines_extent(&layers);
    layers.extend(marks);
    let first = curves[0].1;
    let comp = comp_name(first.component);
    let x = match &first.against {
        Some(g) => format!("gauge '{g}'"),
        None => format!("displacement u{} of '{}'", comp, first.channel),
    };
    let panel = Panel::new(
        Axis::of(&x, &du, ex.range_from_zero()),
        Axis::of(&format!("load F{comp}"), &fu, ey.range_from_zero()),
    );
    Ok(vec![Figure::single(
        "load_displacement",
        "Load against displacement",
        load_caption(ctx, first, &peaks),
        panel.with(layers),
    )])
}

/// The legend entry of a run's curve: the run in a comparison, else the loaded channel.
fn curve_label(ctx: &Ctx, i: usize, c: &LoadCurve) -> String {
    if ctx.compare() {
        ctx.runs[i].label.clone()
    } else {
        let what = if c.platen { "platen" } else { "boundary" };
        format!("{} '{}'", what, c.channel)
    }
}

/// The peak of run `i`'s curve `c` as a marker stated in the legend, and as the caption says it.
fn peak_mark(ctx: &Ctx, i: usize, c: &LoadCurve, du: &Unit, fu: &Unit) -> Option<(Layer, String)> {
    let k = c.peak()?;
    let prefix = run_prefix(ctx, &ctx.runs[i]);
    let (pd, pf) = (c.disp[k], c.force[k]);
    let text = format!(
        "{prefix}peak {} {} at {} {}",
        fmt_num(pf * fu.factor),
        fu.label,
        fmt_num(pd * du.factor),
        du.label
    );
    let caption = format!(
        "{prefix}peak {} at a displacement of {} (t = {})",
        fmt_si(pf, "N"),
        fmt_si(pd, "m"),
        fmt_si(c.time[k], "s")
    );
    let mark = Layer::Marker {
        label: Some(text),
        x: pd * du.factor,
        y: pf * fu.factor,
        color: run_color(ctx, i),
        size: 5,
    };
    Some((mark, caption))
}

/// What the load–displacement figure shows, with the runs' `peaks`.
fn load_caption(ctx: &Ctx, first: &LoadCurve, peaks: &[String]) -> String {
    let (what, moved) = match (&first.against, first.platen) {
        (Some(_), true) => ("platen", "the gauge's reading"),
        (Some(_), false) => ("boundary", "the gauge's reading"),
        (None, true) => ("platen", "its displacement"),
        (None, false) => ("boundary", "the mean displacement of its nodes"),
    };
    let comp = comp_name(first.component);
    format!(
        "Force that the loaded {what} '{}' applies along {comp} against {moved} along {comp} \
         (signs chosen so that both are positive; the loaded {what} is the one with the largest peak force{}). {}.",
        first.channel,
        if ctx.opts.channel.is_some() { ", or the channel asked for" } else { "" },
        peaks.join("; ")
    )
}

/// The energy terms against time and the balance error.
pub fn energy_balance(ctx: &mut Ctx) -> Built {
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
    let (emax, tmax) = energy_extent(ctx, &with);
    let eu = si_unit(emax, "J");
    let mut layers = Vec::new();
    let mut notes = Vec::new();
    for &i in &with {
        let run = &ctx.runs[i];
        if ctx.compare() {
            layers.extend(compared_energy_layers(run, color(i), &tu, &eu));
        } else {
            let h = run.history.as_ref().unwrap();
            layers.extend(energy_layers(h, &tu, &eu, &mut notes));
        }
        notes.extend(balance_note(ctx, run));
    }
    // the energy axis from zero to the extremes of every line
    let energy = Axis::of("energy", &eu, lines_extent(&layers).1.range_from_zero());
    let panel = Panel::new(Axis::time(&tu, tmax), energy).with(layers);
    let caption = format!(
        "Work of the boundaries and loads on the body against the energy stored (elastic, kinetic) and dissipated \
         (viscous damping, damage), over time{}.{}",
        if ctx.compare() { "; solid: external work, dashed: damage dissipation" } else { "; dashed grey: the closure error" },
        if notes.is_empty() { String::new() } else { format!(" {}.", notes.join("; ")) }
    );
    Ok(vec![Figure::single(
        "energy_balance",
        "Energy balance",
        caption,
        panel,
    )])
}

/// The balance error of a run's `summary.json`, as the caption states it.
fn balance_note(ctx: &Ctx, run: &Run) -> Option<String> {
    let be = (run.summary.as_ref())
        .and_then(|s| s.pointer("/energy/balance_error"))
        .and_then(|v| v.as_f64())?;
    Some(format!(
        "{}balance error |W − (K+U+D)| / max W = {:.2} %",
        run_prefix(ctx, run),
        be * 100.0
    ))
}

/// The energy columns of `history.csv` and their labels.
const ENERGY_TERMS: [(&str, &str); 5] = [
    ("external_work_j", "external work W"),
    ("elastic_j", "elastic energy U"),
    ("kinetic_j", "kinetic energy K"),
    ("damping_j", "damping dissipation"),
    ("damage_j", "damage dissipation"),
];

/// The largest energy (for the unit) and the latest time of the runs `with`.
fn energy_extent(ctx: &Ctx, with: &[usize]) -> (f64, f64) {
    let mut emax: f64 = 0.0;
    let mut tmax: f64 = 0.0;
    for &i in with {
        let h = ctx.runs[i].history.as_ref().unwrap();
        for (n, _) in ENERGY_TERMS {
            if let Some(c) = h.col(n) {
                emax = emax.max(max_abs(c));
            }
        }
        tmax = tmax.max(h.col("time_s").and_then(bounds).map(|b| b.1).unwrap_or(0.0));
    }
    (emax, tmax)
}

/// One run's energy terms and the closure error `W − (U + K + damping + damage)`, or a note
/// that a column for the closure is missing.
fn energy_layers(h: &Table, tu: &Unit, eu: &Unit, notes: &mut Vec<String>) -> Vec<Layer> {
    let colors = [BLACK, color(0), color(2), color(3), color(1)];
    let t = h.col("time_s").unwrap();
    let mut layers = Vec::new();
    for (k, (n, lab)) in ENERGY_TERMS.iter().enumerate() {
        if let Some(c) = h.col(n) {
            layers.push(Layer::time_line(*lab, scaled(t, c, tu, eu), colors[k]));
        }
    }
    let cols: Vec<Option<&[f64]>> = ENERGY_TERMS.iter().map(|(n, _)| h.col(n)).collect();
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
        layers.push(
            Layer::time_line("closure error W − (U+K+damping+damage)", pts, color(7)).dashed(),
        );
    } else {
        notes.push("the closure error needs all five energy columns".to_string());
    }
    layers
}

/// One run's external work (solid) and damage dissipation (dashed) in its colour, for a
/// comparison of runs.
fn compared_energy_layers(run: &Run, c: RGBColor, tu: &Unit, eu: &Unit) -> Vec<Layer> {
    let h = run.history.as_ref().unwrap();
    let t = h.col("time_s").unwrap();
    let mut layers = Vec::new();
    for (n, lab, dashed) in [
        ("external_work_j", "external work", false),
        ("damage_j", "damage dissipation", true),
    ] {
        if let Some(col) = h.col(n) {
            let l = Layer::time_line(format!("{}: {}", run.label, lab), scaled(t, col, tu, eu), c);
            layers.push(l.dashed_if(dashed));
        }
    }
    layers
}
