//! Figures of the paper and the HTML report for an `ldem` run folder.
//!
//! [`report`] reads one run folder (the files of `docs/files.md`: `summary.json`,
//! `model.json`, `deck.toml`, `history.csv`, `events.csv`, `sensors.csv`, `snapshots.pvd` with
//! `snapshots/*.vtu`, and `ae/` when the AE analysis ran), draws every figure it can into
//! `RUN_DIR/plots/` as PNG and SVG, and writes one self-contained `RUN_DIR/report.html` with the
//! summary, the derived model and the figures (PNG embedded as data URIs, so it opens offline).
//! [`compare`] overlays several runs in one set of figures and one page.
//!
//! Nothing in a run folder is required: a missing, empty or truncated file (a run cut short may
//! end in half a line) becomes a message in [`ReportOutcome::problems`] and the figures that
//! need it are left out; everything else is still drawn. The figures are listed in the crate's
//! README. Text is drawn with an embedded DejaVu Sans, so no system font is needed.
//!
//! Dense data is thinned to what the pixels can show (see the `fig` module), so a paper-sized
//! run (a million bars, a hundred thousand events, hundreds of thousands of sensor samples)
//! draws in seconds.

#![forbid(unsafe_code)]

mod fig;
mod figures;
mod html;
mod load;
mod plot;
mod study;

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use load::deck_title;
pub use study::study_report;

/// How to draw a report.
#[derive(Debug, Clone)]
pub struct ReportOptions {
    /// Size of every figure in pixels (PNG and SVG).
    pub width: u32,
    pub height: u32,
    /// The boundary whose load is plotted; default: the channel of `summary.json` with the
    /// largest `peak_force_n` (or, without a summary, the boundary with the largest force).
    pub channel: Option<String>,
    /// The gauge the load is plotted against; default: the deck's `output.load_against`, else
    /// the channel's own displacement.
    pub against: Option<String>,
    /// Also write an SVG next to each PNG.
    pub svg: bool,
    /// Number of snapshots in the damage-growth figure.
    pub snapshot_panels: usize,
    /// Threads used to render figures (0: one per core).
    pub threads: usize,
}

impl Default for ReportOptions {
    fn default() -> Self {
        ReportOptions {
            width: 1000,
            height: 700,
            channel: None,
            against: None,
            svg: true,
            snapshot_panels: 4,
            threads: 0,
        }
    }
}

/// One figure that was drawn.
#[derive(Debug, Clone)]
pub struct FigureInfo {
    /// File stem, e.g. `load_displacement`.
    pub name: String,
    pub title: String,
    pub caption: String,
    pub png: PathBuf,
    pub svg: Option<PathBuf>,
}

/// What a report drew and what it could not.
#[derive(Debug, Clone)]
pub struct ReportOutcome {
    /// The report page.
    pub html: PathBuf,
    /// The folder of the figure files.
    pub plots_dir: PathBuf,
    pub figures: Vec<FigureInfo>,
    /// Each missing or damaged input and each figure left out, in words.
    pub problems: Vec<String>,
    pub seconds: f64,
}

/// Why no report could be written at all.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error("run folder {0} does not exist")]
    RunDirMissing(PathBuf),
    #[error("{0} is not a folder (give the run folder, not a file in it)")]
    NotADirectory(PathBuf),
    #[error("no run folder given")]
    NoRuns,
    #[error("no study report: {0}")]
    Study(String),
    /// (The cause is in the message, so it is not also the error's source: it would print twice.)
    #[error("cannot write {path}: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
}

fn check_dir(d: &Path) -> Result<(), ReportError> {
    if !d.exists() {
        return Err(ReportError::RunDirMissing(d.to_path_buf()));
    }
    if !d.is_dir() {
        return Err(ReportError::NotADirectory(d.to_path_buf()));
    }
    Ok(())
}

/// Draws the figures of one run folder into `RUN_DIR/plots/` and writes `RUN_DIR/report.html`.
pub fn report(run_dir: &Path, opts: &ReportOptions) -> Result<ReportOutcome, ReportError> {
    check_dir(run_dir)?;
    let t0 = Instant::now();
    let run = load::load_run(run_dir, opts.channel.as_deref(), opts.against.as_deref());
    let problems = run.problems.clone();
    let kind = if run.laboratory {
        "AE report"
    } else {
        "run report"
    };
    let title = format!("ldem {kind} — {}", run.label);
    build(vec![run], run_dir, &title, problems, opts, t0)
}

