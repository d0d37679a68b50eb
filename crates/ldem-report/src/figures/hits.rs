//! The figures of the AE analysis (`ae/`): cumulative hits and hit energy against time, the
//! b-value over time, and the RA–AF classification of the hits.

use super::*;

/// `ae_cumulative_hits` and `ae_cumulative_energy`: the cumulative count of the hits of each
/// source over time, and the log10 of the sensors' cumulative hit energy (the catalogue's, in
/// J, is another quantity and left out), each with the load on the right axis. The energy is on
/// a log scale because the split of a specimen holds nearly all of it (10⁸–10¹⁰ times what came
/// before on the Brazilian disk), and it follows the sources where a saturated count does not
/// (docs/user-guide.md, "Read the hits' energy, not their count").
pub fn ae_cumulative(ctx: &mut Ctx) -> Built {
    let runs = ae_runs(ctx);
    let tf = TimeFrame::of(ctx);
    let s = cumulative_series(ctx, &runs, &tf);
    if s.counts.is_empty() {
        return Err(why_no_ae(ctx, AeFile::Cumulative));
    }
    let load = tf.load_axis(ctx, &runs, s.fmax);
    let time = tf.axis("time", s.tmax);
    let hits = Axis::new("cumulative hits", from_zero(0.0, s.nmax));
    let mut out = vec![Figure::single(
        "ae_cumulative_hits",
        "Cumulative AE hits",
        "Cumulative number of AE hits of each source (a sensor, or the bar-event catalogue) over time, from \
         ae/cumulative.csv, with the load on the right axis.",
        Panel::new(time.clone(), hits).with(s.counts).right(load.clone()),
    )];
    if !s.energies.is_empty() {
        let unit = ae_unit(ctx, &runs, "cumulative_energy").unwrap_or_else(|| "energy unit".into());
        let (lo, hi) = (s.energy.lo, s.energy.hi);
        let pad = 0.05 * (hi - lo).max(1.0);
        let energy = Axis::new(
            format!("log10 of the cumulative hit energy ({unit})"),
            (lo - pad)..(hi + pad),
        );
        out.push(Figure::single(
            "ae_cumulative_energy",
            "Cumulative AE hit energy",
            "The log10 of each sensor's cumulative hit energy over time, from ae/cumulative.csv, \
             with the load on the right axis. Read activity here rather than in the hit count: \
             under a continuous emission the count follows the acquisition's timing (at most one \
             hit per HDT + HLT), the energy the sources.",
            Panel::new(time, energy).with(s.energies).right(load),
        ));
    }
    Ok(out)
}

/// The series of `ae/cumulative.csv`: the hits of each source and the log10 of each sensor's
/// hit energy, with their extents and the largest load of the runs that have them.
struct AeCumulative {
    counts: Vec<Layer>,
    energies: Vec<Layer>,
    /// the latest time, on the axis
    tmax: f64,
    nmax: f64,
    /// the log10 of the energies
    energy: Extent,
    /// the largest load, N
    fmax: f64,
}

/// The cumulative hits and hit energy of each source of the AE runs `runs`.
fn cumulative_series(ctx: &Ctx, runs: &[usize], tf: &TimeFrame) -> AeCumulative {
    let mut s = AeCumulative {
        counts: Vec::new(),
        energies: Vec::new(),
        tmax: 0.0,
        nmax: 0.0,
        energy: Extent::EMPTY,
        fmax: 0.0,
    };
    // the sources drawn so far: each its own colour
    let mut k = 0;
    for &i in runs {
        let r = &ctx.runs[i];
        let Some(c) = r.ae.as_ref().unwrap().cumulative.as_ref() else {
            continue;
        };
        let (Some(t), Some(n)) = (c.col("time_s"), c.col("cumulative_hits")) else {
            continue;
        };
        let energy = c.col("cumulative_energy");
        let src = sources(c);
        let f = tf.factor(r);
        for name in distinct(&src) {
            let mut rows: Vec<usize> = (0..c.rows).filter(|&j| src[j] == name).collect();
            rows.sort_by(|&a, &b| t[a].total_cmp(&t[b]));
            let pts: Vec<(f64, f64)> = rows.iter().map(|&j| (t[j] * f, n[j])).collect();
            if let Some(&j) = rows.last().filter(|_| f.is_finite()) {
                s.tmax = s.tmax.max(t[j] * f);
            }
            s.nmax = s
                .nmax
                .max(bounds(pts.iter().map(|p| &p.1)).map(|b| b.1).unwrap_or(0.0));
            let label = format!("{}{}", run_prefix(ctx, r), name);
            if let Some(e) = energy.filter(|_| name != "catalogue") {
                let logs: Vec<(f64, f64)> = (rows.iter())
                    .filter(|&&j| e[j] > 0.0 && e[j].is_finite())
                    .map(|&j| (t[j] * f, e[j].log10()))
                    .collect();
                if let Some(b) = bounds(logs.iter().map(|p| &p.1)) {
                    (s.energy.lo, s.energy.hi) = (s.energy.lo.min(b.0), s.energy.hi.max(b.1));
                    s.energies.extend(marks(&logs, color(k)));
                    s.energies
                        .push(Layer::time_line(label.clone(), logs, color(k)));
                }
            }
            s.counts.extend(marks(&pts, color(k)));
            s.counts.push(Layer::time_line(label, pts, color(k)));
            k += 1;
        }
        if let Some(l) = &r.load {
            s.fmax = s.fmax.max(bounds(&l.force).map(|b| b.1).unwrap_or(0.0));
        }
    }
    s
}

