//! Cumulative bar events and their energy against time, with the load on a second axis.

use super::*;

/// The cumulative bar events and their energy against time, with the load.
pub fn events_cumulative(ctx: &mut Ctx) -> Built {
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
    let fmax = (ctx.runs.iter())
        .filter_map(|r| r.load.as_ref())
        .filter_map(|l| bounds(&l.force))
        .fold(0.0f64, |m, b| m.max(b.1));
    let (series, tmax) = event_series(ctx);
    let last = |pts: &Series| pts.last().map_or(0.0, |p| p.1);
    let nmax = series.iter().fold(0.0f64, |m, s| m.max(last(&s.count)));
    let emax = series.iter().fold(0.0f64, |m, s| m.max(last(&s.energy)));
    let eu = si_unit(emax, "J");
    let layers = |pts: fn(&Cumulative) -> &Series, f: f64| -> Vec<Layer> {
        (series.iter())
            .map(|s| {
                let pts = pts(s).iter().map(|&(t, v)| (t * tu.factor, v * f));
                Layer::time_line(s.label.clone(), pts.collect(), s.color).dashed_if(s.dashed)
            })
            .collect()
    };
    // in compare mode the loads are in the load–displacement figure: keep this one readable
    let load = (!ctx.compare())
        .then(|| load_axis(ctx, &[0], &tu, fmax))
        .flatten();
    let count = Axis::new("cumulative number of events", from_zero(0.0, nmax));
    let energy = Axis::of("cumulative energy", &eu, from_zero(0.0, emax * eu.factor));
    let top = Panel::new(Axis::time(&tu, tmax), count)
        .with(layers(|s| &s.count, 1.0))
        .right(load.clone())
        .titled("Events");
    let bottom = Panel::new(Axis::time(&tu, tmax), energy)
        .with(layers(|s| &s.energy, eu.factor))
        .right(load)
        .titled("Energy of the events");
    Ok(vec![Figure::new(
        "events_cumulative",
        "Cumulative bar events and their energy",
        events_caption(ctx.compare()),
        vec![top, bottom],
    )])
}

/// What the figure of the cumulative events shows, of one run or (`compare`) several.
fn events_caption(compare: bool) -> String {
    format!(
        "Top: the cumulative number of damage events (a bar reached ε_p) and ruptures (a bar broke). Bottom: their \
         cumulative energy: for damage events the elastic energy stored in the bar at that moment, for ruptures the \
         energy the bar dissipated. {}",
        if compare {
            "Dashed: damage events, solid: ruptures, one colour per run."
        } else {
            "The load on the loaded boundary is on the right axis (dashed)."
        }
    )
}

/// The cumulative count and energy of the events of one kind in one run, against time (s, J),
/// and how they are drawn.
struct Cumulative {
    label: String,
    color: RGBColor,
    dashed: bool,
    count: Series,
    energy: Series,
}

/// The cumulative damage events and ruptures of each run that has events, and the latest time
/// of their events and loads.
fn event_series(ctx: &Ctx) -> (Vec<Cumulative>, f64) {
    let mut out = Vec::new();
    let mut tmax: f64 = 0.0;
    for (i, r) in ctx.runs.iter().enumerate() {
        let Some(e) = &r.events else { continue };
        let mut order: Vec<usize> = (0..e.len()).filter(|&k| e.time[k].is_finite()).collect();
        order.sort_by(|a, b| e.time[*a].total_cmp(&e.time[*b]));
        tmax = tmax.max(order.last().map(|&k| e.time[k]).unwrap_or(0.0));
        if let Some(l) = &r.load {
            tmax = tmax.max(bounds(&l.time).map(|b| b.1).unwrap_or(0.0));
        }
        for (rupture, name, single) in [
            (false, "damage events", color(0)),
            (true, "ruptures", BROKEN),
        ] {
            let (count, energy) = cumulative(e, &order, rupture);
            let (label, c) = if ctx.compare() {
                (format!("{}: {}", r.label, name), color(i))
            } else {
                (name.to_string(), single)
            };
            let dashed = ctx.compare() && !rupture;
            out.push(Cumulative {
                label,
                color: c,
                dashed,
                count,
                energy,
            });
        }
    }
    (out, tmax)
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