/// Overlays several runs (legend: each run's deck title, or its folder name) in one set of
/// figures in `out_dir/plots/` and one page `out_dir/report.html`.
pub fn compare(
    run_dirs: &[PathBuf],
    out_dir: &Path,
    opts: &ReportOptions,
) -> Result<ReportOutcome, ReportError> {
    if run_dirs.is_empty() {
        return Err(ReportError::NoRuns);
    }
    for d in run_dirs {
        check_dir(d)?;
    }
    let t0 = Instant::now();
    let mut runs: Vec<load::Run> = run_dirs
        .iter()
        .map(|d| load::load_run(d, opts.channel.as_deref(), opts.against.as_deref()))
        .collect();
    // labels must tell the runs apart
    for i in 0..runs.len() {
        let dup = (0..runs.len()).any(|j| j != i && runs[j].label == runs[i].label);
        if dup {
            let folder = runs[i]
                .dir
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            runs[i].label = format!(
                "{} ({})",
                runs[i].label,
                if folder.is_empty() {
                    format!("run {}", i + 1)
                } else {
                    folder
                }
            );
        }
    }
    let mut problems = Vec::new();
    for r in &runs {
        problems.extend(r.problems.iter().map(|p| format!("{}: {}", r.label, p)));
    }
    let title = format!(
        "ldem comparison — {}",
        runs.iter()
            .map(|r| r.label.as_str())
            .collect::<Vec<_>>()
            .join(" · ")
    );
    std::fs::create_dir_all(out_dir).map_err(|error| ReportError::Io {
        path: out_dir.to_path_buf(),
        error,
    })?;
    build(runs, out_dir, &title, problems, opts, t0)
}

/// The file stems of every figure a report can draw, in the order of the page. In compare mode
/// a figure drawn once per run ends in `_1`, `_2`, … (`damage_locations_2`).
pub const FIGURES: [&str; 16] = [
    "load_displacement",
    "energy_balance",
    "ae_signals",
    "critical_strain_time",
    "damage_locations",
    "damage_coordinate_time",
    "damage_state_final",
    "damage_state_sequence",
    "events_cumulative",
    "ae_cumulative_hits",
    "ae_cumulative_energy",
    "ae_amplitude_time",
    "ae_located_events",
    "ae_amplitude_distribution",
    "ae_bvalue",
    "ae_ra_af",
];

/// Whether a file stem is one of the [`FIGURES`], to clear stale figures of an earlier report.
fn is_ours(stem: &str) -> bool {
    FIGURES.iter().any(|s| {
        stem == *s
            || stem
                .strip_prefix(s)
                .is_some_and(|r| r.starts_with('_') && r[1..].chars().all(|c| c.is_ascii_digit()))
    })
}

/// Removes from `plots` the figures a report draws ([`FIGURES`], PNG and SVG), and nothing
/// else: stale figures of an earlier report or run.
pub fn remove_figures(plots: &Path) {
    if let Ok(rd) = std::fs::read_dir(plots) {
        for e in rd.flatten() {
            let p = e.path();
            let ext = p.extension().and_then(|s| s.to_str()).unwrap_or("");
            let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("");
            if (ext == "png" || ext == "svg") && is_ours(stem) {
                let _ = std::fs::remove_file(&p);
            }
        }
    }
}

/// The PNG bytes of a rendered figure, or why it failed.
type Rendered = Result<Vec<u8>, String>;

type Builder = fn(&mut figures::Ctx) -> figures::Built;

/// The builders of the figures, in the order of the page: the AE analysis's when a run has one,
/// only those when every folder is a laboratory test's.
fn builders(has_ae: bool, only_ae: bool) -> Vec<Builder> {
    let mut builders: Vec<Builder> = if only_ae {
        Vec::new()
    } else {
        vec![
            figures::load_displacement,
            figures::energy_balance,
            figures::ae_signals,
            figures::critical_strain_time,
            figures::damage_locations,
            figures::damage_coordinate_time,
            figures::damage_state,
            figures::events_cumulative,
        ]
    };
    if has_ae {
        builders.extend([
            figures::ae_cumulative as Builder,
            figures::ae_amplitude_time,
            figures::ae_located_events,
            figures::ae_amplitude_distribution,
            figures::ae_bvalue,
            figures::ae_ra_af,
        ]);
    }
    builders
}

