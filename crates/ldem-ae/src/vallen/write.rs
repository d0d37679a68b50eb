//! A run's hits and transient records written as Vallen files, in the schema of Vallen's own
//! (the tables, field info, global info and the views `view_ae_data`, `view_tr_data` and
//! `view_ae_markers` that vallenae and Vallen's software read): `hits.pridb` and `hits.tradb`.
//!
//! Each value is an integer in the file, times its channel's parameter (`ae_params`,
//! `tr_params`), chosen here per channel so that nothing clips and little is lost:
//!
//! | field | stored as | parameter |
//! |---|---|---|
//! | time, rise time, duration | ticks of `TimeBase` (rounded) | `TimeBase` = 10⁷, or the next power of 10 at or above the sample rate |
//! | amplitude, threshold | × `ADC_µV` | `ADC_µV` = the channel's largest amplitude or threshold / (2³¹ − 1), µV |
//! | RMS | × 0.0065536 `ADC_µV` | (Vallen's factor) |
//! | energy | × `ADC_TE` | `ADC_TE` = the largest energy / 2⁴⁰, eu |
//! | signal strength | × `ADC_SS` | `ADC_SS` = the largest / 2⁴⁰, nV·s |
//! | samples | 16-bit × `TR_mV` | `TR_mV` = the record's largest \|sample\| / 32 767, mV: no sample clips, and each record keeps 16 bits of its own peak (a `tr_params` row per record) |
//!
//! so a hit's fields read back within 2⁻³¹ of its largest (2⁻⁴⁰ for energy and signal
//! strength), a time within half a tick, a sample within half a 16-bit step. Records are raw
//! (`DataFormat` 0). `acq_setup` (Vallen's compressed set-up) and `data_integrity` (its hashes,
//! whose algorithm is not public) are left empty. The file is written under `NAME.tmp` and
//! renamed over `NAME` when whole.

use super::bad;
use crate::AeError;
use rusqlite::{params, Connection};
use std::path::Path;

/// One hit, in V, s, eu and nV·s.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportHit {
    /// Vallen's channel, from 1.
    pub channel: i64,
    /// Its first threshold crossing, s.
    pub time_s: f64,
    /// V
    pub threshold_v: f64,
    /// V
    pub amplitude_v: f64,
    /// s
    pub rise_time_s: f64,
    /// s
    pub duration_s: f64,
    /// eu
    pub energy_eu: f64,
    /// nV·s
    pub signal_strength_nvs: f64,
    /// V
    pub rms_v: f64,
    /// Threshold crossings.
    pub counts: u64,
    /// Its transient record's number (0: none).
    pub trai: i64,
}

/// One transient record: `samples_v[pretrigger]` is its trigger at `time_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportRecord {
    /// From 1, the number its hit names.
    pub trai: i64,
    /// Vallen's channel, from 1.
    pub channel: i64,
    /// The trigger (its hit's first crossing), s.
    pub time_s: f64,
    /// Hz (stored rounded to a whole Hz, as the file's column is an integer)
    pub samplerate_hz: f64,
    /// Samples before the trigger.
    pub pretrigger: usize,
    /// V
    pub threshold_v: f64,
    /// V
    pub samples_v: Vec<f64>,
}

/// What the files say of themselves: the writer, a line per channel's name, and their clock.
#[derive(Debug, Clone)]
pub struct ExportInfo {
    /// `WriterID` of the global info (`ldem 0.1.0`).
    pub writer: String,
    /// Label markers at time 0 (the run, each channel's sensor name).
    pub labels: Vec<String>,
    /// Ticks per second (see [`time_base`]).
    pub time_base: f64,
    /// Each channel's number, from 1.
    pub channels: Vec<i64>,
}

/// The clock of the files: 10⁷ ticks a second (Vallen's own), or the next power of ten at or
/// above the highest sample rate, so that a time is within half a sample.
pub fn time_base(sample_rate_hz: f64) -> f64 {
    let p = sample_rate_hz.max(1.0).log10().ceil().max(7.0);
    10f64.powi(p as i32)
}

