//! Drawing helpers shared by the figures: the embedded font, colours, unit scaling, tick labels,
//! ranges, and thinning of dense data to what the pixels can show.

use plotters::prelude::*;
use std::sync::Once;

/// Font family name under which the embedded DejaVu Sans is registered.
pub const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
static FONT_ONCE: Once = Once::new();

/// Registers the embedded font with plotters (once per process).
pub fn ensure_font() {
    FONT_ONCE.call_once(|| {
        for style in [
            FontStyle::Normal,
            FontStyle::Bold,
            FontStyle::Italic,
            FontStyle::Oblique,
        ] {
            let _ = plotters::style::register_font(FONT, style, FONT_BYTES);
        }
    });
}

// ---------------------------------------------------------------------------------------------
// colours

const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (214, 39, 40),
    (44, 160, 44),
    (255, 127, 14),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// The i-th colour of a palette of distinct colours.
pub fn color(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The viridis colour map at `t` in [0, 1] (clamped).
pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let l = |p: u8, q: u8| (p as f64 + (q as f64 - p as f64) * f).round() as u8;
    RGBColor(l(a.0, b.0), l(a.1, b.1), l(a.2, b.2))
}

pub const DAMAGED: RGBColor = RGBColor(255, 140, 0);
pub const BROKEN: RGBColor = RGBColor(200, 0, 0);
pub const INTACT: RGBColor = RGBColor(200, 200, 200);

// ---------------------------------------------------------------------------------------------
// units and ticks

/// A display unit: shown value = SI value × `factor`.
#[derive(Debug, Clone)]
pub struct Unit {
    pub factor: f64,
    pub label: String,
}

/// Chooses an SI prefix so that `max_abs` shows between 1 and 1000.
pub fn si_unit(max_abs: f64, base: &str) -> Unit {
    let prefixes = [
        (-9, "n"),
        (-6, "µ"),
        (-3, "m"),
        (0, ""),
        (3, "k"),
        (6, "M"),
        (9, "G"),
    ];
    if !(max_abs.is_finite() && max_abs > 0.0) {
        return Unit {
            factor: 1.0,
            label: base.to_string(),
        };
    }
    let e = (max_abs.log10() / 3.0).floor() as i32 * 3;
    let e = e.clamp(-9, 9);
    let p = prefixes
        .iter()
        .find(|(k, _)| *k == e)
        .map(|(_, p)| *p)
        .unwrap_or("");
    Unit {
        factor: 10f64.powi(-e),
        label: format!("{}{}", p, base),
    }
}

/// A unit written as a power of ten, for quantities whose prefixed form reads oddly (m/s²).
pub fn pow10_unit(max_abs: f64, base: &str) -> Unit {
    if !(max_abs.is_finite() && max_abs > 0.0) {
        return Unit {
            factor: 1.0,
            label: base.to_string(),
        };
    }
    let e = (max_abs.log10() / 3.0).floor() as i32 * 3;
    if e == 0 {
        return Unit {
            factor: 1.0,
            label: base.to_string(),
        };
    }
    Unit {
        factor: 10f64.powi(-e),
        label: format!("×10{} {}", superscript(e), base),
    }
}

fn superscript(e: i32) -> String {
    let digits = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if e < 0 {
        s.push('⁻');
    }
    for c in e.abs().to_string().chars() {
        s.push(digits[c.to_digit(10).unwrap() as usize]);
    }
    s
}

/// A "nice" step (1, 2 or 5 × 10^k) near `raw`.
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let n = if m < 1.5 {
        1.0
    } else if m < 3.5 {
        2.0
    } else if m < 7.5 {
        5.0
    } else {
        10.0
    };
    n * p
}