/// Fewest points of a cumulative curve drawn as a line only; below, each point is marked too
/// (a source of one hit is a single point, which a line does not show).
const MARKED_BELOW: usize = 30;

/// The points of a short curve as marks (none for a long one).
fn marks(pts: &[(f64, f64)], c: RGBColor) -> Option<Layer> {
    (pts.len() < MARKED_BELOW).then(|| Layer::points("", pts.to_vec(), c, 4))
}

/// The b-value of each sensor's hits and of the catalogue over time.
pub fn ae_bvalue(ctx: &mut Ctx) -> Built {
    let tf = TimeFrame::of(ctx);
    let mut layers = Vec::new();
    let (mut tmax, mut blo, mut bhi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    for (k, (label, pts)) in bvalue_series(ctx, &tf).into_iter().enumerate() {
        for p in &pts {
            tmax = tmax.max(p.0);
            let s = if p.2.is_finite() { p.2 } else { 0.0 };
            blo = blo.min(p.1 - s);
            bhi = bhi.max(p.1 + s);
        }
        let c = color(k);
        let line: Series = pts.iter().map(|p| (p.0, p.1)).collect();
        layers.push(Layer::line("", line.clone(), c).width(1));
        if pts.len() > 300 {
            layers.push(Layer::points(label, line, c, 2));
        } else {
            layers.push(Layer::ErrorBars {
                label: Some(label),
                pts,
                color: c,
            });
        }
    }
    if layers.is_empty() {
        return Err(why_no_ae(ctx, AeFile::Bvalue));
    }
    let panel = Panel::new(
        tf.axis("end of the window", tmax * 1.03),
        Axis::new("b-value", padded(blo.min(bhi), bhi, 0.08)),
    );
    Ok(vec![Figure::single(
        "ae_bvalue",
        "b-value over time",
        "The b-value of the hits in a sliding window, at the end time of each window, with its uncertainty σ as \
         error bars (ae/bvalue_time.csv). A falling b-value means that larger events take a growing share: \
         damage localising into a macro-crack.",
        panel.with(layers),
    )])
}

/// The b-values of the windows of one source: (end time, b, σ), sorted by time.
type Windows = Vec<(f64, f64, f64)>;

/// The b-values of each source of `ae/bvalue_time.csv` of every AE run, labelled, with the
/// windows' end times on the clock `tf`.
fn bvalue_series(ctx: &Ctx, tf: &TimeFrame) -> Vec<(String, Windows)> {
    let mut out = Vec::new();
    for &i in &ae_runs(ctx) {
        let r = &ctx.runs[i];
        let Some(c) = r.ae.as_ref().unwrap().bvalue.as_ref() else {
            continue;
        };
        let (Some(t), Some(b)) = (c.col("window_end_time_s"), c.col("b")) else {
            continue;
        };
        let sig = c.col("sigma");
        let src = sources(c);
        let f = tf.factor(r);
        for s in distinct(&src) {
            let mut pts: Windows = (0..c.rows)
                .filter(|&j| src[j] == s && b[j].is_finite() && (t[j] * f).is_finite())
                .map(|j| {
                    let sigma = sig.map(|x| x[j]).unwrap_or(f64::NAN);
                    (t[j] * f, b[j], sigma)
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            out.push((format!("{}{}", run_prefix(ctx, r), s), pts));
        }
    }
    out
}

/// The slope k of the RA–AF dividing line AF = k·RA (AF in Hz, RA in s per signal unit).
fn ra_af_slope(
    ae: &AeData,
    ra: &[f64],
    af: &[f64],
    class: Option<&[String]>,
) -> Option<(f64, &'static str)> {
    // the slope the analysis classified the hits with
    let given = (ae.summary.as_ref()).and_then(|s| s.options.get("ra_af_slope")?.as_f64());
    if let Some(k) = given {
        if k > 0.0 {
            return Some((k, "ae/ae_summary.json"));
        }
    }
    // from the classes: between the largest AF/RA of one class and the smallest of the other
    let class = class?;
    let names = distinct(class);
    if names.len() != 2 {
        return None;
    }
    let ratio = |name: &str| -> Vec<f64> {
        (0..ra.len())
            .filter(|&j| class[j] == name && ra[j] > 0.0 && af[j].is_finite())
            .map(|j| af[j] / ra[j])
            .collect()
    };
    let a = ratio(&names[0]);
    let b = ratio(&names[1]);
    let (amin, amax) = bounds(&a)?;
    let (bmin, bmax) = bounds(&b)?;
    let k = if amin >= bmax {
        (amin * bmax).sqrt()
    } else if bmin >= amax {
        (bmin * amax).sqrt()
    } else {
        return None;
    };
    (k > 0.0).then_some((k, "the classes of ae/hits.csv"))
}

/// The RA–AF classification of the hits, with the dividing line.
pub fn ae_ra_af(ctx: &mut Ctx) -> Built {
    let (sets, slope) = ra_af_sets(ctx);
    if sets.iter().all(|s| s.1.is_empty()) {
        return Err(why_no_ae(ctx, AeFile::Hits));
    }
    let (mut ramax, mut afmax) = (0.0f64, 0.0f64);
    for p in sets.iter().flat_map(|s| &s.1) {
        ramax = ramax.max(p.0);
        afmax = afmax.max(p.1);
    }
    let rau = pow10_unit(ramax, "s/unit");
    let afu = si_unit(afmax, "Hz");
    let ra = Axis::of(
        "RA = rise time / amplitude",
        &rau,
        from_zero(0.0, ramax * rau.factor),
    );
    let af = Axis::of(
        "AF = counts / duration",
        &afu,
        from_zero(0.0, afmax * afu.factor),
    );
    let (xr, yr) = (ra.range.clone(), af.range.clone());
    let mut p = Panel::new(ra, af);
    for (label, pts, c) in sets {
        let pts = pts
            .into_iter()
            .map(|(a, b)| (a * rau.factor, b * afu.factor))
            .collect();
        p.layers.push(Layer::points(label, pts, c, 3));
    }
    let (line, slope_text) = dividing_line(slope, &rau, &afu, (xr.end, yr.end));
    p.layers.extend(line);
    Ok(vec![Figure::single(
        "ae_ra_af",
        "RA–AF crack classification",
        format!(
            "Average frequency (AF) against rise angle (RA) of every AE hit (ae/hits.csv). {}",
            slope_text
        ),
        p,
    )])
}

/// The dashed line AF = k·RA of the `slope` k (and where it was read) in the units `rau` and
/// `afu`, up to the edges `ra_end`, `af_end` of the panel, and what the caption says of it.
fn dividing_line(
    slope: Option<(f64, &str)>,
    rau: &Unit,
    afu: &Unit,
    (ra_end, af_end): (f64, f64),
) -> (Option<Layer>, String) {
    let Some((s, from)) = slope else {
        let none = "No dividing line: neither ae/ae_summary.json nor the classes give its slope.";
        return (None, none.to_string());
    };
    // AF[Hz] = s * RA[s/unit]  →  in display units
    let kd = s * afu.factor / rau.factor;
    let x_end = ra_end.min(if kd > 0.0 { af_end / kd } else { ra_end });
    let line = Layer::line(
        format!("dividing line AF = k·RA, k = {}", fmt_num(s)),
        vec![(0.0, 0.0), (x_end, kd * x_end)],
        BLACK,
    )
    .dashed();
    let text = format!(
        "The dashed line AF = k·RA with k = {} Hz per (s/unit), from {}, divides tensile cracks (above: high AF, low RA) \
         from shear cracks (below).",
        fmt_num(s),
        from
    );
    (Some(line), text)
}

/// Sets of RA–AF points `(label, (RA, AF), colour)`, and the slope of the dividing line with
/// where it was read.
type RaAfSets = (Vec<(String, Series, RGBColor)>, Option<(f64, &'static str)>);

/// The hits (RA, AF) of every AE run: by class for a single run, one set per run in a
/// comparison; and the slope of the dividing line, from the first run that gives one.
fn ra_af_sets(ctx: &Ctx) -> RaAfSets {
    let mut sets = Vec::new();
    let mut slope = None;
    for &i in &ae_runs(ctx) {
        let r = &ctx.runs[i];
        let ae = r.ae.as_ref().unwrap();
        let Some(h) = ae.hits.as_ref() else { continue };
        let (Some(ra), Some(af)) = (h.col("ra"), h.col("af_hz")) else {
            continue;
        };
        let class = h.text("class");
        if slope.is_none() {
            slope = ra_af_slope(ae, ra, af, class);
        }
        let groups: Vec<String> = match class {
            Some(c) if !ctx.compare() => distinct(c),
            _ => vec![String::new()],
        };
        for g in groups {
            let pts: Vec<(f64, f64)> = (0..h.rows)
                .filter(|&j| g.is_empty() || class.is_some_and(|c| c[j] == g))
                .filter(|&j| ra[j].is_finite() && af[j].is_finite())
                .map(|j| (ra[j], af[j]))
                .collect();
            let name = if ctx.compare() {
                &r.label
            } else if g.is_empty() {
                "hits"
            } else {
                &g
            };
            let label = format!("{} ({} hits)", name, pts.len());
            let class = g.to_ascii_lowercase();
            let c = if ctx.compare() {
                color(i)
            } else if class.contains("shear") {
                color(1)
            } else if class.contains("tens") {
                color(0)
            } else {
                color(sets.len() + 2)
            };
            sets.push((label, pts, c));
        }
    }
    (sets, slope)
}