/// The per-channel parameters of the files.
#[derive(Debug, Clone, Copy)]
struct Scale {
    adc_uv: f64,
    adc_te: f64,
    adc_ss: f64,
}

impl Scale {
    fn of(channel: i64, hits: &[ExportHit]) -> Scale {
        let own = || hits.iter().filter(|h| h.channel == channel);
        let largest = |v: &mut dyn Iterator<Item = f64>| {
            let m = v
                .filter(|x| x.is_finite())
                .fold(0.0f64, |m, x| m.max(x.abs()));
            if m > 0.0 {
                m
            } else {
                1.0
            }
        };
        let volts = largest(&mut own().flat_map(|h| [h.amplitude_v, h.threshold_v, h.rms_v]));
        Scale {
            adc_uv: volts * 1e6 / (2f64.powi(31) - 1.0),
            adc_te: largest(&mut own().map(|h| h.energy_eu)) / 2f64.powi(40),
            adc_ss: largest(&mut own().map(|h| h.signal_strength_nvs)) / 2f64.powi(40),
        }
    }
}

/// The value `v` in steps of `step`, rounded (null where it is not finite).
fn steps(v: f64, step: f64) -> Option<i64> {
    v.is_finite().then(|| (v / step).round() as i64)
}

/// A GUID-shaped identity of a file from the numbers `values` of its content: the same run
/// gives the same (its files are reproducible), another run another.
fn file_id(values: impl Iterator<Item = f64> + Clone) -> String {
    let crc = |seed: u32| {
        let mut h = crc32fast::Hasher::new_with_initial(seed);
        values.clone().for_each(|v| h.update(&v.to_le_bytes()));
        h.finalize()
    };
    let (a, b, c) = (crc(0), crc(0x9e37_79b9), crc(0x7f4a_7c15));
    format!(
        "{{{a:08X}-{:04X}-4{:03X}-8{:03X}-{:04X}{c:08X}}}",
        b >> 16,
        b & 0xfff,
        (c >> 20) & 0xfff,
        a & 0xffff
    )
}

/// Key and value of a row of a file's global info (`*_globalinfo`).
type Global = (&'static str, rusqlite::types::Value);

/// Writes the database `path`: a new `path.tmp` (an earlier one removed) with the tables and
/// views of `schema`, the rows `fill` inserts in one transaction, and the global info it returns
/// as the rows of `globalinfo`; then renamed over `path`.
fn write_database(
    path: &Path,
    schema: &str,
    globalinfo: &str,
    fill: impl FnOnce(&rusqlite::Transaction) -> rusqlite::Result<Vec<Global>>,
) -> Result<(), AeError> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    match std::fs::remove_file(&tmp) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(bad(&tmp, e)),
        _ => {}
    }
    let e = |e: rusqlite::Error| bad(&tmp, e);
    let mut conn = Connection::open(&tmp).map_err(e)?;
    conn.execute_batch("pragma journal_mode = off; pragma synchronous = off;")
        .map_err(e)?;
    conn.execute_batch(schema).map_err(e)?;
    let tx = conn.transaction().map_err(e)?;
    let global = fill(&tx).map_err(e)?;
    let insert = format!("insert into {globalinfo} values (?1, ?2)");
    for (k, v) in global {
        tx.execute(&insert, params![k, v]).map_err(e)?;
    }
    tx.commit().map_err(e)?;
    conn.close().map_err(|(_, err)| e(err))?;
    std::fs::rename(&tmp, path).map_err(|err| bad(path, err))
}

