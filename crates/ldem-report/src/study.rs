//! The figures and page of a study folder (`ldem study`, docs/user-guide.md "Run a study"): each
//! metric of `study.csv` against the varied value, every run as a point and each case's mean
//! with its 95 % confidence interval (the Student-t interval of `summary.csv`); the
//! load–displacement curves of each case overlaid with their mean curve; and `report.html`
//! with the summary table, the figures and a link to every run's own report.

use crate::fig::*;
use crate::load::{load_run, LoadCurve};
use crate::plot::*;
use crate::{render_all, ReportError, ReportOptions, ReportOutcome};
use ldem_format::stats::stats;
use ldem_format::{read_csv, Table};
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The x label of a study whose cases are numbered (more than one varied key, or text values).
const CASE_LABEL: &str = "case";

/// Points on the common displacement range at which a case's mean curve is drawn.
const MEAN_POINTS: usize = 200;

/// The metrics of `study.csv` that are drawn, in this order, when they have a finite value:
/// the run's own, and those of the study's loaded channel `channel`.
fn drawn(name: &str, channel: &str) -> bool {
    name.strip_prefix(channel).is_some_and(|m| {
        matches!(
            m,
            "_peak_force_n" | "_displacement_at_peak_m" | "_peak_time_s"
        )
    }) || matches!(
        name,
        "failure_time_s" | "damage_j" | "bars_broken" | "b_catalogue"
    )
}

/// The study's loaded channel: the one asked for, else, of the channels of `study.csv` that
/// move (a displacement at the peak at least a tenth of the largest of any channel: not a
/// support, whose reaction is as large and whose nodes move only by the specimen's Poisson
/// contraction), the one with the largest mean peak force over the runs (the same for every
/// case, so that they compare).
fn loaded_channel(t: &Table, asked: Option<&str>) -> Option<String> {
    if let Some(c) = asked {
        return Some(c.to_string());
    }
    let mean = |v: &[f64]| {
        let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        f.iter().sum::<f64>() / f.len().max(1) as f64
    };
    let travel = |c: &str| {
        t.col(&format!("{c}_displacement_at_peak_m"))
            .map_or(0.0, |d| {
                d.iter()
                    .filter(|x| x.is_finite())
                    .fold(0.0, |m: f64, x| m.max(x.abs()))
            })
    };
    // (channel, mean peak force, largest displacement at the peak)
    let channels: Vec<(&str, f64, f64)> = t
        .names
        .iter()
        .filter_map(|n| {
            let c = n.strip_suffix("_peak_force_n")?;
            Some((c, mean(t.col(n)?), travel(c)))
        })
        .filter(|(_, m, _)| m.is_finite())
        .collect();
    let largest = channels.iter().map(|c| c.2).fold(0.0, f64::max);
    channels
        .into_iter()
        .filter(|&(_, _, d)| largest > 0.0 && d >= 0.1 * largest)
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(c, _, _)| c.to_string())
}

/// One case of a study: its name, the x it is drawn at, and its runs.
struct Case {
    name: String,
    x: f64,
    /// `(seed, run folder, completed)`
    runs: Vec<(u64, PathBuf, bool)>,
    /// the row of each run in `study.csv`
    rows: Vec<usize>,
}

/// The cases of `study.csv` in their order of appearance, and whether they are drawn at the
/// value of the first varied key (when its values are numbers, one to a case: a single key, or
/// one that others change with) or else at their number, 1, 2, …
fn cases(dir: &Path, t: &Table, keys: &[String]) -> (Vec<Case>, bool) {
    let names = t.text("case").unwrap_or(&[]);
    let completed = t.text("completed").unwrap_or(&[]);
    let seeds = t.col("seed").unwrap_or(&[]);
    let key_values: Option<Vec<f64>> = keys
        .first()
        .and_then(|k| t.text(k))
        .and_then(|v| v.iter().map(|x| x.parse::<f64>().ok()).collect())
        .filter(|v: &Vec<f64>| one_value_a_case(names, v));
    let mut out: Vec<Case> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        let k = match out.iter().position(|c| &c.name == name) {
            Some(k) => k,
            None => {
                let x = match &key_values {
                    Some(v) => v[i],
                    None => (out.len() + 1) as f64,
                };
                out.push(Case {
                    name: name.clone(),
                    x,
                    runs: Vec::new(),
                    rows: Vec::new(),
                });
                out.len() - 1
            }
        };
        let seed = seeds.get(i).copied().unwrap_or(f64::NAN) as u64;
        let run = dir.join(name).join(format!("seed-{seed}"));
        out[k]
            .runs
            .push((seed, run, completed.get(i).is_some_and(|c| c == "true")));
        out[k].rows.push(i);
    }
    (out, key_values.is_some())
}