/// A tick formatter for an axis spanning `range` with about `n` labels: as many decimals as the
/// step needs, no more.
pub fn tick_fmt(range: &std::ops::Range<f64>, n: usize) -> impl Fn(&f64) -> String {
    let span = (range.end - range.start).abs();
    // the step plotters picks: the finest 1, 2 or 5 × 10^k that gives at most n labels
    let lo = range.start.min(range.end);
    let hi = range.start.max(range.end);
    let count = |step: f64| ((hi / step).floor() - (lo / step).ceil()).round() + 1.0;
    let mut step = nice_step(span / n.max(1) as f64 / 2.0);
    for _ in 0..8 {
        if count(step) > n.max(1) as f64 {
            step = nice_step(step * 2.2);
        }
    }
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10() - 1e-9).ceil().clamp(0.0, 9.0) as usize
    };
    let big = range.start.abs().max(range.end.abs());
    move |v: &f64| {
        if big >= 1e6 || (big < 1e-3 && big > 0.0) {
            format!("{:.1e}", v)
        } else {
            let s = format!("{:.*}", decimals, v);
            if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
                s[1..].to_string()
            } else {
                s
            }
        }
    }
}

/// A number with a few significant digits, for titles and tables.
pub fn fmt_num(v: f64) -> String {
    if !v.is_finite() {
        return format!("{}", v);
    }
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let d = (3 - a.log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{:.*}", d, v);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{:.3e}", v)
    }
}

/// A value in an SI unit with a prefix, e.g. "12.3 kN".
pub fn fmt_si(v: f64, base: &str) -> String {
    let u = si_unit(v.abs(), base);
    format!("{} {}", fmt_num(v * u.factor), u.label)
}

/// The smallest and the largest of the finite values given (empty: `lo` > `hi`).
#[derive(Debug, Clone, Copy)]
pub struct Extent {
    pub lo: f64,
    pub hi: f64,
}

impl Extent {
    pub const EMPTY: Extent = Extent {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    /// The extent of the finite values of `v`.
    pub fn of<'a>(v: impl IntoIterator<Item = &'a f64>) -> Extent {
        let mut e = Extent::EMPTY;
        for &x in v {
            e.add(x);
        }
        e
    }

    /// Takes in `x` when it is finite.
    pub fn add(&mut self, x: f64) {
        if x.is_finite() {
            self.lo = self.lo.min(x);
            self.hi = self.hi.max(x);
        }
    }

    pub fn is_empty(&self) -> bool {
        self.lo > self.hi
    }

    /// A range from zero (or from the minimum when it is negative) to above the maximum.
    pub fn range_from_zero(&self) -> std::ops::Range<f64> {
        from_zero(self.lo, self.hi)
    }
}

/// `(min, max)` of the finite values, or None.
pub fn bounds<'a>(v: impl IntoIterator<Item = &'a f64>) -> Option<(f64, f64)> {
    let e = Extent::of(v);
    (!e.is_empty()).then_some((e.lo, e.hi))
}

/// The largest magnitude of the finite values (0 without one).
pub fn max_abs<'a>(v: impl IntoIterator<Item = &'a f64>) -> f64 {
    bounds(v).map_or(0.0, |b| b.1.abs().max(b.0.abs()))
}

/// A range with a margin around `(lo, hi)`; never empty.
pub fn padded(lo: f64, hi: f64, frac: f64) -> std::ops::Range<f64> {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (0.0, 1.0)
    };
    let span = hi - lo;
    if span <= 0.0 || span < 1e-12 * lo.abs().max(hi.abs()) {
        let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
        return (lo - d)..(hi + d);
    }
    (lo - span * frac)..(hi + span * frac)
}

/// A range from zero (or from the minimum when it is negative) to above the maximum.
pub fn from_zero(lo: f64, hi: f64) -> std::ops::Range<f64> {
    let lo = lo.min(0.0);
    let hi = hi.max(0.0);
    let r = padded(lo, hi, 0.05);
    (if lo >= 0.0 { 0.0 } else { r.start })..r.end
}

// ---------------------------------------------------------------------------------------------
// thinning

