//! Drawing a [`Figure`]: its title, the areas of its panels (stacked, by weight, or in a grid)
//! and its colour bar; and each panel: its title fitted to its width, its axes with their
//! labels and ticks, the grid, the secondary axis, the layers and the legend.

use super::legend::{legend_box, legend_entry};
use super::paint::{draw_layer, line_elements, style};
use super::{Figure, Layer, Panel, Secondary};
use crate::plot::*;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ops::Range;

pub(super) type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub type FigResult = Result<(), Box<dyn std::error::Error>>;

/// What the layers of a panel are drawn on: the ranges of its axes and the size in pixels of
/// its plotting area.
#[derive(Debug, Clone)]
pub(super) struct Frame {
    pub(super) xr: Range<f64>,
    pub(super) yr: Range<f64>,
    pub(super) dims: (u32, u32),
}

/// The number of tick labels along x and y.
type Ticks = (usize, usize);

impl Figure {
    /// Draws the figure on any plotters backend.
    pub fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> FigResult
    where
        DB::ErrorType: 'static,
    {
        let area = root.margin(6, 4, 4, 8);
        let area = area.titled(&self.title, (FONT, 22).into_font().color(&BLACK))?;
        let (main, bar) = match &self.colorbar {
            Some(label) => {
                let w = area.dim_in_pixel().0;
                let (a, b) = area.split_horizontally(w.saturating_sub(120));
                (a, Some((b, label)))
            }
            None => (area, None),
        };
        for (p, a) in self.panels.iter().zip(self.panel_areas(&main).iter()) {
            draw_panel(a, p)?;
        }
        if let Some((b, label)) = bar {
            draw_colorbar(&b, label)?;
        }
        Ok(())
    }

    /// The areas of the panels in `main`: in rows of `cols`, or stacked (by their row weights).
    fn panel_areas<DB: DrawingBackend>(
        &self,
        main: &DrawingArea<DB, Shift>,
    ) -> Vec<DrawingArea<DB, Shift>> {
        let n = self.panels.len().max(1);
        if self.cols > 1 {
            let rows = n.div_ceil(self.cols);
            return main.split_evenly((rows, self.cols));
        }
        match &self.row_weights {
            Some(wts) if wts.len() == n => {
                let total: f64 = wts.iter().sum();
                let h = main.dim_in_pixel().1 as f64;
                let mut acc = 0.0;
                let mut breaks = Vec::new();
                for w in &wts[..n - 1] {
                    acc += w / total * h;
                    breaks.push(acc.round() as i32);
                }
                main.split_by_breakpoints(Vec::<i32>::new(), breaks)
            }
            _ => main.split_evenly((n, 1)),
        }
    }
}

fn draw_colorbar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, label: &str) -> FigResult
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(70)
        .margin_left(24)
        .margin_right(4)
        .right_y_label_area_size(66)
        .x_label_area_size(0)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    let f = |v: &f64| format!("{:.1}", v);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_label_formatter(&f)
        .y_desc(label)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()?;
    let n = 128;
    chart.draw_series((0..n).map(|i| {
        let a = i as f64 / n as f64;
        let b = (i + 1) as f64 / n as f64;
        Rectangle::new([(0.0, a), (1.0, b)], viridis(0.5 * (a + b)).filled())
    }))?;
    chart.draw_series(std::iter::once(Rectangle::new(
        [(0.0, 0.0), (1.0, 1.0)],
        style(BLACK, 1),
    )))?;
    Ok(())
}

/// A panel title that fits the panel's width: at 16 px, else at a smaller size down to 11 px,
/// else cut with an ellipsis, so that the titles of panels side by side never run into each
/// other.
fn fitted_title<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str) -> (String, u32) {
    let room = area.dim_in_pixel().0.saturating_sub(8);
    let width = |t: &str, size: u32| {
        area.estimate_text_size(t, &(FONT, size).into_font().color(&BLACK))
            .map_or(u32::MAX, |d| d.0)
    };
    for size in [16, 14, 12, 11] {
        if width(title, size) <= room {
            return (title.to_string(), size);
        }
    }
    let mut cut: Vec<char> = title.chars().collect();
    while !cut.is_empty() {
        cut.pop();
        let t: String = cut.iter().collect::<String>() + "…";
        if width(&t, 11) <= room {
            return (t, 11);
        }
    }
    (String::new(), 11)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> FigResult
where
    DB::ErrorType: 'static,
{
    let area = match &p.title {
        Some(t) => {
            let (text, size) = fitted_title(area, t);
            area.titled(&text, (FONT, size).into_font().color(&BLACK))?
        }
        None => area.clone(),
    };
    let (w, h) = area.dim_in_pixel();
    let small = h < 240;
    // at most one x label per 80 pixels: a label such as 0.0015 takes some 50 at size 14
    let ticks = ((w as usize / 80).clamp(3, 10), if small { 5 } else { 10 });
    let mut b = chart_builder(&area, p, small);
    let (xr, yr) = if p.equal_aspect {
        let probe = b.build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
        let dims = probe.plotting_area().dim_in_pixel();
        equal_aspect(p.x.range.clone(), p.y.range.clone(), dims)
    } else {
        (p.x.range.clone(), p.y.range.clone())
    };
    let chart: Chart<DB> = b.build_cartesian_2d(xr.clone(), yr.clone())?;
    let dims = chart.plotting_area().dim_in_pixel();
    let frame = Frame { xr, yr, dims };
    match &p.secondary {
        None => draw_axes(chart, p, &frame, ticks),
        Some(sec) => draw_dual_axes(chart, p, sec, &frame, ticks),
    }
}

/// The chart of a panel: its margins and the room of its axis labels.
fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    p: &Panel,
    small: bool,
) -> ChartBuilder<'a, 'b, DB> {
    let mut b = ChartBuilder::on(area);
    b.margin(6)
        .margin_right(if p.secondary.is_some() { 6 } else { 22 });
    b.x_label_area_size(if p.x.label.is_empty() {
        26
    } else if small {
        42
    } else {
        50
    })
    .y_label_area_size(84);
    if p.secondary.is_some() {
        b.right_y_label_area_size(84);
    }
    b
}

