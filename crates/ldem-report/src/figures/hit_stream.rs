//! AE figures of the hit stream beside the paper's, drawn when the run folder has `ae/`: the
//! amplitude of every hit against time, each sensor in its colour, with the load on the right
//! axis (`ae/hits.csv`); and the located AE events over the bar-event catalogue and the sensors
//! (`ae/located_events.csv`, `ae/catalogue_events.csv`, `model.json`).

use super::*;

/// Hit amplitude (dB) against time, one series per sensor and run.
pub fn ae_amplitude_time(ctx: &mut Ctx) -> Built {
    let runs = ae_runs(ctx);
    let tf = TimeFrame::of(ctx);
    let (layers, amp, tmax, fmax) = amplitude_series(ctx, &runs, &tf);
    if amp.is_empty() {
        let unusable = "has no hit with a time and an amplitude";
        return Err(why_no_ae_figure(
            ctx,
            AeFile::Hits,
            "hit-amplitude figure",
            unusable,
        ));
    }
    let unit = ae_unit(ctx, &runs, "amplitude_db");
    let margin = ((amp.hi - amp.lo) * 0.05).max(1.0);
    let y = Axis::new(
        format!("hit amplitude ({})", unit.as_deref().unwrap_or("dB")),
        amp.lo - margin..amp.hi + margin,
    );
    let load = tf.load_axis(ctx, &runs, fmax);
    Ok(vec![Figure::single(
        "ae_amplitude_time",
        "AE hit amplitude against time",
        "The peak amplitude of every AE hit of ae/hits.csv against the time it starts, one colour \
         per sensor, in dB of the unit ae_summary.json gives (dB_AE re 1 µV with a sensitivity, \
         else dB re 1 µm/s²), with the load on the right axis.",
        Panel::new(tf.axis("time", tmax), y)
            .with(layers)
            .right(load),
    )])
}

/// The hits of each sensor of the AE runs `runs` as (time on the clock `tf`, amplitude) points,
/// the extent of their amplitudes, and the latest time (on the axis) and largest load (N) of
/// the runs that have them.
fn amplitude_series(ctx: &Ctx, runs: &[usize], tf: &TimeFrame) -> (Vec<Layer>, Extent, f64, f64) {
    let mut layers = Vec::new();
    let (mut amp, mut tmax, mut fmax) = (Extent::EMPTY, 0.0f64, 0.0f64);
    for &i in runs {
        let r = &ctx.runs[i];
        let ae = r.ae.as_ref().expect("ae_runs");
        let Some(h) = ae.hits.as_ref() else { continue };
        let (Some(t), Some(a), Some(sensor)) =
            (h.col("time_s"), h.col("amplitude_db"), h.text("sensor"))
        else {
            continue;
        };
        let f = tf.factor(r);
        for s in distinct(sensor) {
            let pts: Vec<(f64, f64)> = (0..h.rows)
                .filter(|&j| sensor[j] == s && (t[j] * f).is_finite() && a[j].is_finite())
                .map(|j| (t[j] * f, a[j]))
                .collect();
            for p in &pts {
                tmax = tmax.max(p.0);
                amp.add(p.1);
            }
            let label = format!("{}{s}", run_prefix(ctx, r));
            layers.push(Layer::points(label, pts, color(layers.len()), 3));
        }
        if let Some(l) = &r.load {
            fmax = fmax.max(bounds(&l.force).map_or(0.0, |b| b.1));
            if !tf.normalised() {
                tmax = tmax.max(bounds(&l.time).map_or(0.0, |b| b.1 * f));
            }
        }
    }
    (layers, amp, tmax, fmax)
}

/// Where the located AE events lie over the bar-event catalogue, with the sensors (one figure
/// per run that has `ae/located_events.csv` rows), in the x–y plane.
pub fn ae_located_events(ctx: &mut Ctx) -> Built {
    // none located (fewer than four sensors, or no event seen by four): ae_summary.json says
    // why, and there is nothing to draw
    Ok(ae_runs(ctx)
        .into_iter()
        .filter_map(|i| located_figure(ctx, i))
        .collect())
}

/// The x–y positions, mm, of the rows of an `ae/` table.
fn xy_mm(t: &Table) -> Series {
    let (x, y) = (t.col("x_m").unwrap_or(&[]), t.col("y_m").unwrap_or(&[]));
    x.iter().zip(y).map(|(x, y)| (x * 1e3, y * 1e3)).collect()
}

/// The x–y positions, mm, of the sensors of a run's `model.json`.
fn sensors_mm(run: &Run) -> Series {
    (run.model.as_ref())
        .and_then(|m| m.get("sensors")?.as_array().cloned())
        .unwrap_or_default()
        .iter()
        .filter_map(|s| {
            let p = s.get("position_m")?.as_array()?;
            Some((p.first()?.as_f64()? * 1e3, p.get(1)?.as_f64()? * 1e3))
        })
        .collect()
}

/// The located AE events of run `i` over its catalogue and its sensors; none without a located
/// event or a catalogue.
fn located_figure(ctx: &Ctx, i: usize) -> Option<Figure> {
    let r = &ctx.runs[i];
    let ae = r.ae.as_ref().expect("ae_runs");
    let (Some(loc), Some(cat)) = (&ae.located, &ae.catalogue) else {
        return None;
    };
    if loc.rows == 0 {
        return None;
    }
    let sensors = sensors_mm(r);
    let (bars, located) = (xy_mm(cat), xy_mm(loc));
    let frame: Vec<(f64, f64)> = bars.iter().chain(&sensors).copied().collect();
    let bx = bounds(frame.iter().map(|p| &p.0))?;
    let by = bounds(frame.iter().map(|p| &p.1))?;
    let pad = 0.05 * (bx.1 - bx.0).max(by.1 - by.0).max(1.0);
    let within = |p: &&(f64, f64)| {
        p.0 >= bx.0 - pad && p.0 <= bx.1 + pad && p.1 >= by.0 - pad && p.1 <= by.1 + pad
    };
    let inside = located.iter().filter(within).count();
    let mut p = Panel::new(
        Axis::new("x (mm)", bx.0 - pad..bx.1 + pad),
        Axis::new("y (mm)", by.0 - pad..by.1 + pad),
    );
    p.equal_aspect = true;
    let shown: Series = located
        .iter()
        .copied()
        .filter(|q| q.0.is_finite())
        .collect();
    p.layers = vec![
        Layer::points(
            "catalogue events (bar clusters)",
            bars,
            RGBColor(170, 170, 170),
            2,
        ),
        Layer::points("located AE events", shown, color(1), 5),
        Layer::points("sensors", sensors, RGBColor(0, 0, 0), 6),
    ];
    let stem = if ctx.runs.len() > 1 {
        format!("ae_located_events_{}", i + 1)
    } else {
        "ae_located_events".to_string()
    };
    let caption = format!(
        "{}The AE events located from the first threshold crossings of the sensors' hits \
         (ae/located_events.csv, {} events, {inside} of them within the frame) over the \
         catalogue of bar-event clusters (ae/catalogue_events.csv) and the sensors, in the x–y \
         plane: a virtual test can set the located sources beside the bars that broke.",
        run_prefix(ctx, r),
        located.len()
    );
    let title = "Located AE events and bar events";
    Some(Figure::single(stem, title, caption, p))
}
