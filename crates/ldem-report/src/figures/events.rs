//! Cumulative bar events and their energy against time, with the load on a second axis.

use super::*;

/// The cumulative bar events and their energy against time, with the load.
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
            let (cnt, ene) = cumulative(e, &order, kind_rupture);
            nmax = nmax.max(cnt.last().map_or(0.0, |p| p.1));
            emax = emax.max(ene.last().map_or(0.0, |p| p.1));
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

/// The cumulative number and energy (J) of the events of one kind (ruptures or damage events)
/// against time, from zero at `t` = 0, the events taken in `order` (by time).
fn cumulative(e: &Events, order: &[usize], rupture: bool) -> (Series, Series) {
    let (mut n, mut en) = (0.0, 0.0);
    let mut cnt = vec![(0.0, 0.0)];
    let mut ene = vec![(0.0, 0.0)];
    for &k in order {
        if e.rupture[k] != rupture {
            continue;
        }
        n += 1.0;
        if e.energy[k].is_finite() {
            en += e.energy[k];
        }
        cnt.push((e.time[k], n));
        ene.push((e.time[k], en));
    }
    (cnt, ene)
}
