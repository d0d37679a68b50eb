//! `ldem ae analyze --pridb FILE [--tradb FILE] [--sensors FILE] [--end-time T] --out DIR`:
//! a laboratory test's Vallen files analysed as a simulated test's sensors are
//! ([`ldem_ae::analyze::analyze_lab`]): `DIR/ae/` with the same tables, then its figures in
//! `DIR/plots/` and `DIR/report.html` (`ldem report DIR` redraws them).

use anyhow::{bail, Result};
use ldem_ae::analyze::{analyze_lab, AnalyzeOptions, LabTest};

use crate::cmd_ae::{print_analysis, print_json, AnalyzeArgs};

/// Runs the analysis of a laboratory test (`a.pridb` given, with `a.out`).
pub fn analyze(a: &AnalyzeArgs, opts: &AnalyzeOptions) -> Result<()> {
    let (Some(pridb), Some(out)) = (a.pridb.clone(), a.out.clone()) else {
        bail!("give --pridb FILE and --out DIR to analyse a laboratory test");
    };
    if out.exists() && !out.is_dir() {
        bail!("--out {}: a file, not a folder", out.display());
    }
    if let Some(t) = a.end_time.filter(|t| !(t.is_finite() && *t > 0.0)) {
        bail!("--end-time {t}: give the test's end, a positive time in seconds");
    }
    std::fs::create_dir_all(&out)
        .map_err(|e| anyhow::anyhow!("cannot create --out {}: {e}", out.display()))?;
    let _lock = ldem::FolderLock::take(&out, "ldem ae analyze")?;
    let test = LabTest {
        pridb,
        tradb: a.tradb.clone(),
        sensors: a.sensors.clone(),
        end_time_s: a.end_time,
    };
    let s = analyze_lab(&test, &out, opts)?;
    let report = ldem_report::report(&out, &ldem_report::ReportOptions::default())?;
    if a.json {
        return print_json(&serde_json::to_value(&s)?);
    }
    print_analysis(&test.pridb, &s);
    println!(
        "{} figures in {}, page {}",
        report.figures.len(),
        report.plots_dir.display(),
        report.html.display()
    );
    Ok(())
}
