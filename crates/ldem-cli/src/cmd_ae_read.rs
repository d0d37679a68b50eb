//! `ldem ae read FILE [--json] [--trai N] [--samples]`: the records of a Vallen `.pridb` (its
//! hits) or `.tradb` (its transient records) as CSV on stdout, or one JSON object; with
//! `--samples` and `--trai N`, the CSV of that record's samples in volts (`time_s,voltage_v`,
//! time 0 at the trigger), which `ldem ae features` and `ldem ae pick` read.

use anyhow::{bail, Result};
use clap::Args;
use ldem_ae::vallen::{pridb, tradb};
use serde_json::{json, Value};
use std::path::PathBuf;

/// The arguments of `ldem ae read`.
#[derive(Debug, Args)]
pub struct ReadArgs {
    /// A Vallen `.pridb` (hits) or `.tradb` (transient records)
    file: PathBuf,
    /// Print one JSON object
    #[arg(long)]
    json: bool,
    /// Only the transient record of this TRAI (`.tradb`)
    #[arg(long)]
    trai: Option<i64>,
    /// With the samples, in volts (`.tradb`): with --json each record's `samples_v`; as CSV,
    /// the samples of the record --trai gives
    #[arg(long)]
    samples: bool,
}

/// Runs `ldem ae read`.
pub fn run(a: ReadArgs) -> Result<()> {
    let ext = a.file.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "pridb" => read_pridb(&a),
        "tradb" => read_tradb(&a),
        _ => bail!(
            "{}: give a Vallen .pridb (hits) or .tradb (transient records)",
            a.file.display()
        ),
    }
}

fn read_pridb(a: &ReadArgs) -> Result<()> {
    if a.trai.is_some() || a.samples {
        bail!("--trai and --samples go with a .tradb; a .pridb holds hits");
    }
    let hits = pridb::read_hits(&a.file)?;
    if a.json {
        let v = json!({"kind": "pridb", "hits": hits});
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    print_csv(&hits)
}

fn read_tradb(a: &ReadArgs) -> Result<()> {
    let mut records = Vec::new();
    tradb::for_each_record(&a.file, a.samples, |r, x| {
        if a.trai.is_none_or(|t| t == r.trai) {
            records.push((r, x));
        }
        Ok(())
    })?;
    if let Some(t) = a.trai.filter(|_| records.is_empty()) {
        bail!("{}: no record of TRAI {t}", a.file.display());
    }
    if a.json {
        let list: Vec<Value> = (records.iter())
            .map(|(r, x)| {
                let mut v = json!(r);
                if a.samples {
                    v["samples_v"] = json!(x);
                }
                v
            })
            .collect();
        let v = json!({"kind": "tradb", "records": list});
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    if a.samples {
        let [(r, x)] = records.as_slice() else {
            bail!("--samples as CSV prints one record's samples: give --trai N (or --json)");
        };
        println!("time_s,voltage_v");
        for (i, v) in x.iter().enumerate() {
            let t = (i as f64 - r.pretrigger as f64) / r.samplerate_hz;
            println!("{t:e},{v:e}");
        }
        return Ok(());
    }
    let rows: Vec<&tradb::TraRecord> = records.iter().map(|(r, _)| r).collect();
    print_csv(&rows)
}

/// Records as CSV on stdout: a header of their fields in order, then a row each.
fn print_csv<T: serde::Serialize>(rows: &[T]) -> Result<()> {
    let mut w = csv::Writer::from_writer(std::io::stdout().lock());
    for r in rows {
        w.serialize(r)?;
    }
    w.flush()?;
    Ok(())
}