/// Whether every case has one value and no two cases share one.
fn one_value_a_case(names: &[String], values: &[f64]) -> bool {
    let mut seen: Vec<(&String, f64)> = Vec::new();
    names.iter().zip(values).all(
        |(n, &v)| match seen.iter().find(|(m, w)| *m == n || *w == v) {
            Some(&(m, w)) => m == n && w == v,
            None => {
                seen.push((n, v));
                true
            }
        },
    )
}

/// Mean, and half the 95 % interval of the mean (NaN for fewer than two values).
fn mean_and_half_interval(v: &[f64]) -> (f64, f64) {
    let (_, mean, _, _, lo, hi) = stats(v);
    (mean, 0.5 * (hi - lo))
}

/// The metrics figure: one panel per metric, every completed run a grey point, each case's
/// mean with its 95 % interval; a metric that is zero in every run (the displacement of a fixed
/// channel) is left out.
fn metrics_figure(t: &Table, cases: &[Case], x_label: &str, channel: &str) -> Option<Figure> {
    let mut panels = Vec::new();
    for name in t.names.iter().filter(|n| drawn(n, channel)) {
        let col = t.col(name)?;
        // each case's x and the finite values of its completed runs
        let per_case: Vec<(f64, Vec<f64>)> = cases
            .iter()
            .map(|c| {
                let v = c
                    .rows
                    .iter()
                    .zip(&c.runs)
                    .filter(|(&r, run)| run.2 && col[r].is_finite())
                    .map(|(&r, _)| col[r])
                    .collect();
                (c.x, v)
            })
            .collect();
        // nothing to draw: no run, or a fixed channel's displacement (zero in every run)
        if per_case.iter().flat_map(|c| &c.1).all(|&y| y == 0.0) {
            continue;
        }
        let legend = panels.is_empty();
        panels.push(metric_panel(name, &per_case, x_label, legend));
    }
    if panels.is_empty() {
        return None;
    }
    let numbering = if x_label == CASE_LABEL {
        let list: Vec<String> = cases
            .iter()
            .map(|c| format!("{} = {}", c.x, c.name))
            .collect();
        format!(" (cases: {})", list.join(", "))
    } else {
        String::new()
    };
    let caption = format!(
        "Each metric of study.csv against the {x_label}{numbering}, those of the channel \
         '{channel}' among them: every completed run (grey) and the mean of each case with the \
         95 % confidence interval of the mean (Student's t, n − 1 degrees of freedom; none for a \
         case of one run), as in summary.csv."
    );
    let cols = grid_cols(panels.len());
    Some(Figure::new("study_metrics", "Metrics of the study", caption, panels).cols(cols))
}

/// Panels per row of a study's figure of `n` panels.
fn grid_cols(n: usize) -> usize {
    if n > 4 { 3 } else { 2 }.min(n)
}

