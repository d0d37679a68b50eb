//! The damage state of the bars drawn on the deformed specimen, at the end and as a sequence
//! of snapshots (the paper's Figs. 7, 12, 14).

use super::projection::*;
use super::*;

// damage state on the deformed specimen (7, 12, 14)

/// A damage-state panel and the bars it draws intact, damaged and broken.
struct StateView {
    panel: Panel,
    counts: [usize; 3],
}

/// One panel of bars on the deformed specimen, coloured by their state.
fn state_panel(
    mesh: &VtuMesh,
    b: &[(f64, f64); 3],
    h: usize,
    v: usize,
    mag: f64,
    lu: &Unit,
) -> Result<StateView, String> {
    let segs = state_segments(mesh, h, v, mag, lu.factor)?;
    let counts = [segs[0].len(), segs[1].len(), segs[2].len()];
    let [intact, damaged, broken] = segs;
    let il = format!("intact ({})", counts[0]);
    let intact = if intact.len() > 20_000 {
        Layer::Raster {
            label: Some(il),
            segs: intact,
            color: INTACT,
        }
    } else {
        Layer::segments(il, intact, INTACT, 1)
    };
    let layers = vec![
        intact,
        Layer::segments(format!("damaged ({})", counts[1]), damaged, DAMAGED, 1),
        Layer::segments(format!("broken ({})", counts[2]), broken, BROKEN, 2),
    ];
    let panel = projection_panel(b, h, v, lu, (0.05, 0.08)).with(layers);
    Ok(StateView { panel, counts })
}

/// The bars of a snapshot on the axes `h`, `v` of the specimen deformed by `mag` times its
/// displacements, in the unit of `f`: intact, damaged, broken.
fn state_segments(
    mesh: &VtuMesh,
    h: usize,
    v: usize,
    mag: f64,
    f: f64,
) -> Result<[Vec<Segment>; 3], String> {
    let state = mesh
        .cell_field("state")
        .ok_or("snapshot has no cell data 'state'")?;
    let disp = mesh
        .point_field("displacement")
        .filter(|d| d.components == 3);
    let pos = |k: usize| -> (f64, f64) {
        let p = mesh.points[k];
        let (dh, dv) = match disp {
            Some(d) => (d.values[3 * k + h], d.values[3 * k + v]),
            None => (0.0, 0.0),
        };
        ((p[h] + mag * dh) * f, (p[v] + mag * dv) * f)
    };
    let mut segs: [Vec<Segment>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    for (c, l) in mesh.lines.iter().enumerate() {
        let s = state.values.get(c).copied().unwrap_or(0.0);
        let s = if s >= 1.5 {
            2
        } else if s >= 0.5 {
            1
        } else {
            0
        };
        segs[s].push([pos(l[0] as usize), pos(l[1] as usize)]);
    }
    Ok(segs)
}

/// Panels per row that draw `n` specimens of extent `eh` × `ev` at the largest scale.
fn best_cols(n: usize, eh: f64, ev: f64, (w, h): (u32, u32)) -> usize {
    let (w, h) = (w as f64, h as f64 - 40.0);
    let mut best = (1, 0.0);
    for c in 1..=n.max(1) {
        let rows = n.div_ceil(c) as f64;
        let pw = w / c as f64 - 120.0;
        let ph = h / rows - 85.0;
        let scale = (pw / eh.max(1e-300)).min(ph / ev.max(1e-300));
        if scale > best.1 * 1.05 {
            best = (c, scale);
        }
    }
    best.0
}

/// The largest displacement of a snapshot's nodes, m.
fn max_disp(mesh: &VtuMesh) -> f64 {
    match mesh
        .point_field("displacement")
        .filter(|d| d.components == 3)
    {
        Some(d) => d
            .values
            .chunks_exact(3)
            .map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max),
        None => 0.0,
    }
}

/// A snapshot's time as the panel's label.
fn snapshot_time_label(run: &Run, t: f64) -> String {
    match run.t_ref {
        Some(tr) if tr > 0.0 => format!("t = {} (t/T = {:.2})", fmt_si(t, "s"), t / tr),
        _ => format!("t = {}", fmt_si(t, "s")),
    }
}

/// The damage state at the end of the run and as a sequence of snapshots; none, and no
/// problem, when no run's deck asked for snapshots.
pub fn damage_state(ctx: &mut Ctx) -> Built {
    if ctx.runs.iter().all(|r| !r.snapshots_asked) {
        return Ok(Vec::new());
    }
    let (finals, reasons) = final_panels(ctx);
    if finals.is_empty() {
        return Err(format!("no damage-state figure: {}", reasons.join("; ")));
    }
    for r in &reasons {
        ctx.problems.push(format!("damage state: {}", r));
    }
    let mut out = vec![final_figure(ctx, &finals)];
    // the sequence (single run only)
    if !ctx.compare() {
        out.extend(sequence_figure(ctx, &finals[0]));
    }
    Ok(out)
}

/// The final state of one run: its panel, its caption, the specimen's bounds, the two axes of
/// the projection, the magnification and the length unit.
struct FinalPanel {
    run: usize,
    view: StateView,
    caption: String,
    bounds: [(f64, f64); 3],
    axes: [usize; 3],
    magnification: f64,
    unit: Unit,
}

impl FinalPanel {
    /// The extent of the specimen along the projection's axis `k` (0 horizontal, 1 vertical).
    fn extent(&self, k: usize) -> f64 {
        let b = self.bounds[self.axes[k]];
        b.1 - b.0
    }
}

