//! The figure description that every figure of the report fills in, and that one `draw`
//! renders: a [`Figure`] is its file stem, title and caption and its panels (stacked or in a
//! grid, with an optional colour bar); a [`Panel`] is an x and a y [`Axis`] (a label with its
//! unit, and a range in that unit) and [`Layer`]s of lines, points, segments and markers, with
//! an optional [`Secondary`] y axis on the right and a legend.
//!
//! A figure builder (the `figures` module, the study's figures) does only what is its own:
//! reads the runs, picks the units from the data's bounds and fills the description. Everything
//! the figures share is done once, when the description is drawn: `draw` (the title, the panels'
//! areas, axes, ticks and grid, the colour bar), `paint` (each layer, thinned to what the pixels
//! can show), `legend` (its corner and glyphs), `raster` (very many segments as covered pixels)
//! and `render` (the PNG and SVG files).

mod draw;
mod layer;
mod legend;
mod paint;
mod raster;
mod render;

pub use layer::{lines_extent, Layer, Segment};

use crate::plot::Unit;
use plotters::prelude::SeriesLabelPosition;
use std::ops::Range;

/// One axis of a panel: its label (with the unit) and its range, in the unit of the label.
#[derive(Debug, Clone)]
pub struct Axis {
    pub label: String,
    pub range: Range<f64>,
}

impl Axis {
    pub fn new(label: impl Into<String>, range: Range<f64>) -> Self {
        Axis {
            label: label.into(),
            range,
        }
    }

    /// The axis of `quantity` in the unit `u`: labelled "quantity (unit)".
    pub fn of(quantity: &str, u: &Unit, range: Range<f64>) -> Self {
        Axis::new(format!("{quantity} ({})", u.label), range)
    }

    /// The time from zero to `tmax` seconds, in the unit `tu`.
    pub fn time(tu: &Unit, tmax: f64) -> Self {
        Axis::of("time", tu, 0.0..(tmax * tu.factor).max(1e-300))
    }
}

/// A secondary y axis on the right with its own lines.
#[derive(Debug, Clone)]
pub struct Secondary {
    pub y: Axis,
    pub layers: Vec<Layer>,
}

/// One set of axes.
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: Option<String>,
    pub x: Axis,
    pub y: Axis,
    /// one metre is as long on x as on y (the ranges grow to fit the panel)
    pub equal_aspect: bool,
    pub layers: Vec<Layer>,
    pub secondary: Option<Secondary>,
    /// where the legend goes; None: the corner that hides the fewest data points
    pub legend: Option<SeriesLabelPosition>,
}

impl Panel {
    /// A panel of the axes `x` and `y`, with no layer yet.
    pub fn new(x: Axis, y: Axis) -> Self {
        Panel {
            title: None,
            x,
            y,
            equal_aspect: false,
            layers: Vec::new(),
            secondary: None,
            legend: None,
        }
    }

    /// The panel drawing `layers`.
    pub fn with(mut self, layers: Vec<Layer>) -> Self {
        self.layers = layers;
        self
    }

    /// The panel under its own title.
    pub fn titled(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// The panel with a secondary y axis on the right (or none).
    pub fn right(mut self, secondary: Option<Secondary>) -> Self {
        self.secondary = secondary;
        self
    }
}

/// A whole figure: the file it is written to, what the report says of it, and what it draws.
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem, e.g. `load_displacement`.
    pub stem: String,
    pub title: String,
    /// The text under the figure in the report.
    pub caption: String,
    pub panels: Vec<Panel>,
    /// panels per row (1: stacked)
    pub cols: usize,
    /// relative heights of stacked panels (cols == 1)
    pub row_weights: Option<Vec<f64>>,
    /// a viridis colour bar on the right, with this label
    pub colorbar: Option<String>,
}

impl Figure {
    /// The panels stacked, without a colour bar.
    pub fn new(
        stem: impl Into<String>,
        title: impl Into<String>,
        caption: impl Into<String>,
        panels: Vec<Panel>,
    ) -> Self {
        Figure {
            stem: stem.into(),
            title: title.into(),
            caption: caption.into(),
            panels,
            cols: 1,
            row_weights: None,
            colorbar: None,
        }
    }

    /// A figure of one panel.
    pub fn single(
        stem: impl Into<String>,
        title: impl Into<String>,
        caption: impl Into<String>,
        panel: Panel,
    ) -> Self {
        Self::new(stem, title, caption, vec![panel])
    }

    /// The panels in rows of `cols`.
    pub fn cols(mut self, cols: usize) -> Self {
        self.cols = cols;
        self
    }
}
