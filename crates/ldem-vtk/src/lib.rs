//! VTK XML unstructured grids of lines: a small writer and reader for a lattice of bars.
//!
//! A lattice is written as a VTK XML `UnstructuredGrid` (file version 1.0): the nodes are the
//! points, the bars are `VTK_LINE` cells (cell type 3), and any number of named point-data and
//! cell-data arrays go with them. Every `DataArray` is stored inline with `format="binary"` and
//! `header_type="UInt64"`: the base64 encoding of one 8-byte little-endian byte count followed by
//! the raw little-endian values. ParaView and every VTK reader load it; it is about a third larger
//! than the raw data and several times smaller than ASCII.
//!
//! * [`write_vtu`] writes one `.vtu` snapshot (streamed through a buffer, fast for millions of
//!   bars); an array may be given as its values or as a function of the index
//!   ([`FieldData::Computed`]), written as it is computed, with no array of it held, or as
//!   values that a producer pushes in order ([`FieldData::Streamed`]: parts gathered from
//!   other processes block by block);
//! * [`read_vtu`] reads back what [`write_vtu`] writes (and the common ASCII / UInt32-header
//!   variants), with every value converted to `f64`;
//! * [`PvdWriter`] keeps a ParaView collection (`.pvd`) of snapshots over time, rewritten whole
//!   after each [`PvdWriter::add`] so the file is valid even if a run is cut short;
//! * [`read_pvd`] lists the `(time, file)` entries of a collection.
//!
//! Connectivity and offsets are written as `Int32` when every value fits, `Int64` otherwise. The
//! base64 is the `base64` crate's, the XML is read with `quick-xml`.
//! Every file is replaced whole or not at all ([`replace`]): a run killed while it writes a
//! snapshot leaves the previous state of the folder, not a truncated file.

#![forbid(unsafe_code)]

use std::fmt;
use std::io;
use std::path::PathBuf;

mod pvd;
mod read;
pub mod replace;
mod write;

pub use pvd::{read_pvd, PvdWriter};
pub use read::read_vtu;
pub use write::{write_vtu, write_vtu_of};