/// The tables, views and field info of a `.pridb` at `time_base` ticks a second.
fn pridb_schema(time_base: f64) -> String {
    let tb = time_base;
    format!(
        r#"
create table acq_setup (ID integer primary key, Data text);
create table ae_data ("SetID" integer primary key, "SetType" int, "Time" int, "Chan" int,
    "Status" int, "ParamID" int, "Thr" int, "Amp" int, "RiseT" int, "Dur" int, "Eny" int,
    "SS" int, "RMS" int, "Counts" int, "TRAI" int, "CCnt" int, "CEny" int, "CSS" int,
    "CHits" int, "PCTD" int, "PCTA" int);
create table ae_fieldinfo ("field", "Unit", "SetTypes", "Parameter", "Factor");
create table ae_globalinfo ("Key" unique, "Value");
create table ae_markers ("SetID" int unique, "Number" int, "Data" text);
create table ae_params ("ID" integer primary key, "SetupID" int, "Chan" int, "ADC_µV" real,
    "ADC_TE" real, "ADC_SS" real);
create table data_integrity ("TableName" text primary key unique, "HashV1" int, "LastRow" int);
create index idx_SetupID_Chan on ae_params (SetupID, Chan);
create view view_ae_data as select d.SetID as SetID, d.SetType as SetType,
    (d.Time * 1.0 / {tb}) as Time, d.Chan as Chan, d.Status as Status,
    (d.Thr * p.ADC_µV) as Thr, (d.Amp * p.ADC_µV) as Amp, (d.RiseT * 1e6 / {tb}) as RiseT,
    (d.Dur * 1e6 / {tb}) as Dur, (d.Eny * p.ADC_TE) as Eny, (d.SS * p.ADC_SS) as SS,
    (d.RMS * 0.0065536 * p.ADC_µV) as RMS, d.Counts as Counts, d.TRAI as TRAI,
    d.CCnt as CCnt, (d.CEny * p.ADC_TE) as CEny, (d.CSS * p.ADC_SS) as CSS,
    d.CHits as CHits, d.PCTD as PCTD, d.PCTA as PCTA
    from ae_data d left join ae_params p on p.ID = d.ParamID;
create view view_ae_markers as select m.*, l.SetType, (l.Time * 1.0 / {tb}) as Time
    from ae_markers m cross join ae_data l on l.SetID = m.SetID;
insert into ae_fieldinfo values
    ('Time', '[s]', null, null, 1.0 / {tb}), ('Chan', null, 12, null, null),
    ('Status', null, 14, null, null), ('ParamID', null, 14, null, null),
    ('Thr', '[µV]', 12, 'ADC_µV', null), ('Amp', '[µV]', 4, 'ADC_µV', null),
    ('RiseT', '[µs]', 4, null, 1e6 / {tb}), ('Dur', '[µs]', 4, null, 1e6 / {tb}),
    ('Eny', '[eu]', 12, 'ADC_TE', null), ('SS', '[nVs]', 12, 'ADC_SS', null),
    ('RMS', '[µV]', 12, 'ADC_µV', 0.0065536), ('Counts', null, 4, null, null),
    ('TRAI', null, 4, null, null), ('CCnt', null, 4, null, null),
    ('CEny', '[eu]', 4, 'ADC_TE', null), ('CSS', '[nVs]', 4, 'ADC_SS', null),
    ('CHits', null, 4, null, null), ('PCTD', null, 2, null, null),
    ('PCTA', null, 2, null, null);
"#
    )
}

/// The tables, views and field info of a `.tradb` at `time_base` ticks a second.
fn tradb_schema(time_base: f64) -> String {
    let tb = time_base;
    format!(
        r#"
create table tr_data ("SetID" integer primary key, "Time" int, "TRAI" int, "Status" int,
    "ParamID" int, "Chan" int, "Pretrigger" int, "Thr" int, "SampleRate" int, "Samples" int,
    "DataFormat" int, "Data" blob);
create table tr_fieldinfo ("field", "Unit", "Parameter");
create table tr_globalinfo ("Key" unique, "Value");
create table tr_params ("ID" integer primary key, "SetupID" int, "Chan" int, "ADC_µV" real,
    "TR_mV" real);
create index idx_TRAI on tr_data (TRAI);
create index idx_SetupID_Chan on tr_params (SetupID, Chan);
create view view_tr_data as select d.SetID as SetID, (d.Time * 1.0 / {tb}) as Time,
    d.TRAI as TRAI, d.Status as Status, d.Chan as Chan, d.Pretrigger as Pretrigger,
    (d.Thr * p.ADC_µV) as Thr, d.SampleRate as SampleRate, d.Samples as Samples,
    d.DataFormat as DataFormat, p.TR_mV as TR_mV, d.Data as Data
    from tr_data d left join tr_params p on p.ID = d.ParamID;
insert into tr_fieldinfo values ('Time', '[s]', null), ('Thr', '[µV]', 'ADC_µV'),
    ('SampleRate', '[Hz]', null), ('Data', null, 'TR_mV');
"#
    )
}