/// A panel without a secondary axis: the mesh, the layers, the legend.
fn draw_axes<'a, DB: DrawingBackend + 'a>(
    mut chart: Chart<'a, DB>,
    p: &Panel,
    frame: &Frame,
    ticks: Ticks,
) -> FigResult
where
    DB::ErrorType: 'static,
{
    configure_mesh(&mut chart, p, frame, ticks)?;
    for l in &p.layers {
        draw_layer(&mut chart, l, frame)?;
    }
    if p.layers.iter().any(|l| l.label().is_some()) {
        legend_box(&mut chart, p, frame)?;
    }
    Ok(())
}

/// A panel with a secondary axis on the right, which draws lines only.
fn draw_dual_axes<'a, DB: DrawingBackend + 'a>(
    chart: Chart<'a, DB>,
    p: &Panel,
    sec: &Secondary,
    frame: &Frame,
    ticks: Ticks,
) -> FigResult
where
    DB::ErrorType: 'static,
{
    // the secondary axis takes the right label area before the primary mesh is drawn
    let mut dual = chart.set_secondary_coord(frame.xr.clone(), sec.y.range.clone());
    configure_mesh(&mut dual, p, frame, ticks)?;
    let yf2 = tick_fmt(&sec.y.range, ticks.1);
    dual.configure_secondary_axes()
        .y_desc(&sec.y.label)
        .y_labels(ticks.1)
        .y_label_formatter(&yf2)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()?;
    for l in &p.layers {
        draw_layer(&mut dual, l, frame)?;
    }
    let sec_frame = Frame {
        yr: sec.y.range.clone(),
        ..frame.clone()
    };
    for l in &sec.layers {
        if let Layer::Line { .. } = l {
            let anno = dual.draw_secondary_series(line_elements(l, &sec_frame))?;
            legend_entry(anno, l);
        }
    }
    if p.layers
        .iter()
        .chain(&sec.layers)
        .any(|l| l.label().is_some())
    {
        legend_box(&mut dual, p, frame)?;
    }
    Ok(())
}

fn configure_mesh<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    p: &Panel,
    f: &Frame,
    (nx, ny): Ticks,
) -> FigResult
where
    DB::ErrorType: 'static,
{
    let xf = tick_fmt(&f.xr, nx);
    let yf = tick_fmt(&f.yr, ny);
    let mut m = chart.configure_mesh();
    m.x_desc(&p.x.label)
        .y_desc(&p.y.label)
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .max_light_lines(1)
        .bold_line_style(RGBColor(220, 220, 220));
    if p.equal_aspect {
        m.light_line_style(WHITE.mix(0.0));
    } else {
        m.light_line_style(RGBColor(242, 242, 242));
    }
    m.draw()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A title longer than its panel is drawn smaller or cut, never wider than the panel: the
    /// four-run comparison's "Demo disk, seed 1, …: t = 10.75 ms (t/T = 1.00), deformation ×2"
    /// in a 300-pixel panel; a short one keeps its 16 px.
    #[test]
    fn panel_titles_fit_their_panel() {
        ensure_font();
        let mut buf = vec![0u8; 300 * 100 * 3];
        let area = BitMapBackend::with_buffer(&mut buf, (300, 100)).into_drawing_area();
        let long = "Demo disk, seed 1, a longer title: t = 10.75 ms (t/T = 1.00), deformation ×2";
        let (text, size) = fitted_title(&area, long);
        let w = area
            .estimate_text_size(&text, &(FONT, size).into_font().color(&BLACK))
            .unwrap()
            .0;
        assert!(
            w <= 292 && size >= 11 && text.ends_with('…'),
            "{text} {size} {w}"
        );
        assert_eq!(fitted_title(&area, "seed 1"), ("seed 1".to_string(), 16));
    }
}