fn build(
    runs: Vec<load::Run>,
    out_dir: &Path,
    title: &str,
    mut problems: Vec<String>,
    opts: &ReportOptions,
    t0: Instant,
) -> Result<ReportOutcome, ReportError> {
    let plots = out_dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|error| ReportError::Io {
        path: plots.clone(),
        error,
    })?;
    remove_figures(&plots);
    let has_ae = runs.iter().any(|r| r.ae.is_some());
    let mut ctx = figures::Ctx {
        runs: &runs,
        opts,
        meshes: Default::default(),
        problems: Vec::new(),
    };
    let mut built = Vec::new();
    let only_ae = runs.iter().all(|r| r.laboratory);
    for b in builders(has_ae, only_ae) {
        match b(&mut ctx) {
            Ok(v) => built.extend(v),
            Err(msg) => problems.push(msg),
        }
    }
    problems.append(&mut ctx.problems);
    drop(ctx);
    say_which_record(&runs, &mut built);

    let (figures_out, mut render_problems) = render_all(built, &plots, opts);
    problems.append(&mut render_problems);
    let html_path = out_dir.join("report.html");
    let page = html::page(title, &runs, &figures_out, &problems, opts.svg);
    ldem_vtk::replace::replace(&html_path, page.as_bytes()).map_err(|error| ReportError::Io {
        path: html_path.clone(),
        error,
    })?;
    Ok(ReportOutcome {
        html: html_path,
        plots_dir: plots,
        figures: figures_out.into_iter().map(|f| f.0).collect(),
        problems,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// Adds to the caption of every figure of the AE analysis (but `ae_signals`, the direct
/// `sensors.csv`) which record it shows, where a run's was synthesised at laboratory time
/// (`ae/ae_summary.json` `synthesis`).
fn say_which_record(runs: &[load::Run], built: &mut [fig::Figure]) {
    let synthesised: Vec<String> = (runs.iter())
        .filter_map(|r| {
            let s = r.ae.as_ref()?.summary.as_ref()?.synthesis.as_ref()?;
            Some(format!("{} at time scale {}", r.label, s.time_scale))
        })
        .collect();
    if synthesised.is_empty() {
        return;
    }
    let note = format!(
        " The record analysed is the one synthesised at laboratory time ({}: ae_summary.json \
         synthesis), not sensors.csv.",
        synthesised.join("; ")
    );
    for f in built
        .iter_mut()
        .filter(|f| f.stem.starts_with("ae_") && f.stem != "ae_signals")
    {
        f.caption.push_str(&note);
    }
}

/// Renders the figures into `plots`, in parallel: each one's info and PNG bytes, and a problem
/// for each that could not be drawn.
fn render_all(
    built: Vec<fig::Figure>,
    plots: &Path,
    opts: &ReportOptions,
) -> (Vec<(FigureInfo, Vec<u8>)>, Vec<String>) {
    let mut problems = Vec::new();
    let dims = (opts.width.max(200), opts.height.max(150));
    let threads = if opts.threads == 0 {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    } else {
        opts.threads
    }
    .clamp(1, built.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<Rendered>>> =
        built.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                if k >= built.len() {
                    break;
                }
                let r = built[k].render(plots, dims, opts.svg);
                *results[k].lock().unwrap() = Some(r);
            });
        }
    });
    let mut figures_out = Vec::new();
    for (b, r) in built.into_iter().zip(results) {
        match r.into_inner().unwrap() {
            Some(Ok(png)) => figures_out.push((
                FigureInfo {
                    name: b.stem.clone(),
                    title: b.title,
                    caption: b.caption,
                    png: plots.join(format!("{}.png", b.stem)),
                    svg: opts.svg.then(|| plots.join(format!("{}.svg", b.stem))),
                },
                png,
            )),
            Some(Err(e)) => problems.push(format!("figure {} could not be drawn: {}", b.stem, e)),
            None => problems.push(format!("figure {} was not drawn", b.stem)),
        }
    }
    (figures_out, problems)
}
