//! The features of a Vallen `.trfdb` (`trf_data`), which Vallen's software computed from the
//! transient records: one row per `TRAI`, each feature in ldem's units as `trf_fieldinfo` gives
//! its unit ([`super::units`]: kHz to Hz, mV to V, µs to s) and named by its own column with the
//! unit's suffix (`FFT_CoG_hz`, `PA_v`, `RT_s`, `Dur_s`, `CTP`, `FI_hz`, `FR_hz`).

use super::units::Units;
use super::{bad, open};
use crate::AeError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The stored features of one transient record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrfRecord {
    /// The transient record they belong to.
    pub trai: i64,
    /// Each feature, by its name and unit.
    #[serde(flatten)]
    pub features: BTreeMap<String, serde_json::Value>,
}

/// The features of the `.trfdb` `path`, in `TRAI` order.
pub fn read(path: &Path) -> Result<Vec<TrfRecord>, AeError> {
    let conn = open(path, "trf_data", ".trfdb")?;
    let units = Units::read(&conn, path, "trf_fieldinfo", None)?;
    let mut stmt = conn
        .prepare("select * from trf_data order by TRAI")
        .map_err(|e| bad(path, e))?;
    let names: Vec<String> = stmt.column_names().iter().map(|n| n.to_string()).collect();
    let Some(trai) = names.iter().position(|n| n == "TRAI") else {
        return Err(bad(path, "trf_data has no column TRAI"));
    };
    let mut rows = stmt.query([]).map_err(|e| bad(path, e))?;
    let mut out = Vec::new();
    while let Some(r) = rows.next().map_err(|e| bad(path, e))? {
        let mut features = BTreeMap::new();
        for (i, n) in names.iter().enumerate().filter(|(i, _)| *i != trai) {
            if let Ok(Some(v)) = r.get::<_, Option<f64>>(i) {
                features.insert(units.key(n), units.json(n, v, 0));
            }
        }
        let trai = r.get(trai).map_err(|e| bad(path, e))?;
        out.push(TrfRecord { trai, features });
    }
    Ok(out)
}

/// The features as `ldem ae read --json` prints them: `{"kind": "trfdb", "features": […]}`.
pub fn to_json(records: &[TrfRecord]) -> serde_json::Value {
    serde_json::json!({"kind": "trfdb", "features": records})
}
