//! The figures of the AE analysis (`ae/`): cumulative hits and hit energy against time, the
//! b-value over time, and the RA–AF classification of the hits.

use super::*;

/// `ae_cumulative_hits` and `ae_cumulative_energy`: the cumulative count of the hits of each
/// source over time, and the log10 of the sensors' cumulative hit energy (the catalogue's, in
/// J, is another quantity and left out), each with the load on the right axis. The energy is on
/// a log scale because the split of a specimen holds nearly all of it (10⁸–10¹⁰ times what came
/// before on the Brazilian disk), and it follows the sources where a saturated count does not
/// (docs/user-guide.md, "Read the hits' energy, not their count").
pub fn ae_cumulative(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let runs = ae_runs(ctx);
    let tu = time_unit(ctx.runs);
    let (mut counts, mut energies) = (Vec::new(), Vec::new());
    let (mut tmax, mut nmax, mut fmax) = (0.0f64, 0.0f64, 0.0f64);
    let (mut elo, mut ehi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut k = 0;
    for &i in &runs {
        let r = &ctx.runs[i];
        let Some(c) = r.ae.as_ref().unwrap().cumulative.as_ref() else {
            continue;
        };
        let (Some(t), Some(n)) = (c.col("time_s"), c.col("cumulative_hits")) else {
            continue;
        };
        let energy = c.col("cumulative_energy");
        let src = sources(c);
        for s in distinct(&src) {
            let mut rows: Vec<usize> = (0..c.rows).filter(|&j| src[j] == s).collect();
            rows.sort_by(|&a, &b| t[a].total_cmp(&t[b]));
            let pts: Vec<(f64, f64)> = rows.iter().map(|&j| (t[j] * tu.factor, n[j])).collect();
            if let Some(&j) = rows.last() {
                tmax = tmax.max(t[j]);
            }
            nmax = nmax.max(bounds(pts.iter().map(|p| &p.1)).map(|b| b.1).unwrap_or(0.0));
            let label = format!("{}{}", run_prefix(ctx, r), s);
            if let Some(e) = energy.filter(|_| s != "catalogue") {
                let logs: Vec<(f64, f64)> = (rows.iter())
                    .filter(|&&j| e[j] > 0.0 && e[j].is_finite())
                    .map(|&j| (t[j] * tu.factor, e[j].log10()))
                    .collect();
                if let Some(b) = bounds(logs.iter().map(|p| &p.1)) {
                    (elo, ehi) = (elo.min(b.0), ehi.max(b.1));
                    energies.push(Layer::time_line(label.clone(), logs, color(k)));
                }
            }
            counts.push(Layer::time_line(label, pts, color(k)));
            k += 1;
        }
        if let Some(l) = &r.load {
            fmax = fmax.max(bounds(&l.force).map(|b| b.1).unwrap_or(0.0));
        }
    }
    if counts.is_empty() {
        return Err(why_no_ae(ctx, AeFile::Cumulative));
    }
    let fu = si_unit(fmax, "N");
    let with_load = |mut p: Panel| {
        let load_layers: Vec<Layer> = (runs.iter())
            .filter_map(|&i| load_layer(ctx, i, &tu, &fu))
            .collect();
        if !load_layers.is_empty() && fmax > 0.0 {
            p.secondary = Some(load_axis(&fu, fmax, load_layers));
        }
        p
    };
    let xr = 0.0..(tmax * tu.factor).max(1e-300);
    let time = format!("time ({})", tu.label);
    let mut p = Panel::new(&time, "cumulative hits", xr.clone(), from_zero(0.0, nmax));
    p.layers = counts;
    let mut out = vec![Built::new(
        "ae_cumulative_hits",
        "Cumulative number of AE hits of each source (a sensor, or the bar-event catalogue) over time, from \
         ae/cumulative.csv, with the load on the right axis."
            .into(),
        Fig::single("Cumulative AE hits", with_load(p)),
    )];
    if !energies.is_empty() {
        let unit = ae_unit(ctx, &runs, "cumulative_energy").unwrap_or_else(|| "energy unit".into());
        let pad = 0.05 * (ehi - elo).max(1.0);
        let mut p = Panel::new(
            time,
            format!("log10 of the cumulative hit energy ({unit})"),
            xr,
            (elo - pad)..(ehi + pad),
        );
        p.layers = energies;
        out.push(Built::new(
            "ae_cumulative_energy",
            "The log10 of each sensor's cumulative hit energy over time, from ae/cumulative.csv, \
             with the load on the right axis. Read activity here rather than in the hit count: \
             under a continuous emission the count follows the acquisition's timing (at most one \
             hit per HDT + HLT), the energy the sources."
                .into(),
            Fig::single("Cumulative AE hit energy", with_load(p)),
        ));
    }
    Ok(out)
}

/// The b-value of each sensor's hits and of the catalogue over time.
pub fn ae_bvalue(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let tu = time_unit(ctx.runs);
    let mut layers = Vec::new();
    let (mut tmax, mut blo, mut bhi) = (0.0f64, f64::INFINITY, f64::NEG_INFINITY);
    let mut k = 0;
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
        for s in distinct(&src) {
            let mut pts: Vec<(f64, f64, f64)> = (0..c.rows)
                .filter(|&j| src[j] == s && b[j].is_finite() && t[j].is_finite())
                .map(|j| {
                    (
                        t[j] * tu.factor,
                        b[j],
                        sig.map(|x| x[j]).unwrap_or(f64::NAN),
                    )
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            for p in &pts {
                tmax = tmax.max(p.0);
                let s = if p.2.is_finite() { p.2 } else { 0.0 };
                blo = blo.min(p.1 - s);
                bhi = bhi.max(p.1 + s);
            }
            let c = color(k);
            k += 1;
            let label = format!("{}{}", run_prefix(ctx, r), s);
            layers.push(Layer::line("", pts.iter().map(|p| (p.0, p.1)).collect(), c).width(1));
            let many = pts.len() > 300;
            if many {
                layers.push(Layer::points(
                    label,
                    pts.iter().map(|p| (p.0, p.1)).collect(),
                    c,
                    2,
                ));
            } else {
                layers.push(Layer::ErrorBars {
                    label: Some(label),
                    pts,
                    color: c,
                });
            }
        }
    }
    if layers.is_empty() {
        return Err(why_no_ae(ctx, AeFile::Bvalue));
    }
    let mut p = Panel::new(
        format!("end of the window ({})", tu.label),
        "b-value",
        0.0..tmax.max(1e-300) * 1.03,
        padded(blo.min(bhi), bhi, 0.08),
    );
    p.layers = layers;
    Ok(vec![Built::new(
        "ae_bvalue",
        "The b-value of the hits in a sliding window, at the end time of each window, with its uncertainty σ as \
         error bars (ae/bvalue_time.csv). A falling b-value means that larger events take a growing share: \
         damage localising into a macro-crack."
            .into(),
        Fig::single("b-value over time", p),
    )])
}

/// The slope k of the RA–AF dividing line AF = k·RA (AF in Hz, RA in s per signal unit).
fn ra_af_slope(
    ae: &AeData,
    ra: &[f64],
    af: &[f64],
    class: Option<&[String]>,
) -> Option<(f64, &'static str)> {
    fn find(v: &serde_json::Value) -> Option<f64> {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    let kl = k.to_ascii_lowercase();
                    if kl.contains("slope") || kl.contains("af_ra") || kl.contains("ra_af_ratio") {
                        if let Some(f) = x.as_f64() {
                            return Some(f);
                        }
                    }
                }
                m.values().find_map(find)
            }
            _ => None,
        }
    }
    if let Some(k) = ae.summary.as_ref().and_then(find) {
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
pub fn ae_ra_af(ctx: &mut Ctx) -> Result<Vec<Built>, String> {
    let mut sets: Vec<(String, Series, RGBColor)> = Vec::new();
    let (mut ramax, mut afmax) = (0.0f64, 0.0f64);
    let mut slope = None;
    let mut k = 0;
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
            for p in &pts {
                ramax = ramax.max(p.0);
                afmax = afmax.max(p.1);
            }
            let label = if ctx.compare() {
                format!("{} ({} hits)", r.label, pts.len())
            } else {
                format!(
                    "{} ({} hits)",
                    if g.is_empty() { "hits" } else { &g },
                    pts.len()
                )
            };
            let c = if ctx.compare() {
                color(i)
            } else if g.to_ascii_lowercase().contains("shear") {
                color(1)
            } else if g.to_ascii_lowercase().contains("tens") {
                color(0)
            } else {
                color(k + 2)
            };
            k += 1;
            sets.push((label, pts, c));
        }
    }
    if sets.iter().all(|s| s.1.is_empty()) {
        return Err(why_no_ae(ctx, AeFile::Hits));
    }
    let rau = pow10_unit(ramax, "s/unit");
    let afu = si_unit(afmax, "Hz");
    let xr = from_zero(0.0, ramax * rau.factor);
    let yr = from_zero(0.0, afmax * afu.factor);
    let mut p = Panel::new(
        format!("RA = rise time / amplitude ({})", rau.label),
        format!("AF = counts / duration ({})", afu.label),
        xr.clone(),
        yr.clone(),
    );
    for (label, pts, c) in sets {
        let pts = pts
            .into_iter()
            .map(|(a, b)| (a * rau.factor, b * afu.factor))
            .collect();
        p.layers.push(Layer::points(label, pts, c, 3));
    }
    let mut slope_text =
        "No dividing line: neither ae/ae_summary.json nor the classes give its slope.".to_string();
    if let Some((s, from)) = slope {
        // AF[Hz] = s * RA[s/unit]  →  in display units
        let kd = s * afu.factor / rau.factor;
        let x_end = xr.end.min(if kd > 0.0 { yr.end / kd } else { xr.end });
        p.layers.push(
            Layer::line(
                format!("dividing line AF = k·RA, k = {}", fmt_num(s)),
                vec![(0.0, 0.0), (x_end, kd * x_end)],
                BLACK,
            )
            .dashed(),
        );
        slope_text = format!(
            "The dashed line AF = k·RA with k = {} Hz per (s/unit), from {}, divides tensile cracks (above: high AF, low RA) \
             from shear cracks (below).",
            fmt_num(s),
            from
        );
    }
    Ok(vec![Built::new(
        "ae_ra_af",
        format!(
            "Average frequency (AF) against rise angle (RA) of every AE hit (ae/hits.csv). {}",
            slope_text
        ),
        Fig::single("RA–AF crack classification", p),
    )])
}
