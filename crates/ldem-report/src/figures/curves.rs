//! The load against displacement of each loaded channel (the paper's Fig. 3a) and the energy
//! balance (Fig. 3b).

use super::*;

/// The load against displacement (or against a gauge) of each run.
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

/// The energy terms against time and the balance error.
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
    let (emax, tmax) = energy_extent(ctx, &with);
    let eu = si_unit(emax, "J");
    let mut layers = Vec::new();
    let mut notes = Vec::new();
    for &i in &with {
        let run = &ctx.runs[i];
        let h = run.history.as_ref().unwrap();
        if ctx.compare() {
            layers.extend(compared_energy_layers(run, color(i), &tu, &eu));
        } else {
            layers.extend(energy_layers(h, &tu, &eu, &mut notes));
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
    // the energy axis from zero to the extremes of every line
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for l in &layers {
        if let Layer::Line { pts, .. } = l {
            if let Some(b) = bounds(pts.iter().map(|p| &p.1)) {
                lo = lo.min(b.0);
                hi = hi.max(b.1);
            }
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
                emax = emax.max(bounds(c).map(|b| b.1.abs().max(b.0.abs())).unwrap_or(0.0));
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
            layers.push(if dashed { l.dashed() } else { l });
        }
    }
    layers
}
