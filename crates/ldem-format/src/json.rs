//! Reading the run folder's JSON files: parsed, their `format_version` checked (a newer major
//! version refused, naming both), then read into their typed structure or kept as a value for
//! a reader that shows every key (the report's tables).

use crate::version::{check, unversioned};
use crate::FormatError;
use serde::de::DeserializeOwned;
use serde_json::Value;
use std::path::Path;

/// `path` (the file `name` of the run folder) as a JSON value whose format version this build
/// reads.
pub fn read_value(path: &Path, name: &str) -> Result<Value, FormatError> {
    let text = std::fs::read_to_string(path).map_err(|error| FormatError::Io {
        path: path.display().to_string(),
        error,
    })?;
    let value: Value = serde_json::from_str(&text).map_err(|e| FormatError::Invalid {
        file: name.to_string(),
        why: e.to_string(),
    })?;
    check_value(name, &value)?;
    Ok(value)
}

/// Checks the `format_version` of the JSON value of file `name` (absent: the version of the
/// files written before it existed).
pub fn check_value(name: &str, value: &Value) -> Result<(), FormatError> {
    let found = value
        .get("format_version")
        .and_then(Value::as_str)
        .map_or_else(unversioned, str::to_string);
    check(name, &found)
}

/// `path` (the file `name` of the run folder) read into `T`.
pub fn read<T: DeserializeOwned>(path: &Path, name: &str) -> Result<T, FormatError> {
    serde_json::from_value(read_value(path, name)?).map_err(|e| FormatError::Invalid {
        file: name.to_string(),
        why: e.to_string(),
    })
}
