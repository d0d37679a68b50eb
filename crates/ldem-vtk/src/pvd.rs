//! ParaView collections (`.pvd`) of snapshots over time: [`PvdWriter`] keeps one, rewritten whole
//! after each snapshot; [`read_pvd`] lists its `(time, file)` entries.

use std::io;
use std::path::{Path, PathBuf};

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::read::{next_event, Tag};
use crate::write::xml_escape;
use crate::{replace, VtkError};

/// A ParaView collection file, rewritten whole after each add so it is always valid even if a
/// run is cut short.
#[derive(Debug)]
pub struct PvdWriter {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl PvdWriter {
    /// Creates (or truncates) the collection file, empty.
    pub fn create(path: &Path) -> io::Result<Self> {
        let w = PvdWriter {
            path: path.to_path_buf(),
            entries: Vec::new(),
        };
        w.rewrite()?;
        Ok(w)
    }

    /// Rewrites the collection with `entries`, to go on adding to them (a resumed run).
    pub fn resume(path: &Path, entries: Vec<(f64, String)>) -> io::Result<Self> {
        let w = PvdWriter {
            path: path.to_path_buf(),
            entries,
        };
        w.rewrite()?;
        Ok(w)
    }

    /// Adds one dataset at `time`; `vtu_relative_path` is relative to the .pvd file's folder.
    pub fn add(&mut self, time: f64, vtu_relative_path: &str) -> io::Result<()> {
        self.entries.push((time, vtu_relative_path.to_string()));
        self.rewrite()
    }

    /// The entries written so far.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    fn rewrite(&self) -> io::Result<()> {
        let mut s = String::with_capacity(200 + 80 * self.entries.len());
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str("<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
        s.push_str("  <Collection>\n");
        for (t, f) in &self.entries {
            s.push_str(&format!(
                "    <DataSet timestep=\"{:e}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                t,
                xml_escape(f)
            ));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        // a reader never sees a half-written collection
        replace::replace(&self.path, s.as_bytes())
    }
}

/// Reads the `(time, file)` entries of a ParaView collection, in file order. File names are as
/// written (relative to the collection's folder).
pub fn read_pvd(path: &Path) -> Result<Vec<(f64, String)>, VtkError> {
    let fmt_err = |message: String| VtkError::Format {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|source| VtkError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    entries(&text).map_err(fmt_err)
}

/// The entries of a collection's XML.
fn entries(text: &str) -> Result<Vec<(f64, String)>, String> {
    let mut reader = Reader::from_str(text);
    let mut saw_collection = false;
    let mut out = Vec::new();
    loop {
        let tag = match next_event(&mut reader)? {
            Event::Start(e) | Event::Empty(e) => Tag::of(&e)?,
            Event::Eof => break,
            _ => continue,
        };
        match tag.name.as_str() {
            "VTKFile" if tag.attr("type") != Some("Collection") => {
                return Err(format!(
                    "VTKFile type is {:?}, expected \"Collection\"",
                    tag.attr("type").unwrap_or("")
                ));
            }
            "Collection" => saw_collection = true,
            "DataSet" => {
                let file = tag.attr("file").ok_or("DataSet without file")?;
                let t = match tag.attr("timestep") {
                    Some(t) => t
                        .trim()
                        .parse::<f64>()
                        .map_err(|_| format!("timestep {t:?} is not a number"))?,
                    None => out.len() as f64,
                };
                out.push((t, file.to_string()));
            }
            _ => {}
        }
    }
    if !saw_collection {
        return Err("no <Collection> element".into());
    }
    Ok(out)
}
