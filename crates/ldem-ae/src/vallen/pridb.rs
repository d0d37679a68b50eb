//! The hits of a Vallen `.pridb` (`ae_data` rows of `SetType` 2), in SI units: each raw field
//! times its `ae_params` column (by the hit's `ParamID`) and factor, as `ae_fieldinfo` names
//! them, and its unit (µV to V, µs to s, nVs to V·s; energy in eu = 1e-14 V²·s as Vallen
//! defines it); times in ticks of `TimeBase`.

use super::{bad, globalinfo, open, si, tick_s};
use crate::AeError;
use rusqlite::Connection;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// `SetType` of a hit in `ae_data`.
pub const HIT: i64 = 2;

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
}

/// How a field's raw integer becomes its value: times the `ae_params` column `parameter` and
/// `factor`, in `unit`.
struct Field {
    unit: Option<String>,
    parameter: Option<String>,
    factor: Option<f64>,
}

/// The hits of the `.pridb` `path`, in `SetID` order.
pub fn read_hits(path: &Path) -> Result<Vec<PriHit>, AeError> {
    let conn = open(path, "ae_data", ".pridb")?;
    let tick = tick_s(&globalinfo(&conn, path, "ae_globalinfo")?, path)?;
    let fields = field_info(&conn, path)?;
    let params = param_rows(&conn, path)?;
    // a field's value in the file's unit, and in SI
    let in_unit = |name: &str, raw: f64, param: i64| -> f64 {
        let Some(f) = fields.get(name) else {
            return raw;
        };
        let scale = (f.parameter.as_ref())
            .and_then(|p| params.get(&param).and_then(|row| row.get(p)))
            .copied()
            .unwrap_or(1.0);
        raw * scale * f.factor.unwrap_or(1.0)
    };
    let value = |name: &str, raw: f64, param: i64| -> f64 {
        let unit = fields.get(name).and_then(|f| f.unit.as_deref());
        in_unit(name, raw, param) * si(unit)
    };
    let sql =
        "select SetID, Time, Chan, ParamID, Thr, Amp, RiseT, Dur, Eny, RMS, SS, Counts, TRAI \
               from ae_data where SetType = ?1 order by SetID";
    let mut stmt = conn.prepare(sql).map_err(|e| bad(path, e))?;
    let rows = stmt
        .query_map([HIT], |r| {
            let num = |i: usize| -> rusqlite::Result<f64> {
                Ok(r.get::<_, Option<f64>>(i)?.unwrap_or(f64::NAN))
            };
            let param: i64 = r.get::<_, Option<i64>>(3)?.unwrap_or(0);
            Ok(PriHit {
                set_id: r.get(0)?,
                time_s: num(1)? * tick,
                channel: r.get::<_, Option<i64>>(2)?.unwrap_or(0),
                param_id: param,
                threshold_v: value("Thr", num(4)?, param),
                amplitude_v: value("Amp", num(5)?, param),
                rise_time_s: value("RiseT", num(6)?, param),
                duration_s: value("Dur", num(7)?, param),
                energy_eu: value("Eny", num(8)?, param),
                rms_v: value("RMS", num(9)?, param),
                signal_strength_nvs: in_unit("SS", num(10)?, param),
                counts: r.get::<_, Option<i64>>(11)?.unwrap_or(0),
                trai: r.get::<_, Option<i64>>(12)?.unwrap_or(0),
            })
        })
        .map_err(|e| bad(path, e))?;
    rows.collect::<Result<_, _>>().map_err(|e| bad(path, e))
}

/// `ae_fieldinfo`: each field's unit, parameter column and factor.
fn field_info(conn: &Connection, path: &Path) -> Result<BTreeMap<String, Field>, AeError> {
    let mut stmt = conn
        .prepare("select field, Unit, Parameter, Factor from ae_fieldinfo")
        .map_err(|e| bad(path, format!("ae_fieldinfo: {e}")))?;
    let rows = stmt
        .query_map([], |r| {
            Ok((
                r.get::<_, String>(0)?,
                Field {
                    unit: r.get(1)?,
                    parameter: r.get(2)?,
                    factor: r.get(3)?,
                },
            ))
        })
        .map_err(|e| bad(path, e))?;
    rows.collect::<Result<_, _>>().map_err(|e| bad(path, e))
}

/// `ae_params`: per `ID`, its real columns by name (`ADC_µV`, `ADC_TE`, `ADC_SS`, …).
fn param_rows(
    conn: &Connection,
    path: &Path,
) -> Result<BTreeMap<i64, BTreeMap<String, f64>>, AeError> {
    let mut stmt = conn
        .prepare("select * from ae_params")
        .map_err(|e| bad(path, format!("ae_params: {e}")))?;
    let names: Vec<String> = stmt.column_names().iter().map(|n| n.to_string()).collect();
    let mut rows = stmt.query([]).map_err(|e| bad(path, e))?;
    let mut out = BTreeMap::new();
    while let Some(r) = rows.next().map_err(|e| bad(path, e))? {
        let id: i64 = r.get("ID").map_err(|e| bad(path, e))?;
        let mut row = BTreeMap::new();
        for (i, n) in names.iter().enumerate() {
            if let Ok(Some(v)) = r.get::<_, Option<f64>>(i) {
                row.insert(n.clone(), v);
            }
        }
        out.insert(id, row);
    }
    Ok(out)
}