/// One metric's panel: the runs of each case `(x, values)` as grey points, the case means with
/// their 95 % intervals; the legend when `legend`.
fn metric_panel(name: &str, per_case: &[(f64, Vec<f64>)], x_label: &str, legend: bool) -> Panel {
    let ys = per_case.iter().flat_map(|c| &c.1);
    let (lo, hi) = bounds(ys).expect("a value to draw");
    let u = match unit_of(name) {
        "" => Unit {
            factor: 1.0,
            label: String::new(),
        },
        base => si_unit(lo.abs().max(hi.abs()), base),
    };
    let bars: Vec<(f64, f64, f64)> = per_case
        .iter()
        .filter(|c| !c.1.is_empty())
        .map(|(x, v)| {
            let (m, h) = mean_and_half_interval(v);
            (*x, m * u.factor, h * u.factor)
        })
        .collect();
    let pts: Vec<(f64, f64)> = per_case
        .iter()
        .flat_map(|(x, v)| v.iter().map(|y| (*x, y * u.factor)))
        .collect();
    let xs = bounds(per_case.iter().map(|c| &c.0)).expect("a case");
    let pad = if xs.1 > xs.0 {
        0.1 * (xs.1 - xs.0)
    } else {
        0.5
    };
    let y_label = if u.label.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({})", u.label)
    };
    let label = |l: &str| if legend { l.to_string() } else { String::new() };
    let p = Panel::new(
        Axis::new(x_label, xs.0 - pad..xs.1 + pad),
        Axis::new(y_label, padded(lo * u.factor, hi * u.factor, &bars)),
    );
    p.with(vec![
        Layer::points(label("runs"), pts, RGBColor(150, 150, 150), 3),
        Layer::line(
            label("case mean"),
            bars.iter().map(|b| (b.0, b.1)).collect(),
            color(0),
        ),
        Layer::ErrorBars {
            label: legend.then(|| "95 % interval of the mean".into()),
            pts: bars,
            color: color(0),
        },
    ])
}

/// The SI base unit of a metric, from its name's suffix.
fn unit_of(name: &str) -> &'static str {
    if name.ends_with("_n") {
        "N"
    } else if name.ends_with("_m") {
        "m"
    } else if name.ends_with("_s") {
        "s"
    } else if name.ends_with("_j") {
        "J"
    } else {
        ""
    }
}

/// A y range that holds the points and the error bars, with a margin.
fn padded(lo: f64, hi: f64, bars: &[(f64, f64, f64)]) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (lo, hi);
    for b in bars.iter().filter(|b| b.2.is_finite()) {
        lo = lo.min(b.1 - b.2);
        hi = hi.max(b.1 + b.2);
    }
    let m = ((hi - lo) * 0.1).max(hi.abs() * 0.05).max(1e-12);
    lo - m..hi + m
}

/// The force where the displacement `disp` first reaches each `d` of `grid` (sorted): where
/// its running maximum passes `d`, interpolated on the row step that passes it (a curve that goes
/// back, a snap-back, is read on its way out); NaN beyond its reach.
pub fn force_at_first_reach(disp: &[f64], force: &[f64], grid: &[f64]) -> Vec<f64> {
    let mut out = vec![f64::NAN; grid.len()];
    let Some(&first) = disp.first() else {
        return out;
    };
    let (mut reach, mut g) = (first, 0);
    while g < grid.len() && grid[g] <= reach {
        out[g] = force[0];
        g += 1;
    }
    for i in 1..disp.len() {
        if disp[i] <= reach {
            continue;
        }
        let (d0, d1) = (disp[i - 1], disp[i]);
        while g < grid.len() && grid[g] <= d1 {
            let w = (grid[g] - d0) / (d1 - d0);
            out[g] = force[i - 1] + w * (force[i] - force[i - 1]);
            g += 1;
        }
        reach = d1;
    }
    out
}

/// The load–displacement figure: one panel per case, its runs' curves and their mean curve.
fn curves_figure(cases: &[Case], opts: &ReportOptions) -> Option<(Figure, Vec<String>)> {
    let mut panels = Vec::new();
    let mut problems = Vec::new();
    let mut against = None;
    for c in cases {
        let curves: Vec<(u64, LoadCurve)> = (c.runs.iter())
            .filter(|r| r.2)
            .filter_map(|(seed, dir, _)| {
                let run = load_run(dir, opts.channel.as_deref(), opts.against.as_deref());
                if run.load.is_none() {
                    problems.push(format!("{}: no load curve", dir.display()));
                }
                run.load.map(|l| (*seed, l))
            })
            .collect();
        if curves.is_empty() {
            continue;
        }
        against = against.or_else(|| Some(curves[0].1.against.clone()));
        panels.push(case_panel(&c.name, &curves));
    }
    if panels.is_empty() {
        return None;
    }
    let what = match against.flatten() {
        Some(g) => format!("the reading of gauge '{g}'"),
        None => "its displacement".into(),
    };
    let caption = format!(
        "The load of each completed run against {what}, one panel per case (the loaded \
         channel of each run's own report), and the case's mean curve (black): the mean of the \
         runs' loads where each run's displacement first reaches the same value, over the range \
         that every run reaches."
    );
    let cols = grid_cols(panels.len());
    let title = "Load against displacement, per case";
    let fig = Figure::new("study_load_displacement", title, caption, panels).cols(cols);
    Some((fig, problems))
}

