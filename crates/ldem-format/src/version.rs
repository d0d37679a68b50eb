//! The version of the run folder's format (docs/files.md, "Format version"): `MAJOR.MINOR`,
//! written as `format_version` into `summary.json` and `model.json`. A new minor version only
//! adds keys or columns, which an older reader ignores; a new major version changes or removes
//! some, and a reader refuses a file of a major version newer than its own, naming both.

use crate::FormatError;

/// The format this build writes and reads.
pub const FORMAT_VERSION: &str = "1.1";

/// The version files written before `format_version` existed are of: the same schema.
pub fn unversioned() -> String {
    "1.0".to_string()
}

/// `MAJOR.MINOR` of a version string (`"1.0"` → `(1, 0)`), none if it is not one.
fn parse(v: &str) -> Option<(u32, u32)> {
    let (major, minor) = v.trim().split_once('.')?;
    Some((major.parse().ok()?, minor.parse().ok()?))
}

/// Checks the `format_version` `found` of the file `file`: refused when it is not a version,
/// or when its major version is newer than this build's.
pub fn check(file: &str, found: &str) -> Result<(), FormatError> {
    let ours = parse(FORMAT_VERSION).expect("FORMAT_VERSION is MAJOR.MINOR");
    match parse(found) {
        Some((major, _)) if major <= ours.0 => Ok(()),
        Some(_) => Err(FormatError::Newer {
            file: file.to_string(),
            found: found.to_string(),
            ours: FORMAT_VERSION.to_string(),
        }),
        None => Err(FormatError::Invalid {
            file: file.to_string(),
            why: format!("format_version \"{found}\" is not MAJOR.MINOR"),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Older and same major versions are read (a newer minor only adds keys); a newer major is
    /// refused with both versions named; a malformed one is refused too.
    #[test]
    fn a_newer_major_version_is_refused_naming_both() {
        assert!(check("summary.json", "1.0").is_ok());
        assert!(check("summary.json", "1.7").is_ok());
        assert!(check("summary.json", "0.9").is_ok());
        let e = check("summary.json", "2.0").unwrap_err().to_string();
        assert!(
            e.contains("summary.json") && e.contains("2.0") && e.contains(FORMAT_VERSION),
            "{e}"
        );
        assert!(check("model.json", "one").is_err());
    }
}
