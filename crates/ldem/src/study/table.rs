//! The tables of a study (docs/files.md, "Studies"): `study.csv`, one row per run with the
//! varied values, the seed and the run's metrics read back from its `summary.json` and
//! `ae/ae_summary.json`, and `summary.csv`, per case and metric over the runs that reached their
//! end: n, mean, sample standard deviation, CV and the 95 % confidence interval of the mean,
//! `mean ± t(0.975, n−1)·s/√n`.

use crate::study::StudyError;
use ldem_format::stats::stats;
use ldem_format::{AeSummary, ChannelPeak, Records, Summary};
use std::path::{Path, PathBuf};

/// What a run folder says of its run: whether it reached its end, why it stopped, and its
/// metrics by name.
struct RunMetrics {
    completed: bool,
    stopped_by: String,
    values: Vec<(String, f64)>,
}

/// The metrics of the run folder `dir` whose summary is `s` (NaN where absent), each channel's
/// of `channels`.
fn metrics(dir: &Path, s: Summary, channels: &[String]) -> RunMetrics {
    let b = AeSummary::read(&dir.join("ae"))
        .ok()
        .and_then(|a| a.catalogue?.bvalue.tinti_mulargia)
        .map(|t| t.b);
    let mut m = vec![
        ("simulated_time_s".to_string(), s.simulated_time_s),
        (
            "failure_time_s".into(),
            s.failure_time_s.unwrap_or(f64::NAN),
        ),
        ("damage_j".into(), s.energy.damage_j),
        ("bars_broken".into(), s.bars_broken as f64),
        ("balance_error".into(), s.energy.balance_error),
        ("b_catalogue".into(), b.unwrap_or(f64::NAN)),
    ];
    for c in channels {
        let ch = s.channels.get(c);
        let of = |f: fn(&ChannelPeak) -> f64| ch.map_or(f64::NAN, f);
        m.push((format!("{c}_peak_force_n"), of(|p| p.peak_force_n)));
        m.push((
            format!("{c}_displacement_at_peak_m"),
            of(|p| p.displacement_at_peak_m),
        ));
        m.push((format!("{c}_peak_time_s"), of(|p| p.peak_time_s)));
    }
    RunMetrics {
        completed: s.completed,
        stopped_by: s.stopped_by,
        values: m,
    }
}

/// A varied value as a field of `study.csv`: a string without its TOML quotes (the CSV writer
/// quotes it if it holds a comma), an array with its elements apart by spaces
/// (`[16, 32, 4]` → `[16 32 4]`, docs/files.md).
fn csv_field(value: &str) -> String {
    if value.starts_with('[') {
        value.replace(", ", " ").replace(',', " ")
    } else {
        value.trim_matches('"').to_string()
    }
}

/// `summary.csv`: per case and metric of `names`, the statistics of the completed runs' values
/// `per_case` (one row per run, one value per metric).
fn summary_records(
    cases: &[(String, Vec<String>)],
    names: &[String],
    per_case: &[Vec<Vec<f64>>],
) -> Records {
    let mut summary = Records::new();
    summary.text([
        "case",
        "metric",
        "n",
        "mean",
        "std",
        "cv",
        "ci95_low",
        "ci95_high",
    ]);
    for (k, runs) in per_case.iter().enumerate() {
        for (j, name) in names.iter().enumerate() {
            let v: Vec<f64> = runs.iter().map(|r| r[j]).collect();
            let (n, mean, sd, cv, lo, hi) = stats(&v);
            if n > 0 {
                let numbers = [mean, sd, cv, lo, hi].map(|x| x.to_string());
                let head = [cases[k].0.clone(), name.clone(), n.to_string()];
                summary.text(head.iter().chain(&numbers));
            }
        }
    }
    summary
}

/// The channels of every run (a study over presets has different ones), in order of first
/// appearance.
fn channels_of(summaries: &[Option<Summary>]) -> Vec<String> {
    let mut channels: Vec<String> = Vec::new();
    for c in summaries.iter().flatten().flat_map(|s| s.channels.keys()) {
        if !channels.contains(c) {
            channels.push(c.clone());
        }
    }
    channels
}

/// Writes `out/study.csv` and `out/summary.csv` for the runs `jobs` (case index, seed) of the
/// `cases` (name, varied values in the order of `keys`), whose folders `dir_of` gives; returns
/// the rows of `study.csv`.
pub fn write(
    out: &Path,
    keys: &[String],
    cases: &[(String, Vec<String>)],
    jobs: &[(usize, u64)],
    dir_of: impl Fn(usize, u64) -> PathBuf,
) -> Result<usize, StudyError> {
    // a run without one of the channels has NaN there
    // each run's summary, read once (none for a folder without one this build reads)
    let summaries: Vec<Option<Summary>> = (jobs.iter())
        .map(|&(k, s)| Summary::read(&dir_of(k, s)).ok())
        .collect();
    let channels = channels_of(&summaries);
    let mut names: Vec<String> = Vec::new();
    let mut per_case: Vec<Vec<Vec<f64>>> = vec![Vec::new(); cases.len()];
    let mut rows: Vec<Vec<String>> = Vec::new();
    for (&(k, seed), summary) in jobs.iter().zip(summaries) {
        let Some(summary) = summary else {
            continue;
        };
        let run = metrics(&dir_of(k, seed), summary, &channels);
        if names.is_empty() {
            names = run.values.iter().map(|x| x.0.clone()).collect();
        }
        let mut row = vec![cases[k].0.clone()];
        row.extend(cases[k].1.iter().map(|v| csv_field(v)));
        row.extend([seed.to_string(), run.stopped_by, run.completed.to_string()]);
        row.extend(run.values.iter().map(|x| x.1.to_string()));
        rows.push(row);
        if run.completed {
            per_case[k].push(run.values.iter().map(|x| x.1).collect());
        }
    }
    let mut study = Records::new();
    let header = ["seed", "stopped_by", "completed"].map(String::from);
    study.text(
        std::iter::once(&"case".to_string())
            .chain(keys)
            .chain(&header)
            .chain(&names),
    );
    rows.iter().for_each(|r| study.text(r));
    let summary = summary_records(cases, &names, &per_case);
    for (file, mut records) in [("study.csv", study), ("summary.csv", summary)] {
        let p = out.join(file);
        ldem_vtk::replace::replace(&p, &records.take()).map_err(|error| StudyError::Io {
            context: format!("writing {}", p.display()),
            error,
        })?;
    }
    Ok(rows.len())
}

#[cfg(test)]
mod tests {
    use super::csv_field;

    /// A varied string keeps its comma, which the CSV writer quotes (RFC 4180), and an array
    /// keeps its elements apart by spaces, the form docs/files.md gives.
    #[test]
    fn a_varied_string_with_a_comma_is_quoted_and_an_array_keeps_its_spaces() {
        assert_eq!(csv_field("\"a, b\""), "a, b");
        assert_eq!(csv_field("[16, 32, 4]"), "[16 32 4]");
        assert_eq!(csv_field("0.003"), "0.003");
        let line = ldem_format::record(["case", &csv_field("\"a, b\"")]);
        assert_eq!(line, "case,\"a, b\"\n");
    }
}
