//! Reading the CSV inputs: waveforms (`time_s` then one column per channel), arrival tables for
//! location, a run's `events.csv`, and a numeric column of any CSV.
//!
//! Waveform files have a header; the first column is `time_s` (s), the others are channels, in
//! volts for a measured waveform or m/s² for a simulated sensor. The sample rate is
//! `(rows − 1) / (t_last − t_first)`; every time step must be within ±50 % of the mean step
//! (CSV times are printed with a few digits, so small jitter is normal).

use std::fs::File;
use std::path::{Path, PathBuf};

use crate::catalogue::{BarEvent, EventKind};
use crate::AeError;

/// One channel of a waveform file.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The column's name.
    pub name: String,
    /// The samples (V or m/s²).
    pub samples: Vec<f64>,
}

/// A waveform file.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveformSet {
    /// The file it was read from.
    pub path: PathBuf,
    /// The time column, s.
    pub time_s: Vec<f64>,
    /// The channels, in file order.
    pub channels: Vec<Channel>,
    /// Sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl WaveformSet {
    /// The channel called `name`, or the first channel when `name` is `None`.
    pub fn channel(&self, name: Option<&str>) -> Result<&Channel, AeError> {
        let found = match name {
            Some(n) => self.channels.iter().find(|c| c.name == n),
            None => self.channels.first(),
        };
        found.ok_or_else(|| AeError::ChannelNotFound {
            path: self.path.clone(),
            channel: name.unwrap_or("(first)").to_string(),
            available: self
                .channels
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(","),
        })
    }
}

/// Whether the file does not end with a line break: its last row was being written when the
/// writer stopped (a run killed or cut short), and may hold half a number.
pub fn ends_mid_line(path: &Path) -> bool {
    use std::io::{Read, Seek, SeekFrom};
    let Ok(mut f) = File::open(path) else {
        return false;
    };
    let mut last = [0u8];
    f.seek(SeekFrom::End(-1)).is_ok() && f.read_exact(&mut last).is_ok() && last[0] != b'\n'
}

/// A CSV reader of `path`, without the partial last row of a file that [`ends_mid_line`]: the
/// readers of this module read every complete row, and their callers say that one was left out.
fn open(path: &Path) -> Result<csv::Reader<Box<dyn std::io::Read>>, AeError> {
    let io = |error| AeError::Io {
        path: path.to_path_buf(),
        error,
    };
    let source: Box<dyn std::io::Read> = if ends_mid_line(path) {
        let mut bytes = std::fs::read(path).map_err(io)?;
        let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        if keep > 0 {
            bytes.truncate(keep);
        }
        Box::new(std::io::Cursor::new(bytes))
    } else {
        Box::new(File::open(path).map_err(io)?)
    };
    Ok(csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(source))
}

