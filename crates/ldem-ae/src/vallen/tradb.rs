//! The transient records of a Vallen `.tradb` (`tr_data`), read one at a time in `TRAI` order
//! (a multi-gigabyte file in bounded memory): each record's time, channel, rate, pretrigger and
//! threshold, and its samples in volts, the 16-bit value × `TR_mV` / 1000 in double precision,
//! whether stored raw (`DataFormat` 0: little-endian i16) or FLAC-compressed (2).

use super::units::to_ldem;
use super::{bad, globalinfo, open, time_base};
use crate::AeError;
use serde::Serialize;
use std::path::Path;

/// One transient record of a `.tradb`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraRecord {
    /// Its number, which the `.pridb`'s hit names.
    pub trai: i64,
    /// s
    pub time_s: f64,
    /// The channel.
    pub channel: i64,
    /// Hz
    pub samplerate_hz: f64,
    /// Samples in the record.
    pub samples: usize,
    /// Samples before the trigger.
    pub pretrigger: i64,
    /// V
    pub threshold_v: f64,
}

/// Calls `each(record, samples_v)` for every record of the `.tradb` `path`, in `TRAI` order
/// (`samples_v` empty unless `samples`); stops at the first error, naming the record.
pub fn for_each_record(
    path: &Path,
    samples: bool,
    mut each: impl FnMut(TraRecord, Vec<f64>) -> Result<(), AeError>,
) -> Result<(), AeError> {
    let conn = open(path, "tr_data", ".tradb")?;
    let base = time_base(&globalinfo(&conn, path, "tr_globalinfo")?, path)?;
    let sql = "select d.TRAI, d.Time, d.Chan, d.SampleRate, d.Samples, d.Pretrigger, \
               d.Thr * p.ADC_µV, p.TR_mV, d.DataFormat, d.Data \
               from tr_data d left join tr_params p on p.ID = d.ParamID order by d.TRAI";
    let mut stmt = conn.prepare(sql).map_err(|e| bad(path, e))?;
    let mut rows = stmt.query([]).map_err(|e| bad(path, e))?;
    while let Some(r) = rows.next().map_err(|e| bad(path, e))? {
        let get_f = |i: usize| r.get::<_, Option<f64>>(i).map(|v| v.unwrap_or(f64::NAN));
        let record = (|| {
            Ok::<_, rusqlite::Error>(TraRecord {
                trai: r.get(0)?,
                time_s: get_f(1)? / base,
                channel: r.get::<_, Option<i64>>(2)?.unwrap_or(0),
                samplerate_hz: get_f(3)?,
                samples: r.get::<_, Option<i64>>(4)?.unwrap_or(0).max(0) as usize,
                pretrigger: r.get::<_, Option<i64>>(5)?.unwrap_or(0),
                threshold_v: get_f(6)? * to_ldem(Some("µV")).0,
            })
        })()
        .map_err(|e| bad(path, e))?;
        let volts = if samples {
            let tr_mv = get_f(7).map_err(|e| bad(path, e))?;
            let format: i64 = r
                .get::<_, Option<i64>>(8)
                .map_err(|e| bad(path, e))?
                .unwrap_or(-1);
            let blob = r
                .get_ref(9)
                .map_err(|e| bad(path, e))?
                .as_blob()
                .unwrap_or(&[]);
            let what = |why: String| bad(path, format!("record TRAI {}: {why}", record.trai));
            let counts = decode(blob, format, record.samples).map_err(what)?;
            counts
                .into_iter()
                .map(|c| c as f64 * tr_mv / 1000.0)
                .collect()
        } else {
            Vec::new()
        };
        each(record, volts)?;
    }
    Ok(())
}

/// The records of the `.tradb` `path` with their samples, in `TRAI` order.
pub fn read_records(path: &Path, samples: bool) -> Result<Vec<(TraRecord, Vec<f64>)>, AeError> {
    let mut out = Vec::new();
    for_each_record(path, samples, |r, s| {
        out.push((r, s));
        Ok(())
    })?;
    Ok(out)
}

/// The 16-bit values of a record's `Data` in `format`, `expect` of them.
fn decode(blob: &[u8], format: i64, expect: usize) -> Result<Vec<i32>, String> {
    let values: Vec<i32> = match format {
        0 => {
            if blob.len() != 2 * expect {
                return Err(format!(
                    "{} bytes of raw data for {expect} samples",
                    blob.len()
                ));
            }
            blob.chunks_exact(2)
                .map(|b| i16::from_le_bytes([b[0], b[1]]) as i32)
                .collect()
        }
        2 => {
            let mut reader = claxon::FlacReader::new(std::io::Cursor::new(blob))
                .map_err(|e| format!("its FLAC data cannot be read: {e}"))?;
            let samples: Result<Vec<i32>, _> = reader.samples().collect();
            samples.map_err(|e| format!("its FLAC data is truncated or damaged: {e}"))?
        }
        other => {
            return Err(format!(
                "DataFormat {other} is not one ldem reads (0: raw 16-bit, 2: FLAC)"
            ))
        }
    };
    if values.len() != expect {
        return Err(format!(
            "{} samples where the record says {expect}",
            values.len()
        ));
    }
    Ok(values)
}
