//! The specimen in projection: its bounds (from a snapshot, else the bar events), the two axes
//! of largest extent, and a panel, outline and silhouette in those axes.

use super::*;

/// (min, max) of the specimen along x, y, z: from a snapshot when there is one, else the events.
pub(super) fn specimen_bounds(ctx: &mut Ctx, i: usize) -> Option<[(f64, f64); 3]> {
    let run = &ctx.runs[i];
    let snap = run.snapshots.last().map(|s| s.1.clone());
    if let Some(p) = snap {
        if let Some(b) = ctx.mesh(&p).ok().and_then(|m| bounds3(&m.points)) {
            return Some(b);
        }
    }
    bounds3(&ctx.runs[i].events.as_ref()?.pos)
}

/// (min, max) of the finite coordinates along x, y, z; None without a finite x.
pub(super) fn bounds3(pts: &[[f64; 3]]) -> Option<[(f64, f64); 3]> {
    let mut b = [(f64::INFINITY, f64::NEG_INFINITY); 3];
    for q in pts {
        for a in 0..3 {
            if q[a].is_finite() {
                b[a].0 = b[a].0.min(q[a]);
                b[a].1 = b[a].1.max(q[a]);
            }
        }
    }
    (b[0].0 <= b[0].1).then_some(b)
}

/// Axes ordered by extent, longest first (ties keep x, y, z order).
pub(super) fn axes_by_extent(b: &[(f64, f64); 3]) -> [usize; 3] {
    let mut ax = [0usize, 1, 2];
    ax.sort_by(|&a, &c| {
        let ea = b[a].1 - b[a].0;
        let ec = b[c].1 - b[c].0;
        ec.partial_cmp(&ea).unwrap_or(std::cmp::Ordering::Equal)
    });
    // near-ties (within 1 %) keep the natural order
    let e = |a: usize| b[a].1 - b[a].0;
    if (e(ax[0]) - e(ax[1])).abs() <= 0.01 * e(ax[0]) && ax[0] > ax[1] {
        ax.swap(0, 1);
    }
    if (e(ax[1]) - e(ax[2])).abs() <= 0.01 * e(ax[0]) && ax[1] > ax[2] {
        ax.swap(1, 2);
    }
    ax
}

pub(super) const AXIS: [&str; 3] = ["x", "y", "z"];

/// A panel of the specimen `b` projected on axes `h` (horizontal) and `v`, one metre as long on
/// both, with `pad` (horizontal, vertical) of room around it.
pub(super) fn projection_panel(
    b: &[(f64, f64); 3],
    h: usize,
    v: usize,
    lu: &Unit,
    pad: (f64, f64),
) -> Panel {
    let f = lu.factor;
    let mut p = Panel::new(
        Axis::of(AXIS[h], lu, padded(b[h].0 * f, b[h].1 * f, pad.0)),
        Axis::of(AXIS[v], lu, padded(b[v].0 * f, b[v].1 * f, pad.1)),
    );
    p.equal_aspect = true;
    p
}

/// The specimen's bounding rectangle in the axes `h`, `v`, scaled by `f`.
pub(super) fn outline(b: &[(f64, f64); 3], h: usize, v: usize, f: f64) -> Layer {
    let (x0, x1, y0, y1) = (b[h].0 * f, b[h].1 * f, b[v].0 * f, b[v].1 * f);
    Layer::line(
        "",
        vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)],
        RGBColor(150, 150, 150),
    )
    .width(1)
}

/// The light silhouette of the undeformed specimen: its bars, as covered pixels.
pub(super) fn silhouette(ctx: &mut Ctx, i: usize, h: usize, v: usize, f: f64) -> Option<Layer> {
    let p = ctx.runs[i].snapshots.last()?.1.clone();
    let m = ctx.mesh(&p).ok()?;
    let q = |k: u32| {
        let p = m.points[k as usize];
        (p[h] * f, p[v] * f)
    };
    let segs: Vec<Segment> = m.lines.iter().map(|l| [q(l[0]), q(l[1])]).collect();
    (!segs.is_empty()).then_some(Layer::Raster {
        label: None,
        segs,
        color: RGBColor(228, 228, 228),
    })
}