/// Thins an x-sorted series to at most four points per pixel column (first, min, max, last of
/// each column, in order): the drawn line looks the same, peaks included.
pub fn thin_m4(xs: &[f64], ys: &[f64], x0: f64, x1: f64, columns: usize) -> Vec<(f64, f64)> {
    let n = xs.len().min(ys.len());
    if n <= 4 * columns.max(1) {
        return (0..n)
            .filter(|&i| xs[i].is_finite() && ys[i].is_finite())
            .map(|i| (xs[i], ys[i]))
            .collect();
    }
    let cols = columns.max(1) as f64;
    let span = (x1 - x0).abs().max(f64::MIN_POSITIVE);
    let mut out = Vec::with_capacity(4 * columns + 4);
    let mut cur: Option<i64> = None;
    let (mut first, mut lo, mut hi, mut last) = (0usize, 0usize, 0usize, 0usize);
    let flush = |out: &mut Vec<(f64, f64)>, f: usize, l: usize, h: usize, la: usize| {
        let mut idx = [f, l, h, la];
        idx.sort_unstable();
        let mut prev = usize::MAX;
        for i in idx {
            if i != prev {
                out.push((xs[i], ys[i]));
                prev = i;
            }
        }
    };
    for i in 0..n {
        let (x, y) = (xs[i], ys[i]);
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let c = ((x - x0) / span * cols).floor() as i64;
        if cur != Some(c) {
            if cur.is_some() {
                flush(&mut out, first, lo, hi, last);
            }
            cur = Some(c);
            first = i;
            lo = i;
            hi = i;
        }
        if y < ys[lo] {
            lo = i;
        }
        if y > ys[hi] {
            hi = i;
        }
        last = i;
    }
    if cur.is_some() {
        flush(&mut out, first, lo, hi, last);
    }
    out
}

/// Thins a polyline in any direction: drops each point that falls in the same pixel as the last
/// one kept.
pub fn thin_polyline(
    pts: &[(f64, f64)],
    xr: &std::ops::Range<f64>,
    yr: &std::ops::Range<f64>,
    (w, h): (u32, u32),
) -> Vec<(f64, f64)> {
    let sx = w as f64 / (xr.end - xr.start).abs().max(f64::MIN_POSITIVE);
    let sy = h as f64 / (yr.end - yr.start).abs().max(f64::MIN_POSITIVE);
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(pts.len().min(8192));
    let mut last: Option<(i64, i64)> = None;
    for (k, &(x, y)) in pts.iter().enumerate() {
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let p = (
            ((x - xr.start) * sx).floor() as i64,
            ((y - yr.start) * sy).floor() as i64,
        );
        if last != Some(p) || k + 1 == pts.len() {
            out.push((x, y));
            last = Some(p);
        }
    }
    out
}

/// Keeps one point per `cell`×`cell` pixel block, the last one given (so points drawn later,
/// e.g. later in time, stay on top). Order is preserved.
pub fn bin_points<T: Clone>(
    pts: &[(f64, f64, T)],
    xr: &std::ops::Range<f64>,
    yr: &std::ops::Range<f64>,
    (w, h): (u32, u32),
    cell: f64,
) -> Vec<(f64, f64, T)> {
    let cw = ((w as f64 / cell).ceil() as usize).max(1);
    let ch = ((h as f64 / cell).ceil() as usize).max(1);
    let sx = cw as f64 / (xr.end - xr.start).abs().max(f64::MIN_POSITIVE);
    let sy = ch as f64 / (yr.end - yr.start).abs().max(f64::MIN_POSITIVE);
    let mut owner = vec![usize::MAX; cw * ch];
    for (k, (x, y, _)) in pts.iter().enumerate() {
        if !(x.is_finite() && y.is_finite()) {
            continue;
        }
        let i = ((x - xr.start) * sx).floor();
        let j = ((y - yr.start) * sy).floor();
        if i < 0.0 || j < 0.0 || i >= cw as f64 || j >= ch as f64 {
            continue;
        }
        owner[j as usize * cw + i as usize] = k;
    }
    let mut keep: Vec<usize> = owner.into_iter().filter(|&k| k != usize::MAX).collect();
    keep.sort_unstable();
    keep.into_iter().map(|k| pts[k].clone()).collect()
}

