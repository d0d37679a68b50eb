//! The units of a Vallen file's fields, as its own tables give them: `*_fieldinfo` names, per
//! field, a unit, a column of `*_params` (a per-channel scale, by the record's `ParamID`) and a
//! factor, so that a raw integer `r` is `r × params[ParamID][column] × factor` in that unit.
//! Here that value is then put in ldem's units (SI, with energy in eu = 1e-14 V²·s and signal
//! strength in nV·s as AE reports them), and a field kept by its own name gets the unit's suffix
//! (`PA0` in mV is `PA0_v` in V). No equation beyond those products.

use super::bad;
use crate::AeError;
use rusqlite::Connection;
use std::collections::BTreeMap;
use std::path::Path;

/// The factor from a unit of Vallen's field info to ldem's, and the suffix of a field in it:
/// µV, mV to V; µs, ms to s; kHz to Hz; eu, nVs and s as they are; anything else unchanged,
/// without a suffix.
pub fn to_ldem(unit: Option<&str>) -> (f64, &'static str) {
    match unit.map(|u| u.trim().trim_matches(|c| c == '[' || c == ']')) {
        Some("µV") | Some("uV") => (1e-6, "_v"),
        Some("mV") => (1e-3, "_v"),
        Some("V") => (1.0, "_v"),
        Some("µs") | Some("us") => (1e-6, "_s"),
        Some("ms") => (1e-3, "_s"),
        Some("s") => (1.0, "_s"),
        Some("kHz") => (1e3, "_hz"),
        Some("Hz") => (1.0, "_hz"),
        Some("eu") => (1.0, "_eu"),
        Some("nVs") => (1.0, "_nvs"),
        _ => (1.0, ""),
    }
}

/// How one field's raw value becomes its value in the file's unit.
#[derive(Debug, Clone, Default)]
struct Field {
    unit: Option<String>,
    parameter: Option<String>,
    factor: Option<f64>,
}

/// A file's field info and parameter rows: what turns its raw fields into values.
#[derive(Debug, Default)]
pub struct Units {
    fields: BTreeMap<String, Field>,
    params: BTreeMap<i64, BTreeMap<String, f64>>,
}

impl Units {
    /// The field info of `fieldinfo` and, when named, the rows of `params`. A file without a
    /// `Parameter` or `Factor` column (the `.trfdb`'s) reads them as absent.
    pub fn read(
        conn: &Connection,
        path: &Path,
        fieldinfo: &str,
        params: Option<&str>,
    ) -> Result<Units, AeError> {
        let mut stmt = conn
            .prepare(&format!("select * from {fieldinfo}"))
            .map_err(|e| bad(path, format!("{fieldinfo}: {e}")))?;
        let names: Vec<String> = stmt.column_names().iter().map(|n| n.to_string()).collect();
        let col = |n: &str| names.iter().position(|c| c.eq_ignore_ascii_case(n));
        let (field, unit, param, factor) =
            (col("field"), col("Unit"), col("Parameter"), col("Factor"));
        let Some(field) = field else {
            return Err(bad(path, format!("{fieldinfo} has no column `field`")));
        };
        let mut rows = stmt.query([]).map_err(|e| bad(path, e))?;
        let mut fields = BTreeMap::new();
        while let Some(r) = rows.next().map_err(|e| bad(path, e))? {
            let text = |i: Option<usize>| i.and_then(|i| r.get::<_, Option<String>>(i).ok()?);
            let Some(name) = text(Some(field)) else {
                continue;
            };
            let f = Field {
                unit: text(unit),
                parameter: text(param),
                factor: factor.and_then(|i| r.get::<_, Option<f64>>(i).ok()?),
            };
            fields.insert(name, f);
        }
        let params = match params {
            Some(table) => param_rows(conn, path, table)?,
            None => BTreeMap::new(),
        };
        Ok(Units { fields, params })
    }

    /// The value of field `name` of raw value `raw` in a record of `param_id`, in ldem's unit.
    pub fn value(&self, name: &str, raw: f64, param_id: i64) -> f64 {
        let Some(f) = self.fields.get(name) else {
            return raw;
        };
        let scale = (f.parameter.as_ref())
            .and_then(|p| self.params.get(&param_id).and_then(|row| row.get(p)))
            .copied()
            .unwrap_or(1.0);
        raw * scale * f.factor.unwrap_or(1.0) * to_ldem(f.unit.as_deref()).0
    }

    /// Field `name` of raw value `raw` as JSON: an integer where the field is a count (no unit,
    /// parameter or factor: `CCnt`, `CHits`, `CTP`), else its value in ldem's unit.
    pub fn json(&self, name: &str, raw: f64, param_id: i64) -> serde_json::Value {
        let count = self
            .fields
            .get(name)
            .is_none_or(|f| f.unit.is_none() && f.parameter.is_none() && f.factor.is_none());
        if count && raw.fract() == 0.0 && raw.abs() < 2f64.powi(53) {
            serde_json::Value::from(raw as i64)
        } else {
            serde_json::Value::from(self.value(name, raw, param_id))
        }
    }

    /// The name under which field `name` is kept: its own, with its unit's suffix.
    pub fn key(&self, name: &str) -> String {
        let unit = self.fields.get(name).and_then(|f| f.unit.as_deref());
        format!("{name}{}", to_ldem(unit).1)
    }
}

/// `params`: per `ID`, its real columns by name (`ADC_µV`, `ADC_TE`, `ADC_SS`, `TR_mV`, …).
fn param_rows(
    conn: &Connection,
    path: &Path,
    table: &str,
) -> Result<BTreeMap<i64, BTreeMap<String, f64>>, AeError> {
    let mut stmt = conn
        .prepare(&format!("select * from {table}"))
        .map_err(|e| bad(path, format!("{table}: {e}")))?;
    let names: Vec<String> = stmt.column_names().iter().map(|n| n.to_string()).collect();
    let mut rows = stmt.query([]).map_err(|e| bad(path, e))?;
    let mut out = BTreeMap::new();
    while let Some(r) = rows.next().map_err(|e| bad(path, e))? {
        let id: i64 = r
            .get("ID")
            .map_err(|e| bad(path, format!("{table}: {e}")))?;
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
