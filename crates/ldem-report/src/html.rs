//! The self-contained HTML page of a report: the runs' summaries and derived models as tables,
//! and every figure as an embedded PNG (a base64 data URI), so the page opens offline and can be
//! mailed as one file.

use crate::load::Run;
use crate::plot::fmt_si;
use crate::FigureInfo;
use base64::Engine;
use serde_json::Value;

pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A JSON number as the report shows it: integers whole, others with six significant digits.
pub fn fmt_value(v: f64) -> String {
    if !v.is_finite() {
        return format!("{}", v);
    }
    if v.fract() == 0.0 && v.abs() < 1e15 {
        return format!("{}", v as i64);
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        let d = (5 - a.log10().floor() as i32).clamp(0, 9) as usize;
        let s = format!("{:.*}", d, v);
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let s = format!("{:.5e}", v);
        // 1.23400e-5 -> 1.234e-5
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{}", m.trim_end_matches('0').trim_end_matches('.'), e),
            None => s,
        }
    }
}

/// Flattens a JSON object into (dotted key, shown value) rows: numbers, booleans, strings and
/// arrays of numbers.
pub fn flatten(v: &Value, prefix: &str, out: &mut Vec<(String, String)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{}.{}", prefix, k)
                };
                flatten(x, &key, out);
            }
        }
        Value::Number(n) => out.push((
            prefix.to_string(),
            n.as_f64().map(fmt_value).unwrap_or_else(|| n.to_string()),
        )),
        Value::Bool(b) => out.push((prefix.to_string(), b.to_string())),
        Value::String(s) => out.push((prefix.to_string(), s.clone())),
        Value::Array(a) => {
            if a.iter().all(|x| x.is_number()) {
                let parts: Vec<String> = a
                    .iter()
                    .map(|x| x.as_f64().map(fmt_value).unwrap_or_default())
                    .collect();
                out.push((prefix.to_string(), format!("[{}]", parts.join(", "))));
            } else {
                for (i, x) in a.iter().enumerate() {
                    flatten(x, &format!("{}[{}]", prefix, i), out);
                }
            }
        }
        Value::Null => out.push((prefix.to_string(), "—".into())),
    }
}

