//! Where and when bars reached their critical strain: critical strain against normalized time
//! (the paper's Figs. 5, 9a, 16), the locations in projections of the specimen (6, 9b–d) and one
//! coordinate against time (15b).

use super::projection::*;
use super::*;

/// Each damaged bar's critical strain against the normalized time it was reached.
pub fn critical_strain_time(ctx: &mut Ctx) -> Built {
    let Some((emax, tnmax)) = strain_extent(ctx.runs) else {
        return Err(no_events_reason(ctx.runs, "critical-strain figure"));
    };
    let su = pow10_unit(emax, "");
    let mut layers = Vec::new();
    let mut counts = Vec::new();
    let total: usize = (ctx.runs.iter())
        .filter_map(|r| r.events.as_ref())
        .map(|e| e.len())
        .sum();
    let sz = if total > 20_000 { 1 } else { 2 };
    for (i, r) in ctx.runs.iter().enumerate() {
        let Some(e) = &r.events else { continue };
        let idx = damage_idx(e);
        let pts = |of: &dyn Fn(usize) -> bool| -> Vec<(f64, f64)> {
            (idx.iter().filter(|&&k| of(k)))
                .map(|&k| (e.t_norm[k], e.eps[k] * su.factor))
                .collect()
        };
        if ctx.compare() {
            let label = format!("{} ({} bars)", r.label, idx.len());
            layers.push(Layer::points(label, pts(&|_| true), color(i), sz));
            continue;
        }
        let (normal, diag) = (pts(&|k| !e.diagonal[k]), pts(&|k| e.diagonal[k]));
        counts.push(format!(
            "{} normal and {} diagonal bars",
            normal.len(),
            diag.len()
        ));
        for (name, pts, c) in [("normal", normal, color(0)), ("diagonal", diag, color(3))] {
            if !pts.is_empty() {
                let label = format!("{} bars ({})", name, pts.len());
                layers.push(Layer::points(label, pts, c, sz));
            }
        }
    }
    let ylab = match su.label.trim() {
        "" => "critical strain ε_p".to_string(),
        u => format!("critical strain ε_p ({u})"),
    };
    let panel = Panel::new(
        Axis::new("normalized time t/T", 0.0..tnmax * 1.02),
        Axis::new(ylab, 0.0..emax * su.factor * 1.08),
    );
    let caption = format!(
        "Each point is one bar, at the normalized time t/T at which its strain reached its critical strain ε_p \
         (its damage event){}. Vertical lines of points are avalanches: many bars reaching ε_p at once.",
        if counts.is_empty() { String::new() } else { format!("; {}", counts.join(", ")) }
    );
    Ok(vec![Figure::single(
        "critical_strain_time",
        "Critical strain against the time it was reached",
        caption,
        panel.with(layers),
    )])
}

