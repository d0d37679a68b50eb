//! `ldem report RUN_DIR` and `ldem report --compare RUN_DIR… [--out DIR]`: (re)draws the figures
//! of a finished or interrupted run into `RUN_DIR/plots/` and writes `RUN_DIR/report.html`, or
//! overlays several runs in `DIR/plots/` and `DIR/report.html` (default `runs/compare`); a
//! study folder (`study.csv`, no `summary.json`) gets its study report. A laboratory test's
//! `.pridb` among the runs compared is analysed first into `DIR/lab-STEM/`, and the AE figures
//! then put each test on its own normalised time.
//!
//! What was drawn and every problem met (a missing or truncated file) are printed; the command
//! fails when a run folder does not exist or when nothing at all could be drawn.

use anyhow::{bail, Result};
use clap::Args;
use ldem_report::{ReportOptions, ReportOutcome};
use std::path::{Path, PathBuf};

/// Default output folder of `ldem report --compare`.
pub const DEFAULT_COMPARE_DIR: &str = "runs/compare";

#[derive(Args, Debug, Clone)]
pub struct ReportArgs {
    /// The run folder (several with --compare)
    #[arg(required = true, value_name = "RUN_DIR")]
    pub run_dirs: Vec<PathBuf>,

    /// Overlay several runs in one set of figures and one report
    #[arg(long)]
    pub compare: bool,

    /// Output folder of --compare [default: runs/compare]
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Boundary whose load is plotted [default: the one with the largest peak force]
    #[arg(long, value_name = "NAME")]
    pub channel: Option<String>,

    /// Gauge the load is plotted against (a [[gauge]] of the deck, e.g. cmod) [default: the
    /// deck's output.load_against, else the channel's displacement]
    #[arg(long, value_name = "GAUGE")]
    pub against: Option<String>,

    /// Width of every figure, pixels
    #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u32).range(200..=8000))]
    pub width: u32,

    /// Height of every figure, pixels
    #[arg(long, default_value_t = 700, value_parser = clap::value_parser!(u32).range(150..=8000))]
    pub height: u32,

    /// Write PNG only (no SVG next to each figure)
    #[arg(long)]
    pub no_svg: bool,
}

impl ReportArgs {
    fn options(&self) -> ReportOptions {
        ReportOptions {
            width: self.width,
            height: self.height,
            channel: self.channel.clone(),
            against: self.against.clone(),
            svg: !self.no_svg,
            ..ReportOptions::default()
        }
    }
}

fn check_run_dir(d: &Path) -> Result<()> {
    if !d.exists() {
        bail!("run folder {} does not exist", d.display());
    }
    if !d.is_dir() {
        bail!(
            "{} is not a folder: give the run folder (the one with summary.json and history.csv)",
            d.display()
        );
    }
    Ok(())
}

pub fn print_outcome(out: &ReportOutcome) {
    println!(
        "drew {} figure{} in {:.1} s: {} (figures in {})",
        out.figures.len(),
        if out.figures.len() == 1 { "" } else { "s" },
        out.seconds,
        out.html.display(),
        out.plots_dir.display()
    );
    let w = out.figures.iter().map(|f| f.name.len()).max().unwrap_or(0);
    for f in &out.figures {
        println!("  {:<w$}  {}", f.name, f.title, w = w);
    }
    if !out.problems.is_empty() {
        println!("problems met ({}):", out.problems.len());
        for p in &out.problems {
            println!("  - {}", p);
        }
    }
}

/// Whether `p` names a laboratory test's Vallen hits, which `--compare` analyses first.
fn is_pridb(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "pridb")
}

/// The laboratory test of `pridb` analysed into `out_dir/lab-STEM` with the analysis's defaults
/// (its features from the `.tradb` of the same name beside it, when there is one, as a run's
/// are from its records): the folder to compare.
fn analyse_laboratory(pridb: &Path, out_dir: &Path) -> Result<PathBuf> {
    let stem = pridb
        .file_stem()
        .map_or("test".into(), |s| s.to_string_lossy());
    let dir = out_dir.join(format!("lab-{stem}"));
    std::fs::create_dir_all(&dir)?;
    let tradb = pridb.with_extension("tradb");
    let test = ldem_ae::analyze::LabTest {
        pridb: pridb.to_path_buf(),
        tradb: tradb.is_file().then_some(tradb),
        ..Default::default()
    };
    let opts = ldem_ae::analyze::AnalyzeOptions::default();
    let s = ldem_ae::analyze::analyze_lab(&test, &dir, &opts)?;
    let hits: usize = s.sensors.iter().map(|x| x.hits).sum();
    let from = match &test.tradb {
        Some(t) => format!("features from {}", t.display()),
        None => "the features it stored".to_string(),
    };
    println!(
        "laboratory test {}: {hits} hits on {} channels ({from}) analysed into {}",
        pridb.display(),
        s.sensors.len(),
        dir.display()
    );
    Ok(dir)
}

