//! `ldem ae read FILE [--json] [--table T] [--trai N] [--samples]`: the records of a Vallen
//! `.pridb` (hits, status, parametric and marker records), `.tradb` (transient records) or
//! `.trfdb` (stored features) as CSV on stdout (a `.pridb`'s table `--table`), or one JSON
//! object; with `--samples` and `--trai N`, the CSV of that record's samples in volts
//! (`time_s,voltage_v`, time 0 at the trigger), which `ldem ae features` and `ldem ae pick` read.
//! And `ldem ae features FILE.tradb`: the features of each record.

use anyhow::{bail, Result};
use clap::{Args, ValueEnum};
use ldem_ae::vallen::{pridb, tradb, trfdb};
use serde::de::{Deserializer, IgnoredAny, MapAccess, Visitor};
use serde_json::{json, Value};
use std::path::PathBuf;

/// The arguments of `ldem ae read`.
#[derive(Debug, Args)]
pub struct ReadArgs {
    /// A Vallen `.pridb` (hits, status, parametric, markers), `.tradb` (transient records) or
    /// `.trfdb` (stored features)
    file: PathBuf,
    /// Print one JSON object
    #[arg(long)]
    json: bool,
    /// The records of a `.pridb` printed as CSV
    #[arg(long, value_enum, default_value_t = Table::Hits)]
    table: Table,
    /// Only the transient record of this TRAI (`.tradb`)
    #[arg(long)]
    trai: Option<i64>,
    /// With the samples, in volts (`.tradb`): with --json each record's `samples_v`; as CSV,
    /// the samples of the record --trai gives
    #[arg(long)]
    samples: bool,
}

/// The tables of a `.pridb`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Table {
    /// Hits (SetType 2)
    Hits,
    /// Status records (SetType 3)
    Status,
    /// Parametric records (SetType 1)
    Parametric,
    /// Markers: labels, dates, section starts (SetType 4-6)
    Markers,
}

/// Runs `ldem ae read`.
pub fn run(a: ReadArgs) -> Result<()> {
    let ext = a.file.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "pridb" => read_pridb(&a),
        "tradb" => read_tradb(&a),
        "trfdb" => read_trfdb(&a),
        _ => bail!(
            "{}: give a Vallen .pridb (hits), .tradb (transient records) or .trfdb (features)",
            a.file.display()
        ),
    }
}

fn read_pridb(a: &ReadArgs) -> Result<()> {
    if a.trai.is_some() || a.samples {
        bail!("--trai and --samples go with a .tradb; a .pridb holds hits and other records");
    }
    let file = pridb::read(&a.file)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&file.to_json())?);
        return Ok(());
    }
    match a.table {
        Table::Hits => print_csv(&file.hits),
        Table::Status => print_csv(&file.status),
        Table::Parametric => print_csv(&file.parametric),
        Table::Markers => print_csv(&file.markers),
    }
}

fn read_trfdb(a: &ReadArgs) -> Result<()> {
    if a.samples {
        bail!("--samples goes with a .tradb; a .trfdb holds features");
    }
    let mut records = trfdb::read(&a.file)?;
    records.retain(|r| a.trai.is_none_or(|t| t == r.trai));
    if let Some(t) = a.trai.filter(|_| records.is_empty()) {
        bail!("{}: no features of TRAI {t}", a.file.display());
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&trfdb::to_json(&records))?
        );
        return Ok(());
    }
    print_csv(&records)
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

/// The columns of `ldem ae features FILE.tradb`: the record's, then its features'.
const FEATURE_COLUMNS: [&str; 15] = [
    "trai",
    "channel",
    "time_s",
    "threshold",
    "amplitude",
    "amplitude_db",
    "first_crossing_index",
    "rise_time_s",
    "duration_s",
    "counts",
    "energy_eu",
    "signal_strength_nvs",
    "rms",
    "ra_s_per_v",
    "af_hz",
];

/// `ldem ae features FILE.tradb [--trai N] [--threshold V] [--json]`: each record (that of
/// `trai` only) taken as one hit, with its own threshold unless `threshold` is given; a CSV
/// table, or one JSON list, in TRAI order. The records are read one at a time.
pub fn record_features(
    path: &std::path::Path,
    trai: Option<i64>,
    threshold: Option<f64>,
    json: bool,
) -> Result<()> {
    let mut rows: Vec<Value> = Vec::new();
    tradb::for_each_record(path, true, |r, x| {
        if trai.is_some_and(|t| t != r.trai) {
            return Ok(());
        }
        let thr = threshold.unwrap_or(r.threshold_v);
        let f = ldem_ae::features::hit_features(&x, r.samplerate_hz, thr)?;
        let mut v = f.to_json();
        v["trai"] = json!(r.trai);
        v["channel"] = json!(r.channel);
        v["time_s"] = json!(r.time_s);
        v["threshold"] = json!(thr);
        rows.push(v);
        Ok(())
    })
    .map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Some(t) = trai.filter(|_| rows.is_empty()) {
        bail!("{}: no record of TRAI {t}", path.display());
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    let mut w = csv::Writer::from_writer(std::io::stdout().lock());
    w.write_record(FEATURE_COLUMNS)?;
    for v in &rows {
        w.write_record(FEATURE_COLUMNS.iter().map(|k| cell(&v[*k])))?;
    }
    w.flush()?;
    Ok(())
}

/// Records as CSV on stdout: a header of their fields in the order they are declared (then
/// any other field a later record has), a row each; an empty cell where a record has none.
fn print_csv<T: serde::Serialize>(rows: &[T]) -> Result<()> {
    if rows.is_empty() {
        eprintln!("(no records of this kind)");
        return Ok(());
    }
    let mut header: Vec<String> = Vec::new();
    let mut values = Vec::with_capacity(rows.len());
    for r in rows {
        let text = serde_json::to_string(r)?;
        let keys = Keys::of(&text)?;
        for k in keys {
            if !header.contains(&k) {
                header.push(k);
            }
        }
        values.push(serde_json::from_str::<Value>(&text)?);
    }
    let mut w = csv::Writer::from_writer(std::io::stdout().lock());
    w.write_record(&header)?;
    for v in &values {
        w.write_record(header.iter().map(|k| cell(&v[k.as_str()])))?;
    }
    w.flush()?;
    Ok(())
}

/// A JSON value as a CSV cell: a string as it is, null as empty, a number as JSON writes it.
fn cell(v: &Value) -> String {
    match v {
        Value::Null => String::new(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// The keys of a JSON object in the order it has them.
struct Keys(Vec<String>);

impl Keys {
    fn of(text: &str) -> Result<Vec<String>> {
        let mut de = serde_json::Deserializer::from_str(text);
        Ok(de.deserialize_map(KeysVisitor)?.0)
    }
}

struct KeysVisitor;

impl<'de> Visitor<'de> for KeysVisitor {
    type Value = Keys;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON object")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Keys, A::Error> {
        let mut keys = Vec::new();
        while let Some((k, IgnoredAny)) = map.next_entry::<String, IgnoredAny>()? {
            keys.push(k);
        }
        Ok(Keys(keys))
    }
}