/// Writes `pridb` and `tradb`: the hits `hits` (in time order) and their records `records`.
pub fn write(
    pridb: &Path,
    tradb: &Path,
    info: &ExportInfo,
    hits: &[ExportHit],
    records: &[ExportRecord],
) -> Result<(), AeError> {
    let scales: Vec<(i64, Scale)> = (info.channels.iter())
        .map(|&c| (c, Scale::of(c, hits)))
        .collect();
    let id = file_id(
        (hits.iter()).flat_map(|h| [h.time_s, h.channel as f64, h.amplitude_v, h.energy_eu]),
    );
    write_pridb(pridb, info, &scales, &id, hits)?;
    write_tradb(tradb, info, &scales, &id, records)
}

/// Each channel's row of `ae_params`: `ID` = channel + 1 (row 1 the channel 0 of no
/// parameters, as Vallen writes it). In `tr_params` each record has its own row, `ID` = its
/// `SetID` + 1.
fn param_id(channel: i64) -> i64 {
    channel + 1
}

fn write_pridb(
    path: &Path,
    info: &ExportInfo,
    scales: &[(i64, Scale)],
    id: &str,
    hits: &[ExportHit],
) -> Result<(), AeError> {
    let schema = pridb_schema(info.time_base);
    write_database(path, &schema, "ae_globalinfo", |tx| {
        tx.execute("insert into ae_params values (1, 1, 0, 0, 0, 0)", [])?;
        for (c, s) in scales {
            tx.execute(
                "insert into ae_params values (?1, 1, ?2, ?3, ?4, ?5)",
                params![param_id(*c), c, s.adc_uv, s.adc_te, s.adc_ss],
            )?;
        }
        // a section's start, then the labels, at time 0
        let mut set_id = 1i64;
        tx.execute(
            "insert into ae_data (SetID, SetType, Time) values (1, 6, 0)",
            [],
        )?;
        tx.execute("insert into ae_markers values (1, 1, '')", [])?;
        for (k, text) in info.labels.iter().enumerate() {
            set_id += 1;
            tx.execute(
                "insert into ae_data (SetID, SetType, Time) values (?1, 4, 0)",
                [set_id],
            )?;
            tx.execute(
                "insert into ae_markers values (?1, ?2, ?3)",
                params![set_id, k as i64 + 1, text],
            )?;
        }
        let tick = |t: f64| steps(t, 1.0 / info.time_base);
        {
            let mut insert = tx.prepare(
                "insert into ae_data (SetID, SetType, Time, Chan, Status, ParamID, Thr, Amp, \
                 RiseT, Dur, Eny, SS, RMS, Counts, TRAI) \
                 values (?1, 2, ?2, ?3, 0, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13)",
            )?;
            for h in hits {
                set_id += 1;
                let s = scale_of(scales, h.channel);
                let uv = s.adc_uv * 1e-6;
                insert.execute(params![
                    set_id,
                    tick(h.time_s),
                    h.channel,
                    param_id(h.channel),
                    steps(h.threshold_v, uv),
                    steps(h.amplitude_v, uv),
                    tick(h.rise_time_s),
                    tick(h.duration_s),
                    steps(h.energy_eu, s.adc_te),
                    steps(h.signal_strength_nvs, s.adc_ss),
                    steps(h.rms_v, 0.0065536 * uv),
                    h.counts as i64,
                    (h.trai > 0).then_some(h.trai),
                ])?;
            }
        }
        Ok(vec![
            ("Version", 1.into()),
            ("FileStatus", 0.into()),
            ("TimeBase", (info.time_base as i64).into()),
            ("WriterID", info.writer.clone().into()),
            ("FileID", id.to_string().into()),
            ("ValidSets", set_id.into()),
            (
                "TRAI",
                hits.iter().map(|h| h.trai).max().unwrap_or(0).into(),
            ),
        ])
    })
}

