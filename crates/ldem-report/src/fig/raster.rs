//! A layer of very many segments (the intact bars of a large lattice) drawn as the pixels they
//! cover, in horizontal runs of one colour.

use super::draw::{Chart, FigResult};
use super::Segment;
use plotters::prelude::*;

/// Draws the pixels that the segments cover, as horizontal runs of one colour.
pub(super) fn raster<DB: DrawingBackend>(
    chart: &Chart<DB>,
    segs: &[Segment],
    color: RGBColor,
) -> FigResult
where
    DB::ErrorType: 'static,
{
    let area = chart.plotting_area();
    let (w, h) = area.dim_in_pixel();
    let (bx, by) = area.get_base_pixel();
    let mut grid = Covered::new(w as i32, h as i32);
    for s in segs {
        let a = chart.backend_coord(&s[0]);
        let b = chart.backend_coord(&s[1]);
        grid.segment((a.0 - bx, a.1 - by), (b.0 - bx, b.1 - by));
    }
    let flat = area.strip_coord_spec();
    let fill = color.filled();
    for (start, end, y) in grid.runs() {
        flat.draw(&Rectangle::new([(start, y), (end, y + 1)], fill))?;
    }
    Ok(())
}

/// The pixels of a `w` × `h` plotting area that segments cover.
struct Covered {
    w: i32,
    h: i32,
    pixels: Vec<bool>,
}

impl Covered {
    fn new(w: i32, h: i32) -> Self {
        Covered {
            w,
            h,
            pixels: vec![false; (w.max(1) * h.max(1)) as usize],
        }
    }

    fn plot(&mut self, x: i32, y: i32) {
        if x >= 0 && y >= 0 && x < self.w && y < self.h {
            self.pixels[(y * self.w + x) as usize] = true;
        }
    }

    /// Covers the pixels of the segment from `(x0, y0)` to `(x1, y1)` (Bresenham), none when
    /// it lies wholly on one side of the area.
    fn segment(&mut self, (mut x0, mut y0): (i32, i32), (x1, y1): (i32, i32)) {
        let (w, h) = (self.w, self.h);
        if (x0 < 0 && x1 < 0) || (y0 < 0 && y1 < 0) || (x0 >= w && x1 >= w) || (y0 >= h && y1 >= h)
        {
            return;
        }
        let dx = (x1 - x0).abs();
        let dy = -(y1 - y0).abs();
        let sx = if x0 < x1 { 1 } else { -1 };
        let sy = if y0 < y1 { 1 } else { -1 };
        let mut err = dx + dy;
        let mut guard = 0;
        loop {
            self.plot(x0, y0);
            if (x0 == x1 && y0 == y1) || guard > 4 * (w + h) {
                break;
            }
            guard += 1;
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x0 += sx;
            }
            if e2 <= dx {
                err += dx;
                y0 += sy;
            }
        }
    }

    /// The runs of covered pixels, `(first x, x after the last, y)`, row by row.
    fn runs(&self) -> Vec<(i32, i32, i32)> {
        let w = self.w;
        let mut runs = Vec::new();
        for y in 0..self.h {
            let row = &self.pixels[(y * w) as usize..((y + 1) * w) as usize];
            let mut x = 0;
            while x < w {
                if row[x as usize] {
                    let start = x;
                    while x < w && row[x as usize] {
                        x += 1;
                    }
                    runs.push((start, x, y));
                } else {
                    x += 1;
                }
            }
        }
        runs
    }
}