fn csv_err(path: &Path, e: csv::Error) -> AeError {
    if let csv::ErrorKind::Io(_) = e.kind() {
        let msg = e.to_string();
        return AeError::Io {
            path: path.to_path_buf(),
            error: std::io::Error::other(msg),
        };
    }
    AeError::Csv {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

fn headers(
    path: &Path,
    r: &mut csv::Reader<Box<dyn std::io::Read>>,
) -> Result<Vec<String>, AeError> {
    Ok(r.headers()
        .map_err(|e| csv_err(path, e))?
        .iter()
        .map(|s| s.to_string())
        .collect())
}

fn col(path: &Path, header: &[String], name: &str) -> Result<usize, AeError> {
    header
        .iter()
        .position(|h| h == name)
        .ok_or_else(|| AeError::MissingColumn {
            path: path.to_path_buf(),
            column: name.to_string(),
            found: header.join(","),
        })
}

fn num(path: &Path, line: usize, column: &str, text: &str) -> Result<f64, AeError> {
    let bad = |reason: &str| AeError::BadValue {
        path: path.to_path_buf(),
        line,
        column: column.to_string(),
        value: text.to_string(),
        reason: reason.to_string(),
    };
    let v: f64 = text.parse().map_err(|_| bad("not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(bad("not finite"))
    }
}

/// The number of channels after `time_s` in the header of a waveform CSV: 0 for the
/// `sensors.csv` of a run whose deck has no `[[sensor]]`.
pub fn waveform_channel_count(path: &Path) -> Result<usize, AeError> {
    let mut r = open(path)?;
    Ok(headers(path, &mut r)?.len().saturating_sub(1))
}

/// Reads a waveform CSV (see the module doc). Needs at least two rows and one channel.
pub fn read_waveform_csv(path: &Path) -> Result<WaveformSet, AeError> {
    let mut r = open(path)?;
    let header = headers(path, &mut r)?;
    if header.first().map(|s| s.as_str()) != Some("time_s") {
        return Err(AeError::MissingColumn {
            path: path.to_path_buf(),
            column: "time_s (as the first column)".into(),
            found: header.join(","),
        });
    }
    if header.len() < 2 {
        return Err(AeError::MissingColumn {
            path: path.to_path_buf(),
            column: "a channel after time_s".into(),
            found: header.join(","),
        });
    }
    let mut time = Vec::new();
    let mut chans: Vec<Vec<f64>> = vec![Vec::new(); header.len() - 1];
    let mut rec = csv::StringRecord::new();
    let mut line = 1;
    while r.read_record(&mut rec).map_err(|e| csv_err(path, e))? {
        line += 1;
        time.push(num(path, line, "time_s", &rec[0])?);
        for (k, c) in chans.iter_mut().enumerate() {
            c.push(num(path, line, &header[k + 1], &rec[k + 1])?);
        }
    }
    if time.len() < 2 {
        return Err(AeError::TooFewData {
            what: format!("{} (rows of samples)", path.display()),
            got: time.len(),
            need: 2,
        });
    }
    let span = time[time.len() - 1] - time[0];
    let mean = span / (time.len() - 1) as f64;
    if mean.is_nan() || mean <= 0.0 {
        return Err(AeError::NonUniformSampling {
            path: path.to_path_buf(),
            line: 2,
            step_s: mean,
            mean_step_s: mean,
        });
    }
    for (i, w) in time.windows(2).enumerate() {
        let dt = w[1] - w[0];
        if (dt - mean).abs() > 0.5 * mean {
            return Err(AeError::NonUniformSampling {
                path: path.to_path_buf(),
                line: i + 3,
                step_s: dt,
                mean_step_s: mean,
            });
        }
    }
    Ok(WaveformSet {
        path: path.to_path_buf(),
        sample_rate_hz: 1.0 / mean,
        time_s: time,
        channels: header[1..]
            .iter()
            .cloned()
            .zip(chans)
            .map(|(name, samples)| Channel { name, samples })
            .collect(),
    })
}

/// One row of an arrival table for location.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArrivalRow {
    /// Sensor position, m (`z` is `None` in a 2-D table).
    pub x_m: f64,
    /// Sensor position, m.
    pub y_m: f64,
    /// Sensor position, m, when the table has a `z_m` column.
    pub z_m: Option<f64>,
    /// Arrival time, s.
    pub time_s: f64,
}

/// Reads an arrival table: columns `x_m`, `y_m`, optional `z_m`, `time_s` (any order, others
/// ignored).
pub fn read_arrivals_csv(path: &Path) -> Result<Vec<ArrivalRow>, AeError> {
    let mut r = open(path)?;
    let header = headers(path, &mut r)?;
    let cx = col(path, &header, "x_m")?;
    let cy = col(path, &header, "y_m")?;
    let cz = header.iter().position(|h| h == "z_m");
    let ct = col(path, &header, "time_s")?;
    let mut out = Vec::new();
    let mut rec = csv::StringRecord::new();
    let mut line = 1;
    while r.read_record(&mut rec).map_err(|e| csv_err(path, e))? {
        line += 1;
        out.push(ArrivalRow {
            x_m: num(path, line, "x_m", &rec[cx])?,
            y_m: num(path, line, "y_m", &rec[cy])?,
            z_m: match cz {
                Some(c) => Some(num(path, line, "z_m", &rec[c])?),
                None => None,
            },
            time_s: num(path, line, "time_s", &rec[ct])?,
        });
    }
    Ok(out)
}

/// Reads the numeric column `column` of a CSV with a header.
pub fn read_numeric_column(path: &Path, column: &str) -> Result<Vec<f64>, AeError> {
    let mut r = open(path)?;
    let header = headers(path, &mut r)?;
    let c = col(path, &header, column)?;
    let mut out = Vec::new();
    let mut rec = csv::StringRecord::new();
    let mut line = 1;
    while r.read_record(&mut rec).map_err(|e| csv_err(path, e))? {
        line += 1;
        out.push(num(path, line, column, &rec[c])?);
    }
    Ok(out)
}

/// Reads a run's `events.csv`. Required columns: `time_s`, `bar`, `kind` (`damage` or
/// `rupture`), `x_m`, `y_m`, `z_m`, `energy_j`; `t_norm`, `type` and `critical_strain` are read
/// when present.
pub fn read_events_csv(path: &Path) -> Result<Vec<BarEvent>, AeError> {
    let mut r = open(path)?;
    let header = headers(path, &mut r)?;
    let ct = col(path, &header, "time_s")?;
    let cb = col(path, &header, "bar")?;
    let ck = col(path, &header, "kind")?;
    let cx = col(path, &header, "x_m")?;
    let cy = col(path, &header, "y_m")?;
    let cz = col(path, &header, "z_m")?;
    let ce = col(path, &header, "energy_j")?;
    let opt = |n: &str| header.iter().position(|h| h == n);
    let (cn, cty, cs) = (opt("t_norm"), opt("type"), opt("critical_strain"));
    let mut out = Vec::new();
    let mut rec = csv::StringRecord::new();
    let mut line = 1;
    while r.read_record(&mut rec).map_err(|e| csv_err(path, e))? {
        line += 1;
        let kind = match &rec[ck] {
            "damage" => EventKind::Damage,
            "rupture" => EventKind::Rupture,
            other => {
                return Err(AeError::BadValue {
                    path: path.to_path_buf(),
                    line,
                    column: "kind".into(),
                    value: other.to_string(),
                    reason: "must be `damage` or `rupture`".into(),
                })
            }
        };
        let bar: u64 = rec[cb].parse().map_err(|_| AeError::BadValue {
            path: path.to_path_buf(),
            line,
            column: "bar".into(),
            value: rec[cb].to_string(),
            reason: "not a non-negative integer".into(),
        })?;
        out.push(BarEvent {
            time_s: num(path, line, "time_s", &rec[ct])?,
            t_norm: match cn {
                Some(c) => num(path, line, "t_norm", &rec[c])?,
                None => f64::NAN,
            },
            bar,
            kind,
            bar_type: cty.map(|c| rec[c].to_string()).unwrap_or_default(),
            position: [
                num(path, line, "x_m", &rec[cx])?,
                num(path, line, "y_m", &rec[cy])?,
                num(path, line, "z_m", &rec[cz])?,
            ],
            critical_strain: match cs {
                Some(c) => num(path, line, "critical_strain", &rec[c])?,
                None => f64::NAN,
            },
            energy_j: num(path, line, "energy_j", &rec[ce])?,
        });
    }
    Ok(out)
}
