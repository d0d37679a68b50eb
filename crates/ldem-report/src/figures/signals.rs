//! The sensors' records against time (the paper's Figs. 4, 10 and 15a).

use super::*;

/// Each sensor's record against time, with the load.
pub fn ae_signals(ctx: &mut Ctx) -> Built {
    let (panels_src, note) = signal_columns(ctx)?;
    let record = |i: usize, n: &str| ctx.runs[i].sensors.as_ref().and_then(|s| s.col(n));
    // amplitude per panel, and the global one
    let amps: Vec<f64> = (panels_src.iter())
        .map(|(i, n)| record(*i, n).map_or(0.0, max_abs))
        .collect();
    let gmax = amps.iter().cloned().fold(0.0, f64::max);
    let tmax = (panels_src.iter())
        .filter_map(|(i, _)| record(*i, "time_s").and_then(bounds))
        .fold(0.0f64, |m, b| m.max(b.1));
    let same_scale = ctx.compare();
    let np = panels_src.len();
    let scales = SignalScales {
        tu: time_unit(ctx.runs),
        au: pow10_unit(gmax, "m/s²"),
        tmax,
        // short panels: the quantity goes into the panel title, the axis keeps only the unit
        short: np > 2,
    };
    let panels = (panels_src.iter().enumerate())
        .map(|(k, (i, n))| {
            let amp = if same_scale { gmax } else { amps[k] };
            signal_panel(ctx, (*i, n), amp, k + 1 == np, &scales)
        })
        .collect();
    let title = if same_scale {
        "AE signals (one vertical scale)"
    } else {
        "AE signals"
    };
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
    Ok(vec![Figure::new("ae_signals", title, caption, panels)])
}

/// What the panels of the signals share: the units of time and acceleration, the latest time
/// (s), and whether the panels are short.
struct SignalScales {
    tu: Unit,
    au: Unit,
    tmax: f64,
    short: bool,
}

/// The record of sensor column `n` of run `i`, from −`amp` to `amp` (m/s²); the time axis is
/// labelled on the `last` panel only.
fn signal_panel(ctx: &Ctx, (i, n): (usize, &str), amp: f64, last: bool, s: &SignalScales) -> Panel {
    let rec = ctx.runs[i].sensors.as_ref().unwrap();
    let pts = scaled(
        rec.col("time_s").unwrap(),
        rec.col(n).unwrap(),
        &s.tu,
        &s.au,
    );
    let a = amp * s.au.factor;
    let a = if a > 0.0 { a * 1.08 } else { 1.0 };
    let mut x = Axis::time(&s.tu, s.tmax);
    if !last {
        x.label = String::new();
    }
    let y = if s.short {
        s.au.label.clone()
    } else {
        format!("acceleration ({})", s.au.label)
    };
    let name = if ctx.compare() {
        format!("{} — sensor {}", ctx.runs[i].label, n)
    } else {
        format!("sensor {}", n)
    };
    let title = if s.short {
        format!("{}: acceleration along its direction", name)
    } else {
        name
    };
    let line = Layer::time_line("", pts, run_color(ctx, i)).width(1);
    Panel::new(x, Axis::new(y, -a..a))
        .titled(title)
        .with(vec![line])
}

/// The sensor columns to draw, as (run, column), at most six (in a comparison of many, the
/// first sensor of each run), and the note that says what was left out.
fn signal_columns(ctx: &Ctx) -> Result<(Vec<(usize, String)>, String), String> {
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
            if ctx.runs.len() == 1 {
                "the deck has no [[sensor]] (sensors.csv has only its time column): no AE-signal \
                 figure"
                    .into()
            } else {
                "no run's deck has a [[sensor]]: no AE-signal figure".into()
            }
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
    Ok((panels_src, note))
}
