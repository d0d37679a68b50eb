//! Vallen's AE files, SQLite databases (vallenae's documentation of the format): `.pridb`, the
//! hits with their features, status, parametric and marker records (`pridb`), `.tradb`, the
//! transient records (`tradb`), and `.trfdb`, the features computed from them (`trfdb`), each
//! read with the units its own tables give (`units`: `*_fieldinfo`, a unit, a column of
//! `*_params` and a factor per field; `*_globalinfo`: `TimeBase`, ticks per second). Opened
//! read-only; every error names the file and what is wrong. `write` writes a run's hits and
//! records as such files. No equation.

pub mod pridb;
pub mod tradb;
pub mod trfdb;
pub mod units;
pub mod write;

use crate::AeError;
use rusqlite::{Connection, OpenFlags};
use std::collections::BTreeMap;
use std::path::Path;

/// The error of a Vallen file: `path` and what is wrong with it.
pub fn bad(path: &Path, why: impl std::fmt::Display) -> AeError {
    AeError::Io {
        path: path.to_path_buf(),
        error: std::io::Error::new(std::io::ErrorKind::InvalidData, why.to_string()),
    }
}

/// The database `path`, read-only, refused unless it is SQLite and has the table `table`.
pub fn open(path: &Path, table: &str, kind: &str) -> Result<Connection, AeError> {
    if !path.is_file() {
        return Err(bad(path, "no such file"));
    }
    let flags = OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX;
    let conn = Connection::open_with_flags(path, flags).map_err(|e| bad(path, e))?;
    match tables(&conn, table) {
        Ok(1) => Ok(conn),
        Ok(_) => Err(bad(
            path,
            format!("a {kind} has a table {table}; this file has none"),
        )),
        Err(e) => Err(bad(
            path,
            format!("not a {kind} (a Vallen SQLite database): {e}"),
        )),
    }
}

/// How many tables (0 or 1) of the name `table` the database has; an error where it is no
/// database.
fn tables(conn: &Connection, table: &str) -> rusqlite::Result<i64> {
    conn.query_row(
        "select count(*) from sqlite_master where type = 'table' and name = ?1",
        [table],
        |r| r.get(0),
    )
}

/// Whether the (open) database has the table `table`.
pub fn has_table(conn: &Connection, table: &str) -> bool {
    tables(conn, table).is_ok_and(|n| n == 1)
}

/// The `Key → Value` of the table `table` (`ae_globalinfo`, `tr_globalinfo`).
pub fn globalinfo(
    conn: &Connection,
    path: &Path,
    table: &str,
) -> Result<BTreeMap<String, String>, AeError> {
    let mut stmt = conn
        .prepare(&format!("select Key, Value from {table}"))
        .map_err(|e| bad(path, e))?;
    let rows = stmt
        .query_map([], |r| {
            let v: rusqlite::types::Value = r.get(1)?;
            let text = match v {
                rusqlite::types::Value::Text(t) => t,
                rusqlite::types::Value::Integer(i) => i.to_string(),
                rusqlite::types::Value::Real(x) => x.to_string(),
                _ => String::new(),
            };
            Ok((r.get::<_, String>(0)?, text))
        })
        .map_err(|e| bad(path, e))?;
    rows.collect::<Result<_, _>>().map_err(|e| bad(path, e))
}

/// The ticks per second of the file's clock, `TimeBase` (`*_globalinfo`): a time in seconds
/// is its ticks / `TimeBase` (a division, correctly rounded: 39 900 000 ticks at 10 MHz are
/// 3.99 s, where × 1e-7 gives 3.9899999999999998).
pub fn time_base(info: &BTreeMap<String, String>, path: &Path) -> Result<f64, AeError> {
    let base: f64 = info
        .get("TimeBase")
        .and_then(|v| v.trim().parse().ok())
        .filter(|b: &f64| b.is_finite() && *b > 0.0)
        .ok_or_else(|| bad(path, "its global info has no positive TimeBase"))?;
    Ok(base)
}