/// Runs `ldem report`.
pub fn run(mut args: ReportArgs) -> Result<()> {
    if !args.compare {
        if let Some(p) = args.run_dirs.iter().find(|d| is_pridb(d)) {
            bail!(
                "{}: a laboratory test's hits go beside a run: `ldem report --compare RUN_DIR \
                 {}`, or analyse them alone with `ldem ae analyze --pridb {} --out DIR`",
                p.display(),
                p.display(),
                p.display()
            );
        }
    }
    for d in args.run_dirs.iter().filter(|d| !is_pridb(d)) {
        check_run_dir(d)?;
    }
    let opts = args.options();
    let out = if args.compare {
        let out_dir = args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from(DEFAULT_COMPARE_DIR));
        // a comparison drawn into a run folder would replace that run's own report
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => a == b,
        };
        if let Some(d) = args.run_dirs.iter().find(|d| same(d, &out_dir)) {
            anyhow::bail!(
                "--out {}: that is one of the runs compared, whose report.html and plots/ the \
                 comparison would replace; give another folder (default {DEFAULT_COMPARE_DIR})",
                d.display()
            );
        }
        for d in args.run_dirs.iter_mut().filter(|d| is_pridb(d)) {
            if !d.is_file() {
                bail!("{}: no such .pridb", d.display());
            }
            *d = analyse_laboratory(d, &out_dir)?;
        }
        ldem_report::compare(&args.run_dirs, &out_dir, &opts)?
    } else {
        if args.run_dirs.len() > 1 {
            bail!(
                "{} run folders given: `ldem report` draws one run; use `ldem report --compare RUN_DIR… [--out DIR]` to overlay several",
                args.run_dirs.len()
            );
        }
        if args.out.is_some() {
            bail!("--out goes with --compare; `ldem report RUN_DIR` writes into RUN_DIR/plots and RUN_DIR/report.html");
        }
        let dir = &args.run_dirs[0];
        let study = dir.join("study.csv").is_file() && !dir.join("summary.json").exists();
        let lab = ldem::format::AeSummary::laboratory_of(dir).is_some();
        if !study && !lab && !ldem::format::files::is_run_folder(dir) {
            bail!(
                "{}: not a run folder (it has no summary.json or model.json), nor a study's \
                 (no study.csv), nor a laboratory test's analysis (no ae/ae_summary.json of \
                 `ldem ae analyze --pridb`); nothing was written — give the folder of a run",
                dir.display()
            );
        }
        // the report owns the run folder while it writes report.html and plots/
        let _lock = (!study)
            .then(|| ldem::FolderLock::take(dir, "ldem report"))
            .transpose()?;
        if study {
            let title = dir
                .canonicalize()
                .ok()
                .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                .unwrap_or_else(|| dir.display().to_string());
            ldem_report::study_report(dir, &title, &opts)?
        } else {
            let drawn = ldem_report::report(dir, &opts)?;
            if !drawn.figures.is_empty() && !lab {
                crate::cmd_run::mark_made(dir, "report");
            }
            drawn
        }
    };
    print_outcome(&out);
    if out.figures.is_empty() {
        bail!(
            "nothing could be drawn from {}: {}",
            args.run_dirs
                .iter()
                .map(|d| d.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            out.problems.join("; ")
        );
    }
    Ok(())
}

/// Draws the report of one run folder with the default options and prints what was drawn;
/// for use right after `ldem run`. Fails only when the folder does not exist or the report
/// cannot be written; an empty report is returned as it is.
pub fn report(run_dir: &Path) -> Result<ReportOutcome> {
    check_run_dir(run_dir)?;
    let out = ldem_report::report(run_dir, &ReportOptions::default())?;
    print_outcome(&out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: ReportArgs,
    }

    #[test]
    fn parses_the_contract_forms() {
        let c = Cli::parse_from(["ldem", "runs/a"]);
        assert_eq!(c.args.run_dirs, vec![PathBuf::from("runs/a")]);
        assert!(!c.args.compare && c.args.out.is_none());
        let c = Cli::parse_from(["ldem", "--compare", "runs/a", "runs/b", "--out", "runs/cmp"]);
        assert!(c.args.compare);
        assert_eq!(c.args.run_dirs.len(), 2);
        assert_eq!(c.args.out, Some(PathBuf::from("runs/cmp")));
        assert!(Cli::try_parse_from(["ldem"]).is_err());
    }

    #[test]
    fn a_missing_folder_fails_with_its_name() {
        let c = Cli::parse_from(["ldem", "/nonexistent/run/folder"]);
        let e = run(c.args).unwrap_err();
        assert!(e.to_string().contains("/nonexistent/run/folder"), "{}", e);
    }

    #[test]
    fn an_empty_folder_is_refused_and_a_run_folder_without_history_draws_nothing() {
        let d = ldem_scratch::Scratch::new("cli-report");
        let c = Cli::parse_from(["ldem".to_string(), d.display().to_string()]);
        let e = run(c.args).unwrap_err();
        assert!(e.to_string().contains("not a run folder"), "{e}");
        std::fs::write(d.join("model.json"), "{}").unwrap();
        let c = Cli::parse_from(["ldem".to_string(), d.display().to_string()]);
        let e = run(c.args).unwrap_err();
        assert!(
            e.to_string().contains("nothing could be drawn")
                && e.to_string().contains("history.csv missing"),
            "{}",
            e
        );
        let c = Cli::parse_from([
            "ldem".to_string(),
            d.display().to_string(),
            d.display().to_string(),
        ]);
        assert!(run(c.args).unwrap_err().to_string().contains("--compare"));
    }
}