/// The last snapshot of every run as a panel, and why a run has none (a laboratory test, which
/// has no lattice, is left out).
fn final_panels(ctx: &mut Ctx) -> (Vec<FinalPanel>, Vec<String>) {
    let mut finals = Vec::new();
    let mut reasons = Vec::new();
    for i in (0..ctx.runs.len()).filter(|&i| !ctx.runs[i].laboratory) {
        match final_panel(ctx, i) {
            Ok(f) => finals.extend(f),
            Err(why) => reasons.push(why),
        }
    }
    (finals, reasons)
}

/// The last snapshot of run `i` as a panel (none without the specimen's bounds), or why it has
/// none.
fn final_panel(ctx: &mut Ctx, i: usize) -> Result<Option<FinalPanel>, String> {
    let Some((t, path)) = ctx.runs[i].snapshots.last().cloned() else {
        let why = match ctx.runs[i].snapshots_asked {
            true => "no snapshot",
            false => "no snapshot (its deck sets output.snapshots = 0)",
        };
        return Err(format!("{}: {}", ctx.runs[i].label, why));
    };
    let mesh = ctx.mesh(&path)?;
    let Some(b) = specimen_bounds(ctx, i) else {
        return Ok(None);
    };
    let ax = axes_by_extent(&b);
    let size = b[ax[0]].1 - b[ax[0]].0;
    let mag = magnification(max_disp(&mesh), size);
    let lu = si_unit(size, "m");
    let mut sv = state_panel(&mesh, &b, ax[0], ax[1], mag, &lu)
        .map_err(|e| format!("{}: {}", path.display(), e))?;
    let run = &ctx.runs[i];
    let at = snapshot_time_label(run, t);
    sv.panel.title = Some(if ctx.compare() {
        format!("{}: {}, deformation ×{}", run.label, at, fmt_num(mag))
    } else {
        at.clone()
    });
    let caption = format!(
        "{}{} intact, {} damaged and {} broken bars at {}, displacements magnified ×{}",
        run_prefix(ctx, run),
        sv.counts[0],
        sv.counts[1],
        sv.counts[2],
        at,
        fmt_num(mag)
    );
    Ok(Some(FinalPanel {
        run: i,
        view: sv,
        caption,
        bounds: b,
        axes: ax,
        magnification: mag,
        unit: lu,
    }))
}

/// The figure of the runs' final states, a panel each.
fn final_figure(ctx: &Ctx, finals: &[FinalPanel]) -> Figure {
    let eh = finals.iter().map(|f| f.extent(0)).fold(0.0, f64::max);
    let ev = finals.iter().map(|f| f.extent(1)).fold(0.0, f64::max);
    let cols = best_cols(finals.len(), eh, ev, (ctx.opts.width, ctx.opts.height));
    let title = if ctx.compare() {
        "Final damage state".to_string()
    } else {
        format!(
            "Damage state at the end of the run (deformation ×{})",
            fmt_num(finals[0].magnification)
        )
    };
    let panels: Vec<Panel> = finals.iter().map(|f| f.view.panel.clone()).collect();
    let captions: Vec<&str> = finals.iter().map(|f| f.caption.as_str()).collect();
    Figure::new(
        "damage_state_final",
        title,
        format!(
            "Damaged (orange) and broken (red) bars on the deformed specimen, intact ones light grey, projected on the \
             plane of its two longest axes. {}.",
            captions.join("; ")
        ),
        panels,
    )
    .cols(cols)
}

/// The damage state at up to `snapshot_panels` snapshots of one run, in the projection and
/// magnification of its final state; none with fewer than two snapshots.
fn sequence_figure(ctx: &mut Ctx, last: &FinalPanel) -> Option<Figure> {
    let (b, ax, mag, lu) = (&last.bounds, &last.axes, last.magnification, &last.unit);
    let snaps: Vec<(f64, PathBuf)> = ctx.runs[last.run]
        .snapshots
        .iter()
        .filter(|s| s.0 > 0.0)
        .cloned()
        .collect();
    let k = ctx.opts.snapshot_panels.max(2).min(snaps.len());
    if k < 2 {
        return None;
    }
    let mut panels = Vec::new();
    let mut times = Vec::new();
    for j in 0..k {
        let idx = ((j + 1) * snaps.len()).div_ceil(k) - 1;
        let (t, p) = &snaps[idx.min(snaps.len() - 1)];
        let mesh = match ctx.mesh(p) {
            Ok(m) => m,
            Err(e) => {
                ctx.problems.push(format!("damage sequence: {}", e));
                continue;
            }
        };
        if let Ok(mut sv) = state_panel(&mesh, b, ax[0], ax[1], mag, lu) {
            sv.panel.title = Some(snapshot_time_label(&ctx.runs[last.run], *t));
            times.push(fmt_si(*t, "s"));
            panels.push(sv.panel);
        }
    }
    if panels.len() < 2 {
        return None;
    }
    let title = format!("Damage growth (deformation ×{})", fmt_num(mag));
    let n = panels.len();
    let cols = best_cols(
        n,
        last.extent(0),
        last.extent(1),
        (ctx.opts.width, ctx.opts.height),
    );
    Some(
        Figure::new(
            "damage_state_sequence",
            title,
            format!(
            "The damage state at {} snapshots ({}), on the deformed specimen with displacements magnified ×{}: \
             damaged bars orange, broken bars red, intact bars light grey.",
            n,
            times.join(", "),
            fmt_num(mag)
            ),
            panels,
        )
        .cols(cols),
    )
}