/// The largest critical strain of the runs' damage events and their latest normalized time (at
/// least 1); None without a finite critical strain.
fn strain_extent(runs: &[Run]) -> Option<(f64, f64)> {
    let (mut emax, mut tnmax, mut any) = (0.0f64, 1.0f64, false);
    for e in runs.iter().filter_map(|r| r.events.as_ref()) {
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
    any.then_some((emax, tnmax))
}

/// Where bars reached their critical strain, in projections of the specimen, coloured by time.
pub fn damage_locations(ctx: &mut Ctx) -> Built {
    let mut out = Vec::new();
    let mut reasons = Vec::new();
    for i in 0..ctx.runs.len() {
        match location_figure(ctx, i) {
            Ok(fig) => out.extend(fig),
            Err(why) => reasons.push(format!("{}: {}", ctx.runs[i].label, why)),
        }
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

/// Where and when the bars of run `i` reached ε_p (none without the specimen's bounds), or
/// why it has nothing to draw.
fn location_figure(ctx: &mut Ctx, i: usize) -> Result<Option<Figure>, &'static str> {
    let e = ctx.runs[i].events.as_ref().ok_or("events.csv missing")?;
    let mut idx = damage_idx(e);
    if idx.is_empty() {
        return Err("no damage event");
    }
    idx.sort_by(|a, b| e.t_norm[*a].total_cmp(&e.t_norm[*b]));
    let events: Vec<([f64; 3], f64)> = idx.iter().map(|&k| (e.pos[k], e.t_norm[k])).collect();
    let Some(b) = specimen_bounds(ctx, i) else {
        return Ok(None);
    };
    let ax = axes_by_extent(&b);
    let ext = |a: usize| b[a].1 - b[a].0;
    let lu = si_unit(ext(ax[0]), "m");
    let thin3 = ext(ax[2]) <= 1e-9 * ext(ax[0]).max(1e-300);
    let projections: Vec<(usize, usize)> = if thin3 {
        vec![(ax[0], ax[1])]
    } else {
        vec![(ax[0], ax[1]), (ax[0], ax[2])]
    };
    let (panels, weights): (Vec<Panel>, Vec<f64>) = (projections.iter())
        .map(|&(h, v)| {
            let p = location_panel(ctx, i, &b, (h, v), &events, &lu);
            (p, ext(v).max(0.3 * ext(h)).max(1e-300))
        })
        .unzip();
    // stack when the long axis is horizontal in every panel and the panels are wide
    let wide = weights.iter().all(|w| *w <= ext(ax[0]) * 0.75);
    let (cols, row_weights) = if panels.len() == 1 || wide {
        (1, Some(weights))
    } else {
        (2, None)
    };
    let run = ctx.compare().then(|| (i, ctx.runs[i].label.as_str()));
    let (stem, title) = match run {
        Some((i, label)) => (
            format!("damage_locations_{}", i + 1),
            format!("Where and when bars reached ε_p — {}", label),
        ),
        None => (
            "damage_locations".into(),
            "Where and when bars reached ε_p".into(),
        ),
    };
    let caption = format!(
        "Midpoints of the {} bars that reached their critical strain ε_p{}, in {}, coloured by the normalized time t/T \
         at which they reached it (later points drawn on top; in grey the undeformed lattice, when a snapshot exists).",
        events.len(),
        run.map_or(String::new(), |(_, label)| format!(" in run '{}'", label)),
        projections.iter().map(|(h, v)| format!("the {}–{} plane", AXIS[*h], AXIS[*v])).collect::<Vec<_>>().join(" and ")
    );
    Ok(Some(Figure {
        row_weights,
        colorbar: Some("normalized time t/T".into()),
        ..Figure::new(stem, title, caption, panels).cols(cols)
    }))
}

/// The damage `events` (position, normalized time) of run `i` in the projection on the axes
/// `h`, `v`, over the undeformed lattice (or the specimen's outline).
fn location_panel(
    ctx: &mut Ctx,
    i: usize,
    b: &[(f64, f64); 3],
    (h, v): (usize, usize),
    events: &[([f64; 3], f64)],
    lu: &Unit,
) -> Panel {
    let f = lu.factor;
    let pts: Vec<(f64, f64, f64)> = (events.iter())
        .map(|(p, t)| (p[h] * f, p[v] * f, t.clamp(0.0, 1.0)))
        .collect();
    let mut p = projection_panel(b, h, v, lu, (0.03, 0.06))
        .titled(format!("{}–{} projection", AXIS[h], AXIS[v]));
    p.layers
        .push(silhouette(ctx, i, h, v, f).unwrap_or_else(|| outline(b, h, v, f)));
    p.layers.push(Layer::ColorPoints { pts, size: 2 });
    p
}

/// The position of every bar event along the specimen's longest axis against its normalized
/// time.
pub fn damage_coordinate_time(ctx: &mut Ctx) -> Built {
    let mut layers = Vec::new();
    let (mut cmin, mut cmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut tnmax: f64 = 1.0;
    let mut axis: Option<(usize, Unit)> = None;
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
        let (ax, u) = axis
            .get_or_insert_with(|| {
                let ax = axes_by_extent(&b)[0];
                (ax, si_unit(b[ax].1 - b[ax].0, "m"))
            })
            .clone();
        cmin = cmin.min(b[ax].0 * u.factor);
        cmax = cmax.max(b[ax].1 * u.factor);
        tnmax = (e.t_norm.iter())
            .filter(|t| t.is_finite())
            .fold(tnmax, |m, &t| m.max(t));
        layers.extend(coordinate_layers(ctx, i, e, ax, &u));
    }
    let Some((ax, u)) = axis else {
        return Err(no_events_reason(ctx.runs, "coordinate–time figure"));
    };
    let panel = Panel::new(
        Axis::new("normalized time t/T", 0.0..tnmax * 1.02),
        Axis::of(
            &format!("{} of the bar midpoint", AXIS[ax]),
            &u,
            padded(cmin, cmax, 0.03),
        ),
    );
    let title = format!("Position along {} against normalized time", AXIS[ax]);
    let caption = format!(
        "The {} coordinate (the specimen's longest axis) of every bar event against its normalized time: \
         damage events (a bar reached ε_p) and ruptures (a bar broke); every rupture is drawn.",
        AXIS[ax]
    );
    Ok(vec![Figure::single(
        "damage_coordinate_time",
        title,
        caption,
        panel.with(layers),
    )])
}

/// The damage events and the ruptures of run `i` (events `e`) at their coordinate along the
/// axis `ax` (in the unit `u`) against their normalized time.
fn coordinate_layers(ctx: &Ctx, i: usize, e: &Events, ax: usize, u: &Unit) -> Vec<Layer> {
    let of_kind = |rupture: bool| -> Vec<(f64, f64)> {
        (0..e.len())
            .filter(|&k| e.rupture[k] == rupture)
            .map(|k| (e.t_norm[k], e.pos[k][ax] * u.factor))
            .collect()
    };
    let (dmg, rup) = (of_kind(false), of_kind(true));
    let (nd, nr) = (dmg.len(), rup.len());
    let label = &ctx.runs[i].label;
    let (damage, rupture) = if ctx.compare() {
        let c = color(i);
        (
            Layer::points(format!("{}: damage ({})", label, nd), dmg, c, 2),
            Layer::points(format!("{}: rupture ({})", label, nr), rup, c, 3).hollow(),
        )
    } else {
        (
            Layer::points(format!("damage: ε_p reached ({})", nd), dmg, color(0), 2),
            Layer::points(format!("rupture ({})", nr), rup, BROKEN, 2),
        )
    };
    if nr == 0 {
        vec![damage]
    } else {
        vec![damage, rupture]
    }
}
