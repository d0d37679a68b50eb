//! AE figures of the hit stream beside the paper's, drawn when the run folder has `ae/`: the
//! amplitude of every hit against time, each sensor in its colour, with the load on the right
//! axis (`ae/hits.csv`); and the located AE events over the bar-event catalogue and the sensors
//! (`ae/located_events.csv`, `ae/catalogue_events.csv`, `model.json`).

use super::*;

/// Hit amplitude (dB) against time, one series per sensor and run.
pub fn ae_amplitude_time(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let runs = ae_runs(ctx);
    let tu = time_unit(ctx.runs);
    let (mut layers, mut k) = (Vec::new(), 0);
    let (mut tmax, mut alo, mut ahi, mut fmax) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    let unit = ae_unit(ctx, &runs, "amplitude_db");
    for &i in &runs {
        let r = &ctx.runs[i];
        let ae = r.ae.as_ref().expect("ae_runs");
        let Some(h) = ae.hits.as_ref() else { continue };
        let (Some(t), Some(a), Some(sensor)) =
            (h.col("time_s"), h.col("amplitude_db"), h.text("sensor"))
        else {
            continue;
        };
        for s in distinct(sensor) {
            let pts: Vec<(f64, f64)> = (0..h.rows)
                .filter(|&j| sensor[j] == s && t[j].is_finite() && a[j].is_finite())
                .map(|j| (t[j], a[j]))
                .collect();
            for p in &pts {
                tmax = tmax.max(p.0);
                alo = alo.min(p.1);
                ahi = ahi.max(p.1);
            }
            let pts = pts.into_iter().map(|(t, v)| (t * tu.factor, v)).collect();
            layers.push(Layer::points(
                format!("{}{s}", run_prefix(ctx, r)),
                pts,
                color(k),
                3,
            ));
            k += 1;
        }
        if let Some(l) = &r.load {
            fmax = fmax.max(bounds(&l.force).map_or(0.0, |b| b.1));
            tmax = tmax.max(bounds(&l.time).map_or(0.0, |b| b.1));
        }
    }
    if !alo.is_finite() {
        let unusable = "has no hit with a time and an amplitude";
        return Err(why_no_ae_figure(
            ctx,
            AeFile::Hits,
            "hit-amplitude figure",
            unusable,
        ));
    }
    let fu = si_unit(fmax, "N");
    let load: Vec<Layer> = runs
        .iter()
        .filter_map(|&i| load_layer(ctx, i, &tu, &fu))
        .collect();
    let margin = ((ahi - alo) * 0.05).max(1.0);
    let mut p = Panel::new(
        format!("time ({})", tu.label),
        format!("hit amplitude ({})", unit.as_deref().unwrap_or("dB")),
        0.0..(tmax * tu.factor).max(1e-300),
        alo - margin..ahi + margin,
    );
    p.layers = layers;
    if !load.is_empty() && fmax > 0.0 {
        p.secondary = Some(load_axis(&fu, fmax, load));
    }
    Ok(vec![Built::new(
        "ae_amplitude_time",
        "The peak amplitude of every AE hit of ae/hits.csv against the time it starts, one colour \
         per sensor, in dB of the unit ae_summary.json gives (dB_AE re 1 µV with a sensitivity, \
         else dB re 1 µm/s²), with the load on the right axis."
            .into(),
        Fig::single("AE hit amplitude against time", p),
    )])
}

/// Where the located AE events lie over the bar-event catalogue, with the sensors (one figure
/// per run that has `ae/located_events.csv` rows), in the x–y plane.
pub fn ae_located_events(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let mut out = Vec::new();
    for i in ae_runs(ctx) {
        let r = &ctx.runs[i];
        let ae = r.ae.as_ref().expect("ae_runs");
        let (Some(loc), Some(cat)) = (&ae.located, &ae.catalogue) else {
            continue;
        };
        if loc.rows == 0 {
            continue;
        }
        let xy = |t: &crate::table::Table| -> Vec<(f64, f64)> {
            let (x, y) = (t.col("x_m").unwrap_or(&[]), t.col("y_m").unwrap_or(&[]));
            x.iter().zip(y).map(|(x, y)| (x * 1e3, y * 1e3)).collect()
        };
        let sensors: Vec<(f64, f64)> = r
            .model
            .as_ref()
            .and_then(|m| m.get("sensors")?.as_array().cloned())
            .unwrap_or_default()
            .iter()
            .filter_map(|s| {
                let p = s.get("position_m")?.as_array()?;
                Some((p.first()?.as_f64()? * 1e3, p.get(1)?.as_f64()? * 1e3))
            })
            .collect();
        let (bars, located) = (xy(cat), xy(loc));
        let frame: Vec<(f64, f64)> = bars.iter().chain(&sensors).copied().collect();
        let (Some(bx), Some(by)) = (
            bounds(frame.iter().map(|p| &p.0)),
            bounds(frame.iter().map(|p| &p.1)),
        ) else {
            continue;
        };
        let pad = 0.05 * (bx.1 - bx.0).max(by.1 - by.0).max(1.0);
        let inside = located
            .iter()
            .filter(|p| {
                p.0 >= bx.0 - pad && p.0 <= bx.1 + pad && p.1 >= by.0 - pad && p.1 <= by.1 + pad
            })
            .count();
        let mut p = Panel::new(
            "x (mm)",
            "y (mm)",
            bx.0 - pad..bx.1 + pad,
            by.0 - pad..by.1 + pad,
        );
        p.equal_aspect = true;
        p.layers = vec![
            Layer::points(
                "catalogue events (bar clusters)",
                bars,
                RGBColor(170, 170, 170),
                2,
            ),
            Layer::points(
                "located AE events",
                located
                    .iter()
                    .copied()
                    .filter(|q| q.0.is_finite())
                    .collect(),
                color(1),
                5,
            ),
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
        out.push(Built::new(
            stem,
            caption,
            Fig::single("Located AE events and bar events", p),
        ));
    }
    // none located (fewer than four sensors, or no event seen by four): ae_summary.json says
    // why, and there is nothing to draw
    Ok(out)
}
