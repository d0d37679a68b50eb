//! Numbers of the JSON files that may not be finite: serde_json writes NaN and ±∞ as `null`,
//! and [`nan_if_null`] reads a `null` back as NaN.

use serde::{Deserialize, Deserializer};

/// An `f64` that a file may hold as `null` (a NaN or infinity when written): NaN then.
pub fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}
