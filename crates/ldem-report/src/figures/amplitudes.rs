//! The amplitude distribution of the AE hits (`ae/hits.csv`): for each sensor, the number of
//! hits at or above each amplitude, `N(≥ A)`, against `A` in dB, on a log scale, with the
//! sensor's b-value (`ae/ae_summary.json`, Tinti–Mulargia on `amplitude_db / 20`) in its label:
//! Gutenberg–Richter's `log10 N = a − b·A/20` is a line of slope `−b/20` per dB.

use super::*;

/// `ae_amplitude_distribution`: `log10 N(≥ A)` against the amplitude `A` (dB) of every sensor.
pub fn ae_amplitude_distribution(ctx: &mut Ctx) -> Built {
    let runs = ae_runs(ctx);
    let mut layers = Vec::new();
    let (mut amp, mut nmax) = (Extent::EMPTY, 0.0f64);
    for &i in &runs {
        let r = &ctx.runs[i];
        let Some(h) = r.ae.as_ref().and_then(|ae| ae.hits.as_ref()) else {
            continue;
        };
        let (Some(a), Some(sensor)) = (h.col("amplitude_db"), h.text("sensor")) else {
            continue;
        };
        for s in distinct(sensor) {
            let mut dbs: Vec<f64> = (0..h.rows)
                .filter(|&j| sensor[j] == s && a[j].is_finite())
                .map(|j| a[j])
                .collect();
            if dbs.is_empty() {
                continue;
            }
            dbs.sort_by(|x, y| y.total_cmp(x));
            // the k-th largest amplitude has k hits at or above it
            let pts: Vec<(f64, f64)> = (dbs.iter().enumerate())
                .map(|(k, v)| (*v, ((k + 1) as f64).log10()))
                .collect();
            for p in &pts {
                amp.add(p.0);
            }
            nmax = nmax.max(dbs.len() as f64);
            let label = format!("{}{s}{}", run_prefix(ctx, r), b_text(r, &s));
            let c = color(layers.len());
            layers.push(Layer::points(label, pts, c, 3));
        }
    }
    if layers.is_empty() {
        return Err(why_no_ae_figure(
            ctx,
            AeFile::Hits,
            "amplitude-distribution figure",
            "has no hit with an amplitude",
        ));
    }
    let unit = ae_unit(ctx, &runs, "amplitude_db");
    let margin = ((amp.hi - amp.lo) * 0.05).max(1.0);
    let x = Axis::new(
        format!("hit amplitude A ({})", unit.as_deref().unwrap_or("dB")),
        amp.lo - margin..amp.hi + margin,
    );
    let y = Axis::new(
        "log10 of the hits at or above A",
        from_zero(0.0, nmax.log10() * 1.05),
    );
    Ok(vec![Figure::single(
        "ae_amplitude_distribution",
        "AE amplitude distribution",
        "The number of hits N(≥ A) of each sensor at or above each amplitude A (ae/hits.csv), on \
         a log scale, with its b-value (Tinti–Mulargia on A/20, ae_summary.json): the \
         Gutenberg–Richter law log10 N = a − b·A/20 is a line of slope −b/20 per dB. Each test's \
         amplitudes are in the unit its analysis gives (dB_AE re 1 µV for volts, else dB re \
         1 µm/s²).",
        Panel::new(x, y).with(layers),
    )])
}

/// `" (b = 1.23)"`: the Tinti–Mulargia b-value of sensor `s` of run `r`, if its analysis has one.
fn b_text(r: &Run, s: &str) -> String {
    let b = (r.ae.as_ref())
        .and_then(|ae| ae.summary.as_ref())
        .and_then(|sum| sum.sensors.iter().find(|x| x.name == s))
        .and_then(|x| x.bvalue.tinti_mulargia.as_ref())
        .map(|e| e.b)
        .filter(|b| b.is_finite());
    b.map_or(String::new(), |b| format!(" (b = {b:.2})"))
}
