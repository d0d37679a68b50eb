//! The sensors' records against time (the paper's Figs. 4, 10 and 15a).

use super::*;

/// Each sensor's record against time, with the load.
pub fn ae_signals(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let tu = time_unit(ctx.runs);
    let (panels_src, note) = signal_columns(ctx)?;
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