/// The panel of the case `name`: the load curves of its runs (by seed) and their mean.
fn case_panel(name: &str, curves: &[(u64, LoadCurve)]) -> Panel {
    let fmax = (curves.iter())
        .flat_map(|c| c.1.force.iter())
        .fold(0.0f64, |m, f| m.max(f.abs()));
    let dmax = (curves.iter())
        .flat_map(|c| c.1.disp.iter())
        .fold(0.0f64, |m, d| m.max(d.abs()));
    let (fu, du) = (si_unit(fmax, "N"), si_unit(dmax, "m"));
    let mut layers: Vec<Layer> = (curves.iter().enumerate())
        .map(|(k, (seed, l))| {
            let pts = (l.disp.iter().zip(&l.force)).map(|(d, f)| (d * du.factor, f * fu.factor));
            Layer::line(format!("seed {seed}"), pts.collect(), color(k + 1)).width(1)
        })
        .collect();
    layers.extend(mean_curve(curves, &du, &fu));
    let moved = match &curves[0].1.against {
        Some(g) => format!("gauge '{g}'"),
        None => format!("displacement of '{}'", curves[0].1.channel),
    };
    Panel::new(
        Axis::of(&moved, &du, from_zero(0.0, dmax * du.factor)),
        Axis::of("load", &fu, from_zero(0.0, fmax * fu.factor)),
    )
    .titled(name)
    .with(layers)
}

/// The mean of the `curves` over the displacements that every one reaches, in the units `du`
/// and `fu`; none for a single curve.
fn mean_curve(curves: &[(u64, LoadCurve)], du: &Unit, fu: &Unit) -> Option<Layer> {
    let common = (curves.iter())
        .map(|c| c.1.disp.iter().cloned().fold(f64::NEG_INFINITY, f64::max))
        .fold(f64::INFINITY, f64::min);
    if !(common > 0.0 && curves.len() > 1) {
        return None;
    }
    let grid: Vec<f64> = (0..=MEAN_POINTS)
        .map(|i| common * i as f64 / MEAN_POINTS as f64)
        .collect();
    let each: Vec<Vec<f64>> = (curves.iter())
        .map(|c| force_at_first_reach(&c.1.disp, &c.1.force, &grid))
        .collect();
    let mean: Vec<(f64, f64)> = (grid.iter().enumerate())
        .map(|(i, d)| {
            let m = each.iter().map(|e| e[i]).sum::<f64>() / each.len() as f64;
            (d * du.factor, m * fu.factor)
        })
        .filter(|p| p.1.is_finite())
        .collect();
    Some(Layer::line("mean", mean, RGBColor(0, 0, 0)).width(3))
}

/// The varied keys of `study.csv`: the columns between `case` and `seed`.
fn varied_keys(dir: &Path) -> Result<Vec<String>, ReportError> {
    let loaded = read_csv(dir, "study.csv", &[], &[]);
    let Some(t) = loaded.table else {
        return Err(ReportError::Study(loaded.problems.join("; ")));
    };
    let header = t.names;
    match header.iter().position(|h| h == "seed") {
        Some(k) if header[0] == "case" => Ok(header[1..k].to_vec()),
        _ => Err(ReportError::Study(
            "study.csv does not start with the columns case, …, seed".into(),
        )),
    }
}