/// The `TR_mV` of record `r`: its largest |sample| / 32 767, in mV (1 for a silent record).
fn tr_mv(r: &ExportRecord) -> f64 {
    let top = (r.samples_v.iter())
        .filter(|v| v.is_finite())
        .fold(0.0f64, |m, v| m.max(v.abs()));
    if top > 0.0 {
        top * 1e3 / 32767.0
    } else {
        1.0
    }
}

fn scale_of(scales: &[(i64, Scale)], channel: i64) -> Scale {
    (scales.iter())
        .find(|(c, _)| *c == channel)
        .map(|(_, s)| *s)
        .unwrap_or(Scale {
            adc_uv: 1.0,
            adc_te: 1.0,
            adc_ss: 1.0,
        })
}

fn write_tradb(
    path: &Path,
    info: &ExportInfo,
    scales: &[(i64, Scale)],
    reference: &str,
    records: &[ExportRecord],
) -> Result<(), AeError> {
    let schema = tradb_schema(info.time_base);
    write_database(path, &schema, "tr_globalinfo", |tx| {
        tx.execute("insert into tr_params values (1, 1, 0, 0, 0)", [])?;
        {
            // each record its own range: its largest sample is ±32 767
            let mut param = tx.prepare("insert into tr_params values (?1, 1, ?2, ?3, ?4)")?;
            for (k, r) in records.iter().enumerate() {
                let s = scale_of(scales, r.channel);
                param.execute(params![k as i64 + 2, r.channel, s.adc_uv, tr_mv(r)])?;
            }
        }
        {
            let mut insert = tx.prepare(
                "insert into tr_data (SetID, Time, TRAI, Status, ParamID, Chan, Pretrigger, \
                 Thr, SampleRate, Samples, DataFormat, Data) \
                 values (?1, ?2, ?3, 0, ?4, ?5, ?6, ?7, ?8, ?9, 0, ?10)",
            )?;
            for (k, r) in records.iter().enumerate() {
                let s = scale_of(scales, r.channel);
                let step_v = tr_mv(r) * 1e-3;
                let data: Vec<u8> = (r.samples_v.iter())
                    .flat_map(|v| {
                        let q = (v / step_v).round().clamp(-32767.0, 32767.0) as i16;
                        q.to_le_bytes()
                    })
                    .collect();
                insert.execute(params![
                    k as i64 + 1,
                    steps(r.time_s, 1.0 / info.time_base),
                    r.trai,
                    k as i64 + 2,
                    r.channel,
                    r.pretrigger as i64,
                    steps(r.threshold_v, s.adc_uv * 1e-6),
                    r.samplerate_hz.round() as i64,
                    r.samples_v.len() as i64,
                    data,
                ])?;
            }
        }
        let own = file_id((records.iter()).flat_map(|r| {
            let first = r.samples_v.first().copied().unwrap_or(0.0);
            [r.time_s, r.trai as f64, r.samples_v.len() as f64, first]
        }));
        Ok(vec![
            ("Version", 1.into()),
            ("FileStatus", 0.into()),
            ("TimeBase", (info.time_base as i64).into()),
            ("BytesPerSample", 2.into()),
            ("WriterID", info.writer.clone().into()),
            ("FileID", own.into()),
            ("ReferenceID", reference.to_string().into()),
            ("ValidSets", (records.len() as i64).into()),
            (
                "TRAI",
                records.iter().map(|r| r.trai).max().unwrap_or(0).into(),
            ),
        ])
    })
}
