//! The records of a Vallen `.pridb` (`ae_data`, by `SetType`: 1 parametric, 2 hit, 3 status,
//! 4–6 markers, whose text is in `ae_markers`), in ldem's units ([`super::units`]: each raw field
//! times its `ae_params` column, by the record's `ParamID`, and factor, as `ae_fieldinfo` names
//! them; µV to V, µs to s; energy in eu = 1e-14 V²·s and signal strength in nV·s as Vallen
//! reports them); times in ticks of `TimeBase`, divided by it. The fields a kind of record has are named; any
//! other column the file has, with a value, is kept in `extra` under its own name and unit.

use super::units::Units;
use super::{bad, globalinfo, has_table, open, time_base};
use crate::AeError;
use rusqlite::Connection;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// `SetType` of a parametric record in `ae_data`.
pub const PARAMETRIC: i64 = 1;
/// `SetType` of a hit.
pub const HIT: i64 = 2;
/// `SetType` of a status record.
pub const STATUS: i64 = 3;
/// `SetType`s of markers: a label, a date and time, the start of a section.
pub const MARKERS: [i64; 3] = [4, 5, 6];

/// Columns of other fields of a record, by name (its unit's suffix: `CEny_eu`, `PA0_v`), each
/// a number in ldem's unit or an integer count.
pub type Extra = BTreeMap<String, serde_json::Value>;

/// One hit of a `.pridb`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PriHit {
    /// Its row, in the file's order.
    pub set_id: i64,
    /// s
    pub time_s: f64,
    /// The channel.
    pub channel: i64,
    /// Its row of `ae_params`.
    pub param_id: i64,
    /// V
    pub threshold_v: f64,
    /// V
    pub amplitude_v: f64,
    /// s
    pub rise_time_s: f64,
    /// s
    pub duration_s: f64,
    /// eu (1e-14 V²·s)
    pub energy_eu: f64,
    /// V
    pub rms_v: f64,
    /// nV·s
    pub signal_strength_nvs: f64,
    /// Threshold crossings.
    pub counts: i64,
    /// Its transient record in the `.tradb` (0: none).
    pub trai: i64,
    /// The acquisition's status bits.
    pub status: i64,
    /// The other fields (cascade counts and energy: `CCnt`, `CEny_eu`, `CSS_nvs`, `CHits`).
    #[serde(flatten)]
    pub extra: Extra,
}

/// One status record: a channel's threshold and its continuous energy and RMS since the last.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PriStatus {
    /// Its row.
    pub set_id: i64,
    /// s
    pub time_s: f64,
    /// The channel.
    pub channel: i64,
    /// Its row of `ae_params`.
    pub param_id: i64,
    /// V
    pub threshold_v: f64,
    /// eu
    pub energy_eu: f64,
    /// nV·s
    pub signal_strength_nvs: f64,
    /// V
    pub rms_v: f64,
    /// The acquisition's status bits.
    pub status: i64,
    /// The other fields.
    #[serde(flatten)]
    pub extra: Extra,
}

/// One parametric record: the parametric inputs (`PA0_v` …, in `extra`) and counters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PriParametric {
    /// Its row.
    pub set_id: i64,
    /// s
    pub time_s: f64,
    /// Its row of `ae_params`.
    pub param_id: i64,
    /// The acquisition's status bits.
    pub status: i64,
    /// The parametric counter of time (`PCTD`).
    pub pctd: i64,
    /// The parametric counter of events (`PCTA`).
    pub pcta: i64,
    /// The parametric inputs and other fields.
    #[serde(flatten)]
    pub extra: Extra,
}

/// One marker: a label, a date and time, or the start of a section.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PriMarker {
    /// Its row.
    pub set_id: i64,
    /// 4 label, 5 date and time, 6 section start.
    pub set_type: i64,
    /// `"label"`, `"datetime"` or `"section"`.
    pub kind: &'static str,
    /// s
    pub time_s: f64,
    /// Its number (none for a date).
    pub number: Option<i64>,
    /// Its text.
    pub data: String,
}

