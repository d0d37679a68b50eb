//! The layers a panel draws — lines, points, points coloured by a value, segments, segments as
//! covered pixels, markers, error bars — and their constructors.

use crate::plot::Extent;
use plotters::style::RGBColor;

/// A segment between two points.
pub type Segment = [(f64, f64); 2];

/// One layer of a panel.
#[derive(Debug, Clone)]
pub enum Layer {
    Line {
        label: Option<String>,
        pts: Vec<(f64, f64)>,
        color: RGBColor,
        width: u32,
        dashed: bool,
        /// x never decreases: thin by pixel column
        sorted_x: bool,
    },
    Points {
        label: Option<String>,
        pts: Vec<(f64, f64)>,
        color: RGBColor,
        size: u32,
        filled: bool,
    },
    /// Points coloured by a value in [0, 1] (viridis); give them sorted by value.
    ColorPoints {
        pts: Vec<(f64, f64, f64)>,
        size: u32,
    },
    Segments {
        label: Option<String>,
        segs: Vec<Segment>,
        color: RGBColor,
        width: u32,
    },
    /// Many segments drawn as covered pixels (one colour, no width).
    Raster {
        label: Option<String>,
        segs: Vec<Segment>,
        color: RGBColor,
    },
    Marker {
        label: Option<String>,
        x: f64,
        y: f64,
        color: RGBColor,
        size: u32,
    },
    ErrorBars {
        label: Option<String>,
        pts: Vec<(f64, f64, f64)>,
        color: RGBColor,
    },
}

impl Layer {
    pub fn line(label: impl Into<String>, pts: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Layer::Line {
            label: legend_label(label),
            pts,
            color,
            width: 2,
            dashed: false,
            sorted_x: false,
        }
    }

    pub fn time_line(label: impl Into<String>, pts: Vec<(f64, f64)>, color: RGBColor) -> Self {
        let mut l = Self::line(label, pts, color);
        if let Layer::Line { sorted_x, .. } = &mut l {
            *sorted_x = true;
        }
        l
    }

    pub fn dashed(self) -> Self {
        self.dashed_if(true)
    }

    /// A line dashed when `d` (solid otherwise, as it was).
    pub fn dashed_if(mut self, d: bool) -> Self {
        if let Layer::Line { dashed, .. } = &mut self {
            *dashed |= d;
        }
        self
    }

    pub fn width(mut self, w: u32) -> Self {
        if let Layer::Line { width, .. } = &mut self {
            *width = w;
        }
        self
    }

    pub fn points(
        label: impl Into<String>,
        pts: Vec<(f64, f64)>,
        color: RGBColor,
        size: u32,
    ) -> Self {
        Layer::Points {
            label: legend_label(label),
            pts,
            color,
            size,
            filled: true,
        }
    }

    /// Points drawn as rings.
    pub fn hollow(mut self) -> Self {
        if let Layer::Points { filled, .. } = &mut self {
            *filled = false;
        }
        self
    }

    /// Segments `width` pixels wide.
    pub fn segments(
        label: impl Into<String>,
        segs: Vec<Segment>,
        color: RGBColor,
        width: u32,
    ) -> Self {
        Layer::Segments {
            label: legend_label(label),
            segs,
            color,
            width,
        }
    }

    /// The layer's entry in the legend, if it has one.
    pub(super) fn label(&self) -> Option<&str> {
        match self {
            Layer::Line { label, .. }
            | Layer::Points { label, .. }
            | Layer::Segments { label, .. }
            | Layer::Raster { label, .. }
            | Layer::Marker { label, .. }
            | Layer::ErrorBars { label, .. } => label.as_deref(),
            Layer::ColorPoints { .. } => None,
        }
    }
}

/// A legend entry: none for an empty label.
fn legend_label(label: impl Into<String>) -> Option<String> {
    let l: String = label.into();
    (!l.is_empty()).then_some(l)
}

/// The extents along x and along y of the points of the lines among `layers`.
pub fn lines_extent(layers: &[Layer]) -> (Extent, Extent) {
    let (mut x, mut y) = (Extent::EMPTY, Extent::EMPTY);
    for l in layers {
        if let Layer::Line { pts, .. } = l {
            for p in pts {
                x.add(p.0);
                y.add(p.1);
            }
        }
    }
    (x, y)
}
