//! The legend of a panel: the corner it goes in (the one that hides the fewest data points),
//! its box, and the glyph of each entry, which looks like its layer.

use super::draw::{Chart, FigResult, Frame};
use super::paint::{point_style, style};
use super::{Layer, Panel};
use crate::plot::FONT;
use plotters::chart::SeriesAnno;
use plotters::prelude::*;
use std::ops::Range;

/// The corner of the panel with the fewest data points under a legend-sized box.
fn legend_pos(p: &Panel, f: &Frame) -> SeriesLabelPosition {
    if let Some(l) = &p.legend {
        return l.clone();
    }
    let (bw, bh) = legend_box_size(p, f.dims);
    let mut corners = Corners {
        counts: [0; 4],
        bw,
        bh,
    };
    corners.visit(&p.layers, &f.xr, &f.yr);
    if let Some(s) = &p.secondary {
        corners.visit(&s.layers, &f.xr, &s.y.range);
    }
    corners.emptiest()
}

/// The legend box as fractions of the plotting area `dims`: one 18-px row per entry, as wide
/// as the longest label.
fn legend_box_size(p: &Panel, dims: (u32, u32)) -> (f64, f64) {
    let labels: Vec<&str> = p
        .layers
        .iter()
        .chain(p.secondary.iter().flat_map(|s| s.layers.iter()))
        .filter_map(Layer::label)
        .collect();
    let longest = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0) as f64;
    let bw = ((longest * 7.6 + 60.0) / dims.0.max(1) as f64).clamp(0.1, 0.9);
    let bh = ((labels.len() as f64 * 18.0 + 24.0) / dims.1.max(1) as f64).clamp(0.08, 0.9);
    (bw, bh)
}

/// The data points under a legend box of `bw` × `bh` (fractions of the plotting area) in each
/// corner: upper left, upper right, lower left, lower right.
struct Corners {
    counts: [usize; 4],
    bw: f64,
    bh: f64,
}

impl Corners {
    fn count(&mut self, x: f64, y: f64, xr: &Range<f64>, yr: &Range<f64>) {
        let u = (x - xr.start) / (xr.end - xr.start);
        let v = (y - yr.start) / (yr.end - yr.start);
        if !(u.is_finite() && v.is_finite()) {
            return;
        }
        let left = u < self.bw;
        let right = u > 1.0 - self.bw;
        let top = v > 1.0 - self.bh;
        let bottom = v < self.bh;
        for (k, under) in [top && left, top && right, bottom && left, bottom && right]
            .into_iter()
            .enumerate()
        {
            if under {
                self.counts[k] += 1;
            }
        }
    }

    /// Counts the points of `layers` drawn on the ranges `xr`, `yr` (a marker counts fifty).
    fn visit(&mut self, layers: &[Layer], xr: &Range<f64>, yr: &Range<f64>) {
        for l in layers {
            match l {
                Layer::Line { pts, .. } | Layer::Points { pts, .. } => {
                    let step = (pts.len() / 4000).max(1);
                    for q in pts.iter().step_by(step) {
                        self.count(q.0, q.1, xr, yr);
                    }
                    // a line between sparse points still covers what lies between
                    if let Layer::Line { .. } = l {
                        for w in pts.windows(2).step_by(step) {
                            for k in 1..8 {
                                let f = k as f64 / 8.0;
                                let x = w[0].0 + f * (w[1].0 - w[0].0);
                                self.count(x, w[0].1 + f * (w[1].1 - w[0].1), xr, yr);
                            }
                        }
                    }
                }
                Layer::ColorPoints { pts, .. } => {
                    for q in pts.iter().step_by((pts.len() / 4000).max(1)) {
                        self.count(q.0, q.1, xr, yr);
                    }
                }
                Layer::Marker { x, y, .. } => {
                    for _ in 0..50 {
                        self.count(*x, *y, xr, yr);
                    }
                }
                Layer::ErrorBars { pts, .. } => {
                    for q in pts {
                        self.count(q.0, q.1, xr, yr);
                    }
                }
                _ => {}
            }
        }
    }

    /// The corner with the fewest points (the first of a tie).
    fn emptiest(&self) -> SeriesLabelPosition {
        let order = [
            SeriesLabelPosition::UpperLeft,
            SeriesLabelPosition::UpperRight,
            SeriesLabelPosition::LowerLeft,
            SeriesLabelPosition::LowerRight,
        ];
        let best = (0..4).min_by_key(|&i| (self.counts[i], i)).unwrap_or(0);
        order[best].clone()
    }
}

/// Draws the legend of the panel `p` in its corner.
pub(super) fn legend_box<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: &Panel,
    f: &Frame,
) -> FigResult
where
    DB::ErrorType: 'static,
{
    chart
        .configure_series_labels()
        .position(legend_pos(p, f))
        .background_style(WHITE.mix(0.88))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, 14))
        .margin(10)
        .draw()?;
    Ok(())
}

type PixelPath = Vec<(i32, i32)>;

fn legend_paths(dashed: bool) -> (PixelPath, PixelPath) {
    if dashed {
        (vec![(0, 0), (7, 0)], vec![(12, 0), (19, 0)])
    } else {
        (vec![(0, 0), (20, 0)], vec![(10, 0), (20, 0)])
    }
}

macro_rules! legend_line {
    ($c:expr, $d:expr) => {{
        let st = style($c, 2);
        let d = $d;
        move |(x, y): (i32, i32)| {
            let (a, b) = legend_paths(d);
            EmptyElement::at((x, y)) + PathElement::new(a, st) + PathElement::new(b, st)
        }
    }};
}

/// The legend glyph of points: one circle.
fn dot_glyph(size: u32, st: ShapeStyle) -> impl Fn((i32, i32)) -> Circle<(i32, i32), u32> {
    move |(x, y)| Circle::new((x + 10, y), size, st)
}

/// Labels the series `anno` that drew `layer`, with a glyph that looks like the layer.
pub(super) fn legend_entry<'a, DB: DrawingBackend + 'a>(
    anno: &mut SeriesAnno<'a, DB>,
    layer: &Layer,
) {
    let Some(lb) = layer.label() else {
        return;
    };
    let anno = anno.label(lb);
    match *layer {
        Layer::Line { color, dashed, .. } => anno.legend(legend_line!(color, dashed)),
        Layer::Segments { color, .. } | Layer::Raster { color, .. } => {
            anno.legend(legend_line!(color, false))
        }
        Layer::Points {
            color,
            size,
            filled,
            ..
        } => anno.legend(dot_glyph(size.max(3), point_style(color, filled))),
        Layer::Marker { color, size, .. } => anno.legend(dot_glyph(size, color.filled())),
        Layer::ErrorBars { color, .. } => anno.legend(dot_glyph(3, color.filled())),
        Layer::ColorPoints { .. } => anno,
    };
}
