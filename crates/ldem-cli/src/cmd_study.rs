//! `ldem study STUDY.toml [--jobs N] [--out DIR]` (docs/user-guide.md, "Run a study"): the
//! library's study runner (`ldem::study`) with a line per run on standard error, Ctrl-C, and
//! the study's figures and `DIR/report.html` (ldem-report's study module).

use anyhow::{bail, Context, Result};
use ldem::{run_dir, Study};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// Arguments of `ldem study`.
#[derive(clap::Args)]
pub struct StudyArgs {
    /// The study file (TOML).
    pub study: PathBuf,
    /// Runs at a time; the cores are shared among them.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// The study folder (default runs/<study file name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not draw the study's figures and report.html
    #[arg(long)]
    pub no_report: bool,
    /// Check every run's deck and list the runs, without running them or writing anything
    #[arg(long)]
    pub check: bool,
}

/// Runs `ldem study`; returns the exit status (130 when interrupted).
pub fn execute(args: StudyArgs) -> Result<i32> {
    let plan = Study::load(&args.study)?;
    if args.jobs == 0 {
        bail!("--jobs 0: give the number of runs at a time, 1 or more");
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| crate::cmd_run::default_out(&args.study));
    if args.check {
        for (k, seed) in &plan.jobs {
            println!("{}", run_dir(&out, &plan.cases[*k], *seed).display());
        }
        eprintln!(
            "{}: {} runs, every deck checked; nothing run",
            args.study.display(),
            plan.jobs.len()
        );
        return Ok(0);
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let title = plan.title();
    eprintln!(
        "{title}: {} cases x {} seeds = {} runs, {} at a time -> {}",
        plan.cases.len(),
        plan.study.seeds.len(),
        plan.jobs.len(),
        args.jobs,
        out.display()
    );
    let at_once = [args.jobs, crate::cores::allowed_cores()];
    let rows = ldem::run_study(&plan, &out, at_once, &interrupt, &|l| eprintln!("{l}"))?;
    eprintln!(
        "wrote {}/study.csv ({rows} runs) and {}/summary.csv",
        out.display(),
        out.display()
    );
    if interrupt.load(Ordering::Relaxed) {
        return Ok(130);
    }
    if !args.no_report {
        let opts = ldem_report::ReportOptions::default();
        match ldem_report::study_report(&out, &title, &opts) {
            Ok(o) => crate::cmd_report::print_outcome(&o),
            Err(e) => {
                eprintln!("error: the study's report could not be drawn: {e}");
                return Ok(crate::cmd_run::EXIT_REPORT);
            }
        }
    }
    Ok(0)
}
