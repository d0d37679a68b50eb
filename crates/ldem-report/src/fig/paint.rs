//! Painting the layers of a panel, each thinned to what the panel's pixels can show: lines to
//! four points per pixel column (first, min, max, last) or to one point per pixel, points to one
//! per occupied pixel (one per marker-sized cell beyond 20 000), the last given on top, segments
//! to one per pair of end pixels; a raster layer is drawn as covered pixels (`raster`).

use super::draw::{Chart, FigResult, Frame};
use super::legend::legend_entry;
use super::raster::raster;
use super::{Layer, Segment};
use crate::plot::*;
use plotters::prelude::*;
use std::collections::HashSet;

pub(super) fn style(color: RGBColor, width: u32) -> ShapeStyle {
    ShapeStyle {
        color: color.to_rgba(),
        filled: false,
        stroke_width: width,
    }
}

/// A filled or hollow point.
pub(super) fn point_style(color: RGBColor, filled: bool) -> ShapeStyle {
    if filled {
        color.filled()
    } else {
        style(color, 1)
    }
}

fn thin_line(pts: &[(f64, f64)], sorted_x: bool, f: &Frame) -> Vec<(f64, f64)> {
    if sorted_x {
        let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
        let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
        thin_m4(&xs, &ys, f.xr.start, f.xr.end, f.dims.0 as usize)
    } else {
        thin_polyline(pts, &f.xr, &f.yr, f.dims)
    }
}

/// A line layer drawn solid or dashed, thinned to what the panel's pixels show (nothing for
/// the other layers): one drawing for the primary and the secondary axis.
pub(super) fn line_elements<DB: DrawingBackend>(
    layer: &Layer,
    f: &Frame,
) -> Vec<DynElement<'static, DB, (f64, f64)>> {
    let Layer::Line {
        pts,
        color,
        width,
        dashed,
        sorted_x,
        ..
    } = layer
    else {
        return Vec::new();
    };
    let pts = thin_line(pts, *sorted_x, f);
    let st = style(*color, *width);
    if *dashed {
        DashedLineSeries::new(pts, 7, 5, st)
            .into_iter()
            .map(IntoDynElement::into_dyn)
            .collect()
    } else {
        LineSeries::new(pts, st).collect()
    }
}

/// The points that show: up to 20 000, one per occupied pixel (every event that shows is
/// kept); beyond, one per marker-sized cell.
fn thin_points(pts: &[(f64, f64)], size: u32, f: &Frame) -> Vec<(f64, f64, ())> {
    let tagged: Vec<(f64, f64, ())> = pts.iter().map(|p| (p.0, p.1, ())).collect();
    let cell = if pts.len() <= 20_000 {
        1.0
    } else {
        (size as f64 + 1.0).max(3.0)
    };
    bin_points(&tagged, &f.xr, &f.yr, f.dims, cell)
}

/// Paints one layer and its legend entry.
pub(super) fn draw_layer<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    layer: &Layer,
    f: &Frame,
) -> FigResult
where
    DB::ErrorType: 'static,
{
    let anno = match layer {
        Layer::Line { .. } => chart.draw_series(line_elements(layer, f))?,
        Layer::Points {
            pts,
            color,
            size,
            filled,
            ..
        } => {
            let (st, s) = (point_style(*color, *filled), *size);
            let kept = thin_points(pts, s, f);
            chart.draw_series(kept.iter().map(|p| Circle::new((p.0, p.1), s, st)))?
        }
        Layer::ColorPoints { pts, size } => {
            let kept = bin_points(pts, &f.xr, &f.yr, f.dims, (*size as f64 + 1.0).max(2.0));
            let s = *size;
            chart.draw_series(
                kept.iter()
                    .map(|p| Circle::new((p.0, p.1), s, viridis(p.2).filled())),
            )?
        }
        Layer::Segments {
            segs, color, width, ..
        } => {
            let kept = dedupe_segments(chart, segs);
            let st = style(*color, *width);
            chart.draw_series(kept.iter().map(|s| PathElement::new(vec![s[0], s[1]], st)))?
        }
        Layer::Raster { label, segs, color } => {
            raster(chart, segs, *color)?;
            if label.is_none() {
                return Ok(());
            }
            // an empty series that carries the legend entry
            chart.draw_series(std::iter::empty::<Circle<(f64, f64), u32>>())?
        }
        Layer::Marker {
            x, y, color, size, ..
        } => chart.draw_series([
            Circle::new((*x, *y), *size, color.filled()),
            Circle::new((*x, *y), *size + 1, style(BLACK, 1)),
        ])?,
        Layer::ErrorBars { pts, color, .. } => {
            draw_error_bars(chart, pts, *color)?;
            let c = *color;
            chart.draw_series(pts.iter().map(|p| Circle::new((p.0, p.1), 3, c.filled())))?
        }
    };
    legend_entry(anno, layer);
    Ok(())
}

/// The bars ±σ of the points (x, y, σ) with a finite σ.
fn draw_error_bars<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    pts: &[(f64, f64, f64)],
    color: RGBColor,
) -> FigResult
where
    DB::ErrorType: 'static,
{
    let st = style(color, 1);
    let bars = pts.iter().filter(|p| p.2.is_finite());
    chart
        .draw_series(bars.map(|p| ErrorBar::new_vertical(p.0, p.1 - p.2, p.1, p.1 + p.2, st, 6)))?;
    Ok(())
}

/// Keeps one segment per pair of end pixels.
fn dedupe_segments<DB: DrawingBackend>(chart: &Chart<DB>, segs: &[Segment]) -> Vec<Segment> {
    if segs.len() < 2000 {
        return segs.to_vec();
    }
    let mut seen: HashSet<(i32, i32, i32, i32)> = HashSet::with_capacity(segs.len());
    let mut out = Vec::new();
    for s in segs {
        let a = chart.backend_coord(&s[0]);
        let b = chart.backend_coord(&s[1]);
        let key = if a <= b {
            (a.0, a.1, b.0, b.1)
        } else {
            (b.0, b.1, a.0, a.1)
        };
        if seen.insert(key) {
            out.push(*s);
        }
    }
    out
}
