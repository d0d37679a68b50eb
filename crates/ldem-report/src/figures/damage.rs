//! Where and when bars reached their critical strain: critical strain against normalized time
//! (the paper's Figs. 5, 9a, 16), the locations in projections of the specimen (6, 9b–d) and one
//! coordinate against time (15b).

use super::projection::*;
use super::*;

/// Each damaged bar's critical strain against the normalized time it was reached.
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

/// Where bars reached their critical strain, in projections of the specimen, coloured by time.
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

/// The position of every bar event along the specimen's longest axis against its normalized
/// time.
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