/// Expands the ranges so that one metre is as many pixels along x as along y.
pub fn equal_aspect(
    xr: std::ops::Range<f64>,
    yr: std::ops::Range<f64>,
    (w, h): (u32, u32),
) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let dx = (xr.end - xr.start).max(1e-12);
    let dy = (yr.end - yr.start).max(1e-12);
    let sx = w as f64 / dx;
    let sy = h as f64 / dy;
    if sx > sy {
        // x has too many pixels per metre: widen x
        let nd = w as f64 / sy;
        let c = 0.5 * (xr.start + xr.end);
        ((c - nd / 2.0)..(c + nd / 2.0), yr)
    } else {
        let nd = h as f64 / sx;
        let c = 0.5 * (yr.start + yr.end);
        (xr, (c - nd / 2.0)..(c + nd / 2.0))
    }
}

/// A magnification factor for displacements: 1, 2 or 5 × 10^k, chosen so that the largest
/// displacement shows as about 5 % of `size`; never below 1.
pub fn magnification(max_disp: f64, size: f64) -> f64 {
    if !(max_disp.is_finite() && max_disp > 0.0 && size > 0.0) {
        return 1.0;
    }
    let raw = 0.05 * size / max_disp;
    if raw <= 1.0 {
        return 1.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    let m = raw / p;
    let n = if m >= 5.0 {
        5.0
    } else if m >= 2.0 {
        2.0
    } else {
        1.0
    };
    n * p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn m4_keeps_peaks() {
        let n = 100_000;
        let xs: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut ys = vec![0.0; n];
        ys[54_321] = 7.0;
        ys[12_345] = -3.0;
        let t = thin_m4(&xs, &ys, 0.0, n as f64, 500);
        assert!(t.len() <= 4 * 500 + 4);
        assert!(t.iter().any(|p| p.1 == 7.0));
        assert!(t.iter().any(|p| p.1 == -3.0));
        assert!(t.windows(2).all(|w| w[0].0 <= w[1].0));
    }

    #[test]
    fn units_and_numbers() {
        let u = si_unit(12_345.0, "N");
        assert_eq!(u.label, "kN");
        assert!((u.factor - 1e-3).abs() < 1e-15);
        assert_eq!(si_unit(4.5e-4, "m").label, "µm");
        assert_eq!(pow10_unit(2.0e5, "m/s²").label, "×10³ m/s²");
        assert_eq!(fmt_num(0.000123456), "1.235e-4");
        assert_eq!(fmt_num(12.3456), "12.35");
        assert_eq!(fmt_si(12_345.0, "N"), "12.35 kN");
        assert_eq!(magnification(1e-4, 0.1), 50.0);
        assert_eq!(magnification(1.0, 0.1), 1.0);
        let f = tick_fmt(&(0.0..1.0), 6);
        assert_eq!(f(&0.2), "0.2");
        assert_eq!(f(&-0.0), "0.0");
        // 0..5.6 with at most 10 labels: plotters steps by 1
        assert_eq!(tick_fmt(&(-0.3..5.6), 10)(&4.0), "4");
        assert_eq!(tick_fmt(&(0.0..14.8), 10)(&4.0), "4");
        assert_eq!(tick_fmt(&(0.0..0.3), 10)(&0.05), "0.05");
    }

    #[test]
    fn binning_keeps_last_per_cell() {
        let pts = vec![(0.1, 0.1, 1), (0.1001, 0.1, 2), (0.9, 0.9, 3)];
        let b = bin_points(&pts, &(0.0..1.0), &(0.0..1.0), (100, 100), 2.0);
        assert_eq!(b.iter().map(|p| p.2).collect::<Vec<_>>(), vec![2, 3]);
    }
}