/// Draws the figures of the study folder `dir` (its `study.csv`, and the run folders it names)
/// into `dir/plots/` and writes `dir/report.html`, under `title`.
pub fn study_report(
    dir: &Path,
    title: &str,
    opts: &ReportOptions,
) -> Result<ReportOutcome, ReportError> {
    let t0 = Instant::now();
    let keys = &varied_keys(dir)?;
    let text: Vec<&str> = ["case", "stopped_by", "completed"]
        .into_iter()
        .chain(keys.iter().map(String::as_str))
        .collect();
    let loaded = read_csv(dir, "study.csv", &text, &["case", "seed", "completed"]);
    let mut problems = loaded.problems;
    let Some(t) = loaded.table else {
        return Err(ReportError::Study(problems.join("; ")));
    };
    let (cases, at_values) = cases(dir, &t, keys);
    let x_label = if at_values {
        keys[0].clone()
    } else {
        CASE_LABEL.to_string()
    };
    let channel = loaded_channel(&t, opts.channel.as_deref());
    let mut built = Vec::new();
    built.extend(metrics_figure(
        &t,
        &cases,
        &x_label,
        channel.as_deref().unwrap_or(""),
    ));
    let opts = &ReportOptions {
        channel,
        ..opts.clone()
    };
    if let Some((b, mut p)) = curves_figure(&cases, opts) {
        built.push(b);
        problems.append(&mut p);
    }
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|error| ReportError::Io {
        path: plots.clone(),
        error,
    })?;
    let (figures, mut p) = render_all(built, &plots, opts);
    problems.append(&mut p);
    let page = page(dir, title, &cases, &figures, &problems, opts.svg);
    let html = dir.join("report.html");
    ldem_vtk::replace::replace(&html, page.as_bytes()).map_err(|error| ReportError::Io {
        path: html.clone(),
        error,
    })?;
    Ok(ReportOutcome {
        html,
        plots_dir: plots,
        figures: figures.into_iter().map(|f| f.0).collect(),
        problems,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The study's page: its runs, `summary.csv` as a table, the figures.
fn page(
    dir: &Path,
    title: &str,
    cases: &[Case],
    figures: &[(crate::FigureInfo, Vec<u8>)],
    problems: &[String],
    svg: bool,
) -> String {
    use crate::html::{escape, figures_section, head, problems_section};
    let mut s = head(&format!("ldem study report — {title}"));
    let runs: usize = cases.iter().map(|c| c.runs.len()).sum();
    let done: usize = cases
        .iter()
        .map(|c| c.runs.iter().filter(|r| r.2).count())
        .sum();
    s.push_str(&format!(
        "<p class=\"meta\">Study folder <code>{}</code>: {} cases, {runs} runs, {done} completed \
         (the statistics use the completed runs only). Drawn by ldem study.</p>\n",
        escape(&dir.display().to_string()),
        cases.len()
    ));
    s.push_str(&problems_section(problems));
    s.push_str("<h2>Summary (summary.csv)</h2>\n");
    s.push_str(&summary_table(dir));
    s.push_str(&figures_section(figures, svg));
    s.push_str("<h2>Runs</h2>\n<ul>\n");
    for c in cases {
        for (seed, d, completed) in &c.runs {
            let rel = format!("{}/seed-{seed}/report.html", c.name);
            let link = if d.join("report.html").exists() {
                format!(" — <a href=\"{}\">report</a>", escape(&rel))
            } else {
                String::new()
            };
            s.push_str(&format!(
                "<li>{} seed {seed}{}{link}</li>\n",
                escape(&c.name),
                if *completed {
                    ""
                } else {
                    " (<b>not completed</b>)"
                }
            ));
        }
    }
    s.push_str("</ul>\n</body>\n</html>\n");
    s
}

/// `summary.csv` as an HTML table (or a line saying it could not be read).
fn summary_table(dir: &Path) -> String {
    use crate::html::{escape, fmt_value};
    let keys = ["case", "metric"];
    let Some(t) = read_csv(dir, "summary.csv", &keys, &keys).table else {
        return "<p class=\"missing\">summary.csv could not be read.</p>\n".into();
    };
    let mut s = String::from("<table>\n<tr>");
    t.names
        .iter()
        .for_each(|n| s.push_str(&format!("<th>{}</th>", escape(n))));
    s.push_str("</tr>\n");
    for r in 0..t.rows {
        s.push_str("<tr>");
        for (j, col) in t.cols.iter().enumerate() {
            match t.text[j].as_ref() {
                Some(text) => s.push_str(&format!("<td class=\"key\">{}</td>", escape(&text[r]))),
                None => s.push_str(&format!(
                    "<td class=\"num\">{}</td>",
                    escape(&fmt_value(col[r]))
                )),
            }
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A curve that goes out to 2, back to 1 and out to 3 (a snap-back) is read on its way
    /// out: at 1.5 on the first branch, at 2.5 on the last row step (from (1, 5) to (3, 25));
    /// beyond 3, nothing.
    #[test]
    fn a_curve_is_read_where_it_first_reaches_each_displacement() {
        let disp = [0.0, 1.0, 2.0, 1.0, 3.0];
        let force = [0.0, 10.0, 20.0, 5.0, 25.0];
        let f = force_at_first_reach(&disp, &force, &[0.0, 0.5, 1.5, 2.0, 2.5, 3.5]);
        assert_eq!(f[0], 0.0);
        assert!((f[1] - 5.0).abs() < 1e-12);
        assert!((f[2] - 15.0).abs() < 1e-12);
        assert!((f[3] - 20.0).abs() < 1e-12);
        // on the last row step, from (1, 5) to (3, 25)
        assert!((f[4] - 20.0).abs() < 1e-12, "{}", f[4]);
        assert!(f[5].is_nan());
    }

    /// The first key's values place the cases only when each case has one and no two share
    /// one: a key varied alone or with companions does; the first of two multiplied keys (its
    /// value repeated across the cases of the second) does not.
    #[test]
    fn cases_are_drawn_at_the_first_key_only_when_it_tells_them_apart() {
        let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        let by_l = names(&["L=6", "L=6", "L=3", "L=3"]);
        assert!(one_value_a_case(&by_l, &[6.0, 6.0, 3.0, 3.0]));
        let product = names(&["a=0+b=1", "a=0+b=2", "a=30+b=1"]);
        assert!(!one_value_a_case(&product, &[0.0, 0.0, 30.0]));
        assert!(!one_value_a_case(&names(&["x", "x"]), &[1.0, 2.0]));
    }

    /// A tension prism's fixed grip reacts as much as the moving one and its nodes move a
    /// little by the Poisson contraction (2.8 µm against 47 µm in the tension study): the
    /// loaded channel is the moving grip, though its mean peak force is a newton lower; where
    /// every channel moves alike (the biaxial prism), the largest force.
    #[test]
    fn the_loaded_channel_is_one_that_moves() {
        let table = |cols: Vec<(&str, Vec<f64>)>| Table {
            names: cols.iter().map(|c| c.0.to_string()).collect(),
            text: vec![None; cols.len()],
            rows: cols[0].1.len(),
            cols: cols.into_iter().map(|c| c.1).collect(),
        };
        let tension = table(vec![
            ("top_peak_force_n", vec![10621.0, 9199.5]),
            ("top_displacement_at_peak_m", vec![4.7e-5, 3.7e-5]),
            ("bottom_peak_force_n", vec![10622.1, 9200.5]),
            ("bottom_displacement_at_peak_m", vec![2.8e-6, 2.8e-6]),
        ]);
        assert_eq!(loaded_channel(&tension, None).as_deref(), Some("top"));
        assert_eq!(
            loaded_channel(&tension, Some("bottom")).as_deref(),
            Some("bottom")
        );
        let biaxial = table(vec![
            ("side_xp_peak_force_n", vec![3184.0]),
            ("side_xp_displacement_at_peak_m", vec![9.4e-6]),
            ("side_ym_peak_force_n", vec![25610.0]),
            ("side_ym_displacement_at_peak_m", vec![3.5e-5]),
        ]);
        assert_eq!(loaded_channel(&biaxial, None).as_deref(), Some("side_ym"));
    }
}