/// Every record of a `.pridb`, each kind in `SetID` order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PriFile {
    /// The hits.
    pub hits: Vec<PriHit>,
    /// The status records.
    pub status: Vec<PriStatus>,
    /// The parametric records.
    pub parametric: Vec<PriParametric>,
    /// The markers.
    pub markers: Vec<PriMarker>,
}

impl PriFile {
    /// The file as `ldem ae read --json` prints it: `{"kind": "pridb", "hits": […], "status":
    /// […], "parametric": […], "markers": […]}`.
    pub fn to_json(&self) -> serde_json::Value {
        let mut v = serde_json::json!(self);
        v["kind"] = serde_json::json!("pridb");
        v
    }
}

/// An open `.pridb`: its connection, its clock and its units.
struct Pridb<'p> {
    path: &'p Path,
    conn: Connection,
    base: f64,
    units: Units,
}

/// One row of `ae_data`: its raw numeric fields by column name (the null ones left out).
struct Row(BTreeMap<String, f64>);

impl Row {
    fn raw(&self, name: &str) -> Option<f64> {
        self.0.get(name).copied()
    }
    fn int(&self, name: &str) -> i64 {
        self.raw(name).map_or(0, |v| v as i64)
    }
}

impl<'p> Pridb<'p> {
    fn open(path: &'p Path) -> Result<Pridb<'p>, AeError> {
        let conn = open(path, "ae_data", ".pridb")?;
        let base = time_base(&globalinfo(&conn, path, "ae_globalinfo")?, path)?;
        let units = Units::read(&conn, path, "ae_fieldinfo", Some("ae_params"))?;
        Ok(Pridb {
            path,
            conn,
            base,
            units,
        })
    }

    /// The rows of `SetType` `set_type`, in `SetID` order.
    fn rows(&self, set_type: i64) -> Result<Vec<Row>, AeError> {
        let sql = "select * from ae_data where SetType = ?1 order by SetID";
        let mut stmt = self.conn.prepare(sql).map_err(|e| bad(self.path, e))?;
        let names: Vec<String> = stmt.column_names().iter().map(|n| n.to_string()).collect();
        let mut rows = stmt.query([set_type]).map_err(|e| bad(self.path, e))?;
        let mut out = Vec::new();
        while let Some(r) = rows.next().map_err(|e| bad(self.path, e))? {
            let mut row = BTreeMap::new();
            for (i, n) in names.iter().enumerate() {
                if let Ok(Some(v)) = r.get::<_, Option<f64>>(i) {
                    row.insert(n.clone(), v);
                }
            }
            out.push(Row(row));
        }
        Ok(out)
    }

    /// Field `name` of `row` in ldem's unit (NaN where it is null).
    fn value(&self, row: &Row, name: &str) -> f64 {
        row.raw(name).map_or(f64::NAN, |raw| {
            self.units.value(name, raw, row.int("ParamID"))
        })
    }

    fn time(&self, row: &Row) -> f64 {
        row.raw("Time").map_or(f64::NAN, |t| t / self.base)
    }

    /// The fields of `row` other than `named` (and `SetID`, `SetType`), in ldem's units.
    fn extra(&self, row: &Row, named: &[&str]) -> Extra {
        (row.0.keys())
            .filter(|k| !named.contains(&k.as_str()) && *k != "SetID" && *k != "SetType")
            .map(|k| {
                let raw = row.0[k];
                (
                    self.units.key(k),
                    self.units.json(k, raw, row.int("ParamID")),
                )
            })
            .collect()
    }

    fn hits(&self) -> Result<Vec<PriHit>, AeError> {
        const NAMED: [&str; 13] = [
            "Time", "Chan", "ParamID", "Thr", "Amp", "RiseT", "Dur", "Eny", "RMS", "SS", "Counts",
            "TRAI", "Status",
        ];
        let rows = self.rows(HIT)?;
        Ok((rows.iter())
            .map(|r| PriHit {
                set_id: r.int("SetID"),
                time_s: self.time(r),
                channel: r.int("Chan"),
                param_id: r.int("ParamID"),
                threshold_v: self.value(r, "Thr"),
                amplitude_v: self.value(r, "Amp"),
                rise_time_s: self.value(r, "RiseT"),
                duration_s: self.value(r, "Dur"),
                energy_eu: self.value(r, "Eny"),
                rms_v: self.value(r, "RMS"),
                signal_strength_nvs: self.value(r, "SS"),
                counts: r.int("Counts"),
                trai: r.int("TRAI"),
                status: r.int("Status"),
                extra: self.extra(r, &NAMED),
            })
            .collect())
    }

    fn status(&self) -> Result<Vec<PriStatus>, AeError> {
        const NAMED: [&str; 8] = [
            "Time", "Chan", "ParamID", "Thr", "Eny", "SS", "RMS", "Status",
        ];
        let rows = self.rows(STATUS)?;
        Ok((rows.iter())
            .map(|r| PriStatus {
                set_id: r.int("SetID"),
                time_s: self.time(r),
                channel: r.int("Chan"),
                param_id: r.int("ParamID"),
                threshold_v: self.value(r, "Thr"),
                energy_eu: self.value(r, "Eny"),
                signal_strength_nvs: self.value(r, "SS"),
                rms_v: self.value(r, "RMS"),
                status: r.int("Status"),
                extra: self.extra(r, &NAMED),
            })
            .collect())
    }

    fn parametric(&self) -> Result<Vec<PriParametric>, AeError> {
        const NAMED: [&str; 5] = ["Time", "ParamID", "Status", "PCTD", "PCTA"];
        let rows = self.rows(PARAMETRIC)?;
        Ok((rows.iter())
            .map(|r| PriParametric {
                set_id: r.int("SetID"),
                time_s: self.time(r),
                param_id: r.int("ParamID"),
                status: r.int("Status"),
                pctd: r.int("PCTD"),
                pcta: r.int("PCTA"),
                extra: self.extra(r, &NAMED),
            })
            .collect())
    }

    fn markers(&self) -> Result<Vec<PriMarker>, AeError> {
        // a file without marker texts still has its markers' rows
        let texts = if has_table(&self.conn, "ae_markers") {
            "m.Number, m.Data from ae_data d left join ae_markers m on m.SetID = d.SetID"
        } else {
            "null, null from ae_data d"
        };
        let sql = format!(
            "select d.SetID, d.SetType, d.Time, {texts} where d.SetType in (4, 5, 6) \
             order by d.SetID"
        );
        let mut stmt = self.conn.prepare(&sql).map_err(|e| bad(self.path, e))?;
        let rows = stmt
            .query_map([], |r| {
                let set_type: i64 = r.get(1)?;
                Ok(PriMarker {
                    set_id: r.get(0)?,
                    set_type,
                    kind: match set_type {
                        4 => "label",
                        5 => "datetime",
                        _ => "section",
                    },
                    time_s: r.get::<_, Option<f64>>(2)?.unwrap_or(f64::NAN) / self.base,
                    number: r.get(3)?,
                    data: r.get::<_, Option<String>>(4)?.unwrap_or_default(),
                })
            })
            .map_err(|e| bad(self.path, e))?;
        rows.collect::<Result<_, _>>()
            .map_err(|e| bad(self.path, e))
    }
}

/// The hits of the `.pridb` `path`, in `SetID` order.
pub fn read_hits(path: &Path) -> Result<Vec<PriHit>, AeError> {
    Pridb::open(path)?.hits()
}

/// Every record of the `.pridb` `path`.
pub fn read(path: &Path) -> Result<PriFile, AeError> {
    let db = Pridb::open(path)?;
    Ok(PriFile {
        hits: db.hits()?,
        status: db.status()?,
        parametric: db.parametric()?,
        markers: db.markers()?,
    })
}