/// The values of one data array, borrowed from the caller.
#[derive(Debug, Clone, Copy)]
pub enum FieldData<'a> {
    /// One `Float64` per point or cell, computed as it is written: `Computed(n, f)` writes
    /// `f(0), …, f(n−1)`, with no array of them held (the same bytes as `F64` of those values).
    Computed(usize, Values<'a>),
    /// One `Float64` per point or cell.
    F64(&'a [f64]),
    /// One `Float32` per point or cell.
    F32(&'a [f32]),
    /// A 3-component `Float64` vector per point or cell.
    Vec3(&'a [[f64; 3]]),
    /// One `UInt8` per point or cell (e.g. a state code).
    U8(&'a [u8]),
    /// Values that arrive in order from a producer, `components` per tuple: `Float64`, or
    /// `UInt8` with `as_u8` (each value then a whole number 0–255). The same bytes as
    /// `F64`, `Vec3` or `U8` of those values, however the producer splits them.
    Streamed {
        tuples: usize,
        components: usize,
        as_u8: bool,
        produce: Producer<'a>,
    },
}

/// The producer of a [`FieldData::Streamed`] array: it calls `push` with consecutive slices of
/// the array's values, and returns the first error `push` gave (after it has produced the
/// rest, when producing is a collective that others wait on).
#[derive(Clone, Copy)]
pub struct Producer<'a>(pub &'a dyn Fn(Push<'_>) -> io::Result<()>);

/// The lines of a `.vtu` ([`write_vtu_of`]): given, or `count` lines whose point indices
/// (two a line, as `f64`, each a whole number) a producer pushes in order, so that the writer
/// need not hold them (parts gathered from other processes block by block).
#[derive(Clone, Copy, Debug)]
pub enum Lines<'a> {
    /// The lines, each a pair of point indices.
    Given(&'a [[u32; 2]]),
    /// `count` lines from `produce`.
    Streamed { count: usize, produce: Producer<'a> },
}

impl Lines<'_> {
    /// The number of lines.
    pub fn len(&self) -> usize {
        match self {
            Lines::Given(l) => l.len(),
            Lines::Streamed { count, .. } => *count,
        }
    }

    /// True when there is no line.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// What a [`Producer`] hands its values to.
pub type Push<'p> = &'p mut dyn FnMut(&[f64]) -> io::Result<()>;

impl fmt::Debug for Producer<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Producer(fn)")
    }
}

/// The function of a [`FieldData::Computed`] array: the value of tuple `i`.
#[derive(Clone, Copy)]
pub struct Values<'a>(pub &'a dyn Fn(usize) -> f64);

impl fmt::Debug for Values<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("Values(fn)")
    }
}

impl FieldData<'_> {
    /// Number of tuples (points or cells) the array holds.
    pub fn len(&self) -> usize {
        match self {
            FieldData::Computed(n, _) => *n,
            FieldData::F64(v) => v.len(),
            FieldData::F32(v) => v.len(),
            FieldData::Vec3(v) => v.len(),
            FieldData::U8(v) => v.len(),
            FieldData::Streamed { tuples, .. } => *tuples,
        }
    }

    /// True when the array holds no tuple.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    fn components(&self) -> usize {
        match self {
            FieldData::Vec3(_) => 3,
            FieldData::Streamed { components, .. } => *components,
            _ => 1,
        }
    }

    fn vtk_type(&self) -> &'static str {
        match self {
            FieldData::F64(_) | FieldData::Vec3(_) | FieldData::Computed(..) => "Float64",
            FieldData::F32(_) => "Float32",
            FieldData::U8(_) | FieldData::Streamed { as_u8: true, .. } => "UInt8",
            FieldData::Streamed { .. } => "Float64",
        }
    }
}

/// A named data array attached to the points or to the cells.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    pub name: &'a str,
    pub data: FieldData<'a>,
}

/// A data array read back from a file; `values` holds `components` values per tuple.
#[derive(Debug, Clone, PartialEq)]
pub struct OwnedField {
    pub name: String,
    pub components: usize,
    pub values: Vec<f64>,
}

impl OwnedField {
    /// Number of tuples (values / components).
    pub fn tuples(&self) -> usize {
        self.values.len().checked_div(self.components).unwrap_or(0)
    }
}

/// A lattice read from a `.vtu` file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VtuMesh {
    pub points: Vec<[f64; 3]>,
    pub lines: Vec<[u32; 2]>,
    pub point_fields: Vec<OwnedField>,
    pub cell_fields: Vec<OwnedField>,
}

impl VtuMesh {
    /// The point-data array of that name.
    pub fn point_field(&self, name: &str) -> Option<&OwnedField> {
        self.point_fields.iter().find(|f| f.name == name)
    }

    /// The cell-data array of that name.
    pub fn cell_field(&self, name: &str) -> Option<&OwnedField> {
        self.cell_fields.iter().find(|f| f.name == name)
    }
}

/// Why a VTK file could not be read: always names the file.
#[derive(Debug)]
pub enum VtkError {
    /// The file could not be opened or read.
    Io { path: PathBuf, source: io::Error },
    /// The file was read but its content is not what this reader understands.
    Format { path: PathBuf, message: String },
}

impl fmt::Display for VtkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            VtkError::Io { path, source } => {
                write!(f, "cannot read {}: {}", path.display(), source)
            }
            VtkError::Format { path, message } => {
                write!(
                    f,
                    "{} is not a readable VTK file: {}",
                    path.display(),
                    message
                )
            }
        }
    }
}

impl std::error::Error for VtkError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            VtkError::Io { source, .. } => Some(source),
            VtkError::Format { .. } => None,
        }
    }
}