fn table(runs: &[Run], pick: impl Fn(&Run) -> Option<&Value>, what: &str) -> String {
    let rows: Vec<Vec<(String, String)>> = runs
        .iter()
        .map(|r| {
            let mut v = Vec::new();
            if let Some(j) = pick(r) {
                flatten(j, "", &mut v);
            }
            v
        })
        .collect();
    if rows.iter().all(|r| r.is_empty()) {
        return format!("<p class=\"missing\">No {} could be read.</p>\n", what);
    }
    let mut keys: Vec<String> = Vec::new();
    for r in &rows {
        for (k, _) in r {
            if !keys.contains(k) {
                keys.push(k.clone());
            }
        }
    }
    let mut s = String::from("<table>\n<thead><tr><th>key</th>");
    for r in runs {
        s.push_str(&format!(
            "<th>{}</th>",
            if runs.len() > 1 {
                escape(&r.label)
            } else {
                "value".into()
            }
        ));
    }
    s.push_str("</tr></thead>\n<tbody>\n");
    for k in &keys {
        s.push_str(&format!("<tr><td class=\"key\">{}</td>", escape(k)));
        for r in &rows {
            let v = r
                .iter()
                .find(|(kk, _)| kk == k)
                .map(|(_, v)| v.as_str())
                .unwrap_or("—");
            s.push_str(&format!("<td class=\"num\">{}</td>", escape(v)));
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</tbody></table>\n");
    s
}

const STYLE: &str = "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1060px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:.9em;margin:.5em 0}td,th{border:1px solid #ddd;padding:.25em .6em}
th{background:#f2f2f2;text-align:left}td.num{text-align:right;font-family:'DejaVu Sans Mono',monospace}
td.key{font-family:'DejaVu Sans Mono',monospace}figure{margin:1.5em 0}figure img{max-width:100%;border:1px solid #eee}
figcaption{font-size:.92em;line-height:1.4;margin-top:.3em}.problems li{color:#8a3b00}.missing{color:#8a3b00}
nav ol{columns:2;font-size:.92em}.meta{color:#666;font-size:.9em}";

/// The whole page.
pub fn page(
    title: &str,
    runs: &[Run],
    figures: &[(FigureInfo, Vec<u8>)],
    problems: &[String],
    svg_rel: bool,
) -> String {
    let mut s = String::with_capacity(
        figures
            .iter()
            .map(|f| f.1.len() * 4 / 3 + 2000)
            .sum::<usize>()
            + 20_000,
    );
    s.push_str(&head(title));
    s.push_str("<p class=\"meta\">");
    for r in runs {
        let completed = r
            .summary
            .as_ref()
            .and_then(|v| v.get("completed"))
            .and_then(|v| v.as_bool());
        s.push_str(&format!(
            "Run <b>{}</b> in <code>{}</code>{}.<br>\n",
            escape(&r.label),
            escape(&r.dir.display().to_string()),
            match completed {
                Some(true) => ", completed",
                Some(false) => ", <b>interrupted</b> (not completed)",
                None => "",
            }
        ));
    }
    s.push_str(&format!(
        "{} figures. Drawn by ldem report.</p>\n",
        figures.len()
    ));
    s.push_str(&headline(runs));
    s.push_str(&problems_section(problems));
    s.push_str(&figures_section(figures, svg_rel));
    s.push_str("<h2>Summary and derived model</h2>\n<details>\n<summary>Every value of summary.json</summary>\n");
    s.push_str(&table(
        runs,
        |r| r.summary.as_ref(),
        "summary (summary.json)",
    ));
    s.push_str("</details>\n<details>\n<summary>Every value of model.json</summary>\n");
    s.push_str(&table(
        runs,
        |r| r.model.as_ref(),
        "derived model (model.json)",
    ));
    s.push_str("</details>\n</body>\n</html>\n");
    s
}

/// What a reader wants first, one row per run: how it ended, the peak load of the loaded
/// channel and its displacement, the failure time, bars broken, the energy balance error and
/// the run's warnings (from `summary.json` and the load curve the figures draw).
fn headline(runs: &[Run]) -> String {
    let mut s = String::from(
        "<h2>Headline</h2>\n<table>\n<tr><th>run</th><th>ended</th><th>peak load</th>\
         <th>at a displacement of</th><th>failure time</th><th>bars broken</th>\
         <th>energy balance error</th><th>warnings</th></tr>\n",
    );
    for r in runs {
        s.push_str(&headline_row(r));
    }
    s.push_str("</table>\n");
    s
}

/// One run's row of the headline table.
fn headline_row(r: &Run) -> String {
    let v = |k: &str| r.summary.as_ref().and_then(|j| j.get(k));
    let ended = match (v("completed").and_then(|c| c.as_bool()), v("stopped_by")) {
        (Some(true), Some(by)) => format!("completed ({})", escape(by.as_str().unwrap_or(""))),
        (Some(false), Some(by)) => format!(
            "<b>not completed</b> ({})",
            escape(by.as_str().unwrap_or(""))
        ),
        _ => "unknown (no summary.json)".into(),
    };
    // the peak as summary.json has it (checked at every step), of the channel the
    // figures draw
    let peak = r.load.as_ref().and_then(|l| {
        let ch = v("channels")?.get(&l.channel)?;
        Some((
            l,
            ch.get("peak_force_n")?.as_f64()?,
            ch.get("displacement_at_peak_m")?.as_f64()?,
        ))
    });
    let (load, disp) = match peak {
        Some((l, f, d)) => (
            format!("{} ('{}')", fmt_si(f, "N"), escape(&l.channel)),
            fmt_si(d, "m"),
        ),
        None => ("–".into(), "–".into()),
    };
    let num = |x: Option<&Value>, f: &dyn Fn(f64) -> String| {
        x.and_then(|x| x.as_f64()).map_or("–".to_string(), f)
    };
    let failure = num(v("failure_time_s"), &|t| fmt_si(t, "s"));
    let broken = num(v("bars_broken"), &|n| format!("{n}"));
    let balance = num(
        r.summary
            .as_ref()
            .and_then(|j| j.pointer("/energy/balance_error")),
        &|e| format!("{:.2} %", 100.0 * e),
    );
    let warnings = v("warnings")
        .and_then(|w| w.as_array())
        .map_or(0, |w| w.len());
    format!(
        "<tr><td>{}</td><td>{ended}</td><td>{load}</td><td>{disp}</td><td>{failure}</td>\
         <td class=\"num\">{broken}</td><td class=\"num\">{balance}</td><td>{}</td></tr>\n",
        escape(&r.label),
        if warnings == 0 {
            "none".to_string()
        } else {
            format!("<b>{warnings}</b> (in the summary below)")
        }
    )
}

/// The "Figures" section: a list of links, then each figure with its number and caption.
pub fn figures_section(figures: &[(FigureInfo, Vec<u8>)], svg_rel: bool) -> String {
    let b64 = base64::engine::general_purpose::STANDARD;
    let mut s = String::new();
    s.push_str("<h2>Figures</h2>\n<nav><ol>\n");
    for (f, _) in figures {
        s.push_str(&format!(
            "<li><a href=\"#{}\">{}</a></li>\n",
            escape(&f.name),
            escape(&f.title)
        ));
    }
    s.push_str("</ol></nav>\n");
    for (k, (f, png)) in figures.iter().enumerate() {
        s.push_str(&format!(
            "<figure id=\"{}\">\n<img alt=\"{}\" src=\"data:image/png;base64,",
            escape(&f.name),
            escape(&f.title)
        ));
        s.push_str(&b64.encode(png));
        s.push_str("\">\n<figcaption><b>Figure ");
        s.push_str(&format!(
            "{}.</b> <b>{}.</b> {}",
            k + 1,
            escape(&f.title),
            escape(&f.caption)
        ));
        if svg_rel && f.svg.is_some() {
            s.push_str(&format!(
                " <a href=\"plots/{}.svg\">SVG</a> · <a href=\"plots/{}.png\">PNG</a>",
                f.name, f.name
            ));
        }
        s.push_str("</figcaption>\n</figure>\n");
    }
    s
}

/// The page's head, its style and its title as a heading.
pub fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>{t}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{t}</h1>\n",
        t = escape(title)
    )
}

/// The "Problems met" list (nothing when there are none).
pub fn problems_section(problems: &[String]) -> String {
    if problems.is_empty() {
        return String::new();
    }
    let mut s = String::from("<h2>Problems met</h2>\n<ul class=\"problems\">\n");
    for p in problems {
        s.push_str(&format!("<li>{}</li>\n", escape(p)));
    }
    s.push_str("</ul>\n");
    s
}
