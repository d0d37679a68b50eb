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
//! Connectivity and offsets are written as `Int32` when every value fits, `Int64` otherwise.
//! Every file is replaced whole or not at all ([`replace`]): a run killed while it writes a
//! snapshot leaves the previous state of the folder, not a truncated file.

use std::fmt;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

pub mod replace;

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

// ---------------------------------------------------------------------------------------------
// base64

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Streams bytes as base64 into a writer, in blocks.
struct Base64Writer<'w, W: Write> {
    out: &'w mut W,
    pending: [u8; 3],
    npending: usize,
    buf: Vec<u8>,
}

const B64_BLOCK_IN: usize = 3 * 16 * 1024;

impl<'w, W: Write> Base64Writer<'w, W> {
    fn new(out: &'w mut W) -> Self {
        Base64Writer {
            out,
            pending: [0; 3],
            npending: 0,
            buf: Vec::with_capacity(B64_BLOCK_IN / 3 * 4 + 8),
        }
    }

    #[inline]
    fn encode3(buf: &mut Vec<u8>, a: u8, b: u8, c: u8) {
        let n = ((a as u32) << 16) | ((b as u32) << 8) | c as u32;
        buf.extend_from_slice(&[
            B64[(n >> 18) as usize & 63],
            B64[(n >> 12) as usize & 63],
            B64[(n >> 6) as usize & 63],
            B64[n as usize & 63],
        ]);
    }

    fn write(&mut self, mut data: &[u8]) -> io::Result<()> {
        // complete a pending triple first
        while self.npending > 0 && !data.is_empty() {
            self.pending[self.npending] = data[0];
            self.npending += 1;
            data = &data[1..];
            if self.npending == 3 {
                let [a, b, c] = self.pending;
                Self::encode3(&mut self.buf, a, b, c);
                self.npending = 0;
            }
        }
        let whole = data.len() / 3 * 3;
        for chunk in data[..whole].chunks(B64_BLOCK_IN) {
            for t in chunk.chunks_exact(3) {
                Self::encode3(&mut self.buf, t[0], t[1], t[2]);
            }
            if self.buf.len() >= B64_BLOCK_IN / 3 * 4 {
                self.out.write_all(&self.buf)?;
                self.buf.clear();
            }
        }
        for &b in &data[whole..] {
            self.pending[self.npending] = b;
            self.npending += 1;
        }
        Ok(())
    }

    fn finish(mut self) -> io::Result<()> {
        match self.npending {
            1 => {
                let n = (self.pending[0] as u32) << 16;
                self.buf.extend_from_slice(&[
                    B64[(n >> 18) as usize & 63],
                    B64[(n >> 12) as usize & 63],
                    b'=',
                    b'=',
                ]);
            }
            2 => {
                let n = ((self.pending[0] as u32) << 16) | ((self.pending[1] as u32) << 8);
                self.buf.extend_from_slice(&[
                    B64[(n >> 18) as usize & 63],
                    B64[(n >> 12) as usize & 63],
                    B64[(n >> 6) as usize & 63],
                    b'=',
                ]);
            }
            _ => {}
        }
        self.out.write_all(&self.buf)?;
        self.buf.clear();
        Ok(())
    }
}

fn b64_value(c: u8) -> Option<u8> {
    match c {
        b'A'..=b'Z' => Some(c - b'A'),
        b'a'..=b'z' => Some(c - b'a' + 26),
        b'0'..=b'9' => Some(c - b'0' + 52),
        b'+' => Some(62),
        b'/' => Some(63),
        _ => None,
    }
}

/// Decodes base64, skipping whitespace; stops at the first padding character.
fn base64_decode(text: &str) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(text.len() / 4 * 3);
    let mut acc: u32 = 0;
    let mut nbits = 0u32;
    for (i, &c) in text.as_bytes().iter().enumerate() {
        if c.is_ascii_whitespace() {
            continue;
        }
        if c == b'=' {
            // padding: VTK may concatenate several padded blocks (compressed files); reset.
            acc = 0;
            nbits = 0;
            continue;
        }
        let v = b64_value(c)
            .ok_or_else(|| format!("invalid base64 character {:?} at offset {}", c as char, i))?;
        acc = (acc << 6) | v as u32;
        nbits += 6;
        if nbits >= 8 {
            nbits -= 8;
            out.push((acc >> nbits) as u8);
            acc &= (1 << nbits) - 1;
        }
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// writer

fn xml_escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            _ => o.push(c),
        }
    }
    o
}

fn xml_unescape(s: &str) -> String {
    if !s.contains('&') {
        return s.to_string();
    }
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Writes the values produced by `fill` (called with a scratch buffer for each chunk of up to
/// `chunk` items) as one base64 binary payload, preceded by its UInt64 byte count.
fn write_payload<W: Write, T>(
    out: &mut W,
    items: &[T],
    bytes_per_item: usize,
    mut fill: impl FnMut(&mut Vec<u8>, &[T]),
) -> io::Result<()> {
    write_payload_of(out, items.len(), bytes_per_item, |b, range| {
        fill(b, &items[range])
    })
}

/// [`write_payload`] of `n` items that `fill` produces by index, a range of them at a time.
fn write_payload_of<W: Write>(
    out: &mut W,
    n: usize,
    bytes_per_item: usize,
    mut fill: impl FnMut(&mut Vec<u8>, std::ops::Range<usize>),
) -> io::Result<()> {
    let total = (n * bytes_per_item) as u64;
    let mut enc = Base64Writer::new(out);
    enc.write(&total.to_le_bytes())?;
    let chunk = (B64_BLOCK_IN / bytes_per_item.max(1)).max(1);
    let mut scratch = Vec::with_capacity(chunk * bytes_per_item);
    for start in (0..n).step_by(chunk) {
        scratch.clear();
        fill(&mut scratch, start..(start + chunk).min(n));
        enc.write(&scratch)?;
    }
    enc.finish()
}

fn begin_array<W: Write>(
    out: &mut W,
    vtk_type: &str,
    name: &str,
    components: usize,
) -> io::Result<()> {
    write!(
        out,
        "        <DataArray type=\"{}\" Name=\"{}\"",
        vtk_type,
        xml_escape(name)
    )?;
    if components != 1 {
        write!(out, " NumberOfComponents=\"{}\"", components)?;
    }
    write!(out, " format=\"binary\">\n          ")
}

fn end_array<W: Write>(out: &mut W) -> io::Result<()> {
    out.write_all(b"\n        </DataArray>\n")
}

fn write_f64s<W: Write>(out: &mut W, v: &[f64]) -> io::Result<()> {
    write_payload(out, v, 8, |b, p| {
        p.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()))
    })
}

fn write_vec3s<W: Write>(out: &mut W, v: &[[f64; 3]]) -> io::Result<()> {
    write_payload(out, v, 24, |b, p| {
        p.iter().for_each(|x| {
            b.extend_from_slice(&x[0].to_le_bytes());
            b.extend_from_slice(&x[1].to_le_bytes());
            b.extend_from_slice(&x[2].to_le_bytes());
        })
    })
}

fn write_field<W: Write>(out: &mut W, f: &Field) -> io::Result<()> {
    begin_array(out, f.data.vtk_type(), f.name, f.data.components())?;
    match f.data {
        FieldData::F64(v) => write_f64s(out, v)?,
        FieldData::Vec3(v) => write_vec3s(out, v)?,
        FieldData::F32(v) => write_payload(out, v, 4, |b, p| {
            p.iter().for_each(|x| b.extend_from_slice(&x.to_le_bytes()))
        })?,
        FieldData::U8(v) => write_payload(out, v, 1, |b, p| b.extend_from_slice(p))?,
        FieldData::Computed(n, Values(f)) => write_payload_of(out, n, 8, |b, range| {
            range.for_each(|i| b.extend_from_slice(&f(i).to_le_bytes()))
        })?,
        FieldData::Streamed {
            tuples,
            components,
            as_u8,
            produce,
        } => write_streamed(out, f.name, tuples * components, as_u8, produce)?,
    }
    end_array(out)
}

/// The payload of a [`FieldData::Streamed`] array of `n` values: its byte count, then each
/// value pushed, as `f64` or `u8`; an error if the producer pushes more or fewer than `n`.
fn write_streamed<W: Write>(
    out: &mut W,
    name: &str,
    n: usize,
    as_u8: bool,
    Producer(produce): Producer,
) -> io::Result<()> {
    let size = if as_u8 { 1 } else { 8 };
    let mut enc = Base64Writer::new(out);
    enc.write(&((n * size) as u64).to_le_bytes())?;
    let invalid = |what: String| io::Error::new(io::ErrorKind::InvalidData, what);
    let mut pushed = 0usize;
    let mut bytes = Vec::new();
    // the first error is kept here too, whatever the producer returns
    let mut failed: Option<io::Error> = None;
    let produced = produce(&mut |values: &[f64]| {
        pushed += values.len();
        let step = if failed.is_some() {
            Ok(())
        } else if pushed > n {
            Err(invalid(format!(
                "streamed field {name:?} has {pushed} values or more, expected {n}"
            )))
        } else if as_u8
            && values
                .iter()
                .any(|&v| !(0.0..=255.0).contains(&v) || v.fract() != 0.0)
        {
            Err(invalid(format!(
                "streamed field {name:?} of UInt8 has a value that is not a whole number 0-255"
            )))
        } else {
            bytes.clear();
            if as_u8 {
                bytes.extend(values.iter().map(|&v| v as u8));
            } else {
                (values.iter()).for_each(|v| bytes.extend_from_slice(&v.to_le_bytes()));
            }
            enc.write(&bytes)
        };
        match step {
            Err(e) if failed.is_none() => {
                let kept = io::Error::new(e.kind(), e.to_string());
                failed = Some(e);
                Err(kept)
            }
            _ => Ok(()),
        }
    });
    if let Some(e) = failed {
        return Err(e);
    }
    produced?;
    if pushed != n {
        return Err(invalid(format!(
            "streamed field {name:?} has only {pushed} values, expected {n}"
        )));
    }
    enc.finish()
}

fn check_len(what: &str, name: &str, got: usize, want: usize) -> io::Result<()> {
    if got != want {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} field {:?} has {} values, expected {}",
                what, name, got, want
            ),
        ));
    }
    Ok(())
}

/// Writes one .vtu file: points, lines (pairs of point indices), point data, cell data.
///
/// Each point field must have one tuple per point and each cell field one tuple per line;
/// a line must name existing points. Otherwise an `InvalidInput` error is returned and nothing
/// is written.
pub fn write_vtu(
    path: &Path,
    points: &[[f64; 3]],
    lines: &[[u32; 2]],
    point_fields: &[Field],
    cell_fields: &[Field],
) -> io::Result<()> {
    for f in point_fields {
        check_len("point", f.name, f.data.len(), points.len())?;
    }
    for f in cell_fields {
        check_len("cell", f.name, f.data.len(), lines.len())?;
    }
    if let Some(bad) = lines
        .iter()
        .find(|l| l[0] as usize >= points.len() || l[1] as usize >= points.len())
    {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "line {:?} names a point beyond the {} points",
                bad,
                points.len()
            ),
        ));
    }
    replace::replace_with(path, |w| {
        write_vtu_body(w, points, lines, point_fields, cell_fields)
    })
}

/// The XML of [`write_vtu`], checked arguments.
fn write_vtu_body(
    w: &mut BufWriter<File>,
    points: &[[f64; 3]],
    lines: &[[u32; 2]],
    point_fields: &[Field],
    cell_fields: &[Field],
) -> io::Result<()> {
    w.write_all(b"<?xml version=\"1.0\"?>\n")?;
    w.write_all(
        b"<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    )?;
    w.write_all(b"  <UnstructuredGrid>\n")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        points.len(),
        lines.len()
    )?;

    // point data
    let scalars = point_fields
        .iter()
        .find(|f| f.data.components() == 1)
        .map(|f| f.name);
    let vectors = point_fields
        .iter()
        .find(|f| f.data.components() == 3)
        .map(|f| f.name);
    write!(w, "      <PointData")?;
    if let Some(s) = scalars {
        write!(w, " Scalars=\"{}\"", xml_escape(s))?;
    }
    if let Some(v) = vectors {
        write!(w, " Vectors=\"{}\"", xml_escape(v))?;
    }
    w.write_all(b">\n")?;
    for f in point_fields {
        write_field(w, f)?;
    }
    w.write_all(b"      </PointData>\n")?;

    let scalars = cell_fields
        .iter()
        .find(|f| f.data.components() == 1)
        .map(|f| f.name);
    write!(w, "      <CellData")?;
    if let Some(s) = scalars {
        write!(w, " Scalars=\"{}\"", xml_escape(s))?;
    }
    w.write_all(b">\n")?;
    for f in cell_fields {
        write_field(w, f)?;
    }
    w.write_all(b"      </CellData>\n")?;

    // points
    w.write_all(b"      <Points>\n")?;
    begin_array(w, "Float64", "Points", 3)?;
    write_vec3s(w, points)?;
    end_array(w)?;
    w.write_all(b"      </Points>\n")?;

    // cells
    w.write_all(b"      <Cells>\n")?;
    let small =
        points.len() <= i32::MAX as usize && lines.len().saturating_mul(2) <= i32::MAX as usize;
    if small {
        begin_array(w, "Int32", "connectivity", 1)?;
        write_payload(w, lines, 8, |b, p| {
            p.iter().for_each(|l| {
                b.extend_from_slice(&(l[0] as i32).to_le_bytes());
                b.extend_from_slice(&(l[1] as i32).to_le_bytes());
            })
        })?;
        end_array(w)?;
        begin_array(w, "Int32", "offsets", 1)?;
        let mut k = 0i32;
        write_payload(w, lines, 4, |b, p| {
            for _ in p {
                k += 2;
                b.extend_from_slice(&k.to_le_bytes());
            }
        })?;
        end_array(w)?;
    } else {
        begin_array(w, "Int64", "connectivity", 1)?;
        write_payload(w, lines, 16, |b, p| {
            p.iter().for_each(|l| {
                b.extend_from_slice(&(l[0] as i64).to_le_bytes());
                b.extend_from_slice(&(l[1] as i64).to_le_bytes());
            })
        })?;
        end_array(w)?;
        begin_array(w, "Int64", "offsets", 1)?;
        let mut k = 0i64;
        write_payload(w, lines, 8, |b, p| {
            for _ in p {
                k += 2;
                b.extend_from_slice(&k.to_le_bytes());
            }
        })?;
        end_array(w)?;
    }
    begin_array(w, "UInt8", "types", 1)?;
    write_payload(w, lines, 1, |b, p| b.resize(p.len(), 3u8))?;
    end_array(w)?;
    w.write_all(b"      </Cells>\n")?;

    w.write_all(b"    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n")
}

// ---------------------------------------------------------------------------------------------
// a minimal XML scanner, enough for the files written here (and ordinary VTK XML files)

struct Tag<'a> {
    name: &'a str,
    attrs: Vec<(&'a str, String)>,
    closing: bool,
    self_closing: bool,
    /// byte offset just after the tag's `>`
    end: usize,
}

impl Tag<'_> {
    fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// Finds the next tag at or after `pos`, skipping comments, declarations and processing
/// instructions. Returns `Ok(None)` at the end of the text.
fn next_tag(text: &str, mut pos: usize) -> Result<Option<Tag<'_>>, String> {
    loop {
        let start = match text[pos..].find('<') {
            Some(i) => pos + i,
            None => return Ok(None),
        };
        if text[start..].starts_with("<!--") {
            let e = text[start..].find("-->").ok_or("unterminated comment")?;
            pos = start + e + 3;
            continue;
        }
        if text[start..].starts_with("<?") || text[start..].starts_with("<!") {
            let e = text[start..].find('>').ok_or("unterminated declaration")?;
            pos = start + e + 1;
            continue;
        }
        let end = start
            + text[start..]
                .find('>')
                .ok_or_else(|| format!("unterminated tag at byte {}", start))?;
        let mut inner = &text[start + 1..end];
        let closing = inner.starts_with('/');
        if closing {
            inner = &inner[1..];
        }
        let self_closing = inner.ends_with('/');
        if self_closing {
            inner = &inner[..inner.len() - 1];
        }
        let name_end = inner
            .find(|c: char| c.is_whitespace())
            .unwrap_or(inner.len());
        let name = &inner[..name_end];
        if name.is_empty() {
            return Err(format!("empty tag name at byte {}", start));
        }
        let mut attrs = Vec::new();
        let mut rest = &inner[name_end..];
        loop {
            rest = rest.trim_start();
            if rest.is_empty() {
                break;
            }
            let eq = rest
                .find('=')
                .ok_or_else(|| format!("malformed attribute in <{}> at byte {}", name, start))?;
            let key = rest[..eq].trim();
            let after = rest[eq + 1..].trim_start();
            let quote = after.chars().next().ok_or("attribute without value")?;
            if quote != '"' && quote != '\'' {
                return Err(format!("unquoted attribute {} in <{}>", key, name));
            }
            let close = after[1..]
                .find(quote)
                .ok_or_else(|| format!("unterminated attribute {} in <{}>", key, name))?;
            attrs.push((key, xml_unescape(&after[1..1 + close])));
            rest = &after[close + 2..];
        }
        return Ok(Some(Tag {
            name,
            attrs,
            closing,
            self_closing,
            end: end + 1,
        }));
    }
}

struct RawArray {
    name: String,
    vtk_type: String,
    components: usize,
    format: String,
    text_start: usize,
    text_end: usize,
}

fn decode_array(text: &str, a: &RawArray, header_u64: bool) -> Result<Vec<f64>, String> {
    let body = &text[a.text_start..a.text_end];
    let what = || format!("DataArray {:?}", a.name);
    match a.format.as_str() {
        "ascii" => body
            .split_ascii_whitespace()
            .map(|t| {
                t.parse::<f64>()
                    .map_err(|_| format!("{}: {:?} is not a number", what(), t))
            })
            .collect(),
        "binary" => {
            let bytes = base64_decode(body).map_err(|e| format!("{}: {}", what(), e))?;
            let hlen = if header_u64 { 8 } else { 4 };
            if bytes.len() < hlen {
                return Err(format!("{}: binary data shorter than its header", what()));
            }
            let count = if header_u64 {
                u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize
            } else {
                u32::from_le_bytes(bytes[..4].try_into().unwrap()) as usize
            };
            let data = &bytes[hlen..];
            if data.len() < count {
                return Err(format!(
                    "{}: header announces {} bytes but only {} are present (file cut short?)",
                    what(),
                    count,
                    data.len()
                ));
            }
            let data = &data[..count];
            let size = match a.vtk_type.as_str() {
                "Float64" | "Int64" | "UInt64" => 8,
                "Float32" | "Int32" | "UInt32" => 4,
                "Int16" | "UInt16" => 2,
                "Int8" | "UInt8" => 1,
                t => return Err(format!("{}: unsupported type {}", what(), t)),
            };
            if count % size != 0 {
                return Err(format!(
                    "{}: {} bytes is not a whole number of {} values",
                    what(),
                    count,
                    a.vtk_type
                ));
            }
            let v: Vec<f64> = match a.vtk_type.as_str() {
                "Float64" => data
                    .chunks_exact(8)
                    .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                    .collect(),
                "Int64" => data
                    .chunks_exact(8)
                    .map(|c| i64::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "UInt64" => data
                    .chunks_exact(8)
                    .map(|c| u64::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "Float32" => data
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "Int32" => data
                    .chunks_exact(4)
                    .map(|c| i32::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "UInt32" => data
                    .chunks_exact(4)
                    .map(|c| u32::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "Int16" => data
                    .chunks_exact(2)
                    .map(|c| i16::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "UInt16" => data
                    .chunks_exact(2)
                    .map(|c| u16::from_le_bytes(c.try_into().unwrap()) as f64)
                    .collect(),
                "Int8" => data.iter().map(|&c| c as i8 as f64).collect(),
                _ => data.iter().map(|&c| c as f64).collect(),
            };
            Ok(v)
        }
        f => Err(format!(
            "{}: format {:?} is not supported (only binary and ascii)",
            what(),
            f
        )),
    }
}

/// Reads a `.vtu` file of lines as [`write_vtu`] writes it.
///
/// Accepts inline `binary` (UInt64 or UInt32 header, uncompressed) and `ascii` arrays. Cells other
/// than lines are rejected. Every error names the file and what is wrong.
pub fn read_vtu(path: &Path) -> Result<VtuMesh, VtkError> {
    let fmt_err = |message: String| VtkError::Format {
        path: path.to_path_buf(),
        message,
    };
    let bytes = std::fs::read(path).map_err(|source| VtkError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8(bytes)
        .map_err(|_| fmt_err("not UTF-8 text (appended raw data is not supported)".into()))?;

    let mut pos = 0;
    let mut stack: Vec<String> = Vec::new();
    let mut saw_vtkfile = false;
    let mut header_u64 = false;
    let mut n_points: Option<usize> = None;
    let mut n_cells: Option<usize> = None;
    let mut arrays: Vec<(String, RawArray)> = Vec::new(); // (section, array)
    let mut open_array: Option<RawArray> = None;
    let mut closed = false;
    while let Some(tag) = next_tag(&text, pos).map_err(&fmt_err)? {
        pos = tag.end;
        if tag.closing {
            if tag.name == "DataArray" {
                if let Some(mut a) = open_array.take() {
                    a.text_end = text[..tag.end].rfind("</").unwrap_or(tag.end);
                    let section = stack
                        .get(stack.len().saturating_sub(2))
                        .cloned()
                        .unwrap_or_default();
                    arrays.push((section, a));
                }
            }
            match stack.pop() {
                Some(open) if open == tag.name => {}
                Some(open) => return Err(fmt_err(format!("</{}> closes <{}>", tag.name, open))),
                None => return Err(fmt_err(format!("unexpected </{}>", tag.name))),
            }
            if tag.name == "VTKFile" {
                closed = true;
            }
            continue;
        }
        match tag.name {
            "VTKFile" => {
                saw_vtkfile = true;
                if tag.attr("type") != Some("UnstructuredGrid") {
                    return Err(fmt_err(format!(
                        "VTKFile type is {:?}, expected \"UnstructuredGrid\"",
                        tag.attr("type").unwrap_or("")
                    )));
                }
                if let Some(bo) = tag.attr("byte_order") {
                    if bo != "LittleEndian" {
                        return Err(fmt_err(format!("byte_order {} is not supported", bo)));
                    }
                }
                if tag.attr("compressor").is_some() {
                    return Err(fmt_err("compressed data is not supported".into()));
                }
                header_u64 = tag.attr("header_type") == Some("UInt64");
            }
            "Piece" => {
                if n_points.is_some() {
                    return Err(fmt_err("more than one Piece is not supported".into()));
                }
                let num = |k: &str| -> Result<usize, VtkError> {
                    tag.attr(k)
                        .ok_or_else(|| fmt_err(format!("Piece has no {}", k)))?
                        .trim()
                        .parse::<usize>()
                        .map_err(|_| fmt_err(format!("Piece {} is not a count", k)))
                };
                n_points = Some(num("NumberOfPoints")?);
                n_cells = Some(num("NumberOfCells")?);
            }
            "DataArray" => {
                if tag.self_closing {
                    return Err(fmt_err("empty DataArray element".into()));
                }
                let components = match tag.attr("NumberOfComponents") {
                    Some(c) => c
                        .trim()
                        .parse()
                        .map_err(|_| fmt_err(format!("bad NumberOfComponents {:?}", c)))?,
                    None => 1,
                };
                open_array = Some(RawArray {
                    name: tag.attr("Name").unwrap_or("").to_string(),
                    vtk_type: tag
                        .attr("type")
                        .ok_or_else(|| fmt_err("DataArray without type".into()))?
                        .to_string(),
                    components,
                    format: tag.attr("format").unwrap_or("ascii").to_string(),
                    text_start: tag.end,
                    text_end: tag.end,
                });
            }
            "AppendedData" => return Err(fmt_err("appended data is not supported".into())),
            _ => {}
        }
        if !tag.self_closing {
            stack.push(tag.name.to_string());
        }
    }
    if !saw_vtkfile {
        return Err(fmt_err("no <VTKFile> element".into()));
    }
    if !closed {
        return Err(fmt_err("file ends before </VTKFile> (cut short?)".into()));
    }
    let n_points = n_points.ok_or_else(|| fmt_err("no <Piece> element".into()))?;
    let n_cells = n_cells.unwrap_or(0);

    let mut mesh = VtuMesh::default();
    let mut connectivity: Option<Vec<f64>> = None;
    let mut offsets: Option<Vec<f64>> = None;
    let mut types: Option<Vec<f64>> = None;
    for (section, a) in &arrays {
        let values = decode_array(&text, a, header_u64).map_err(&fmt_err)?;
        let count_ok = |n: usize| -> Result<(), VtkError> {
            if values.len() != n * a.components {
                return Err(fmt_err(format!(
                    "{} array {:?} has {} values, expected {} ({} tuples of {})",
                    section,
                    a.name,
                    values.len(),
                    n * a.components,
                    n,
                    a.components
                )));
            }
            Ok(())
        };
        match section.as_str() {
            "Points" => {
                if a.components != 3 {
                    return Err(fmt_err("Points must have 3 components".into()));
                }
                count_ok(n_points)?;
                mesh.points = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            }
            "Cells" => match a.name.as_str() {
                "connectivity" => connectivity = Some(values),
                "offsets" => {
                    count_ok(n_cells)?;
                    offsets = Some(values)
                }
                "types" => {
                    count_ok(n_cells)?;
                    types = Some(values)
                }
                _ => {}
            },
            "PointData" => {
                count_ok(n_points)?;
                mesh.point_fields.push(OwnedField {
                    name: a.name.clone(),
                    components: a.components,
                    values,
                });
            }
            "CellData" => {
                count_ok(n_cells)?;
                mesh.cell_fields.push(OwnedField {
                    name: a.name.clone(),
                    components: a.components,
                    values,
                });
            }
            _ => {}
        }
    }
    if mesh.points.len() != n_points {
        return Err(fmt_err("no Points array".into()));
    }
    if n_cells > 0 {
        let conn = connectivity.ok_or_else(|| fmt_err("Cells has no connectivity array".into()))?;
        let offs = offsets.ok_or_else(|| fmt_err("Cells has no offsets array".into()))?;
        if let Some(types) = types {
            if let Some(i) = types.iter().position(|&t| t != 3.0) {
                return Err(fmt_err(format!(
                    "cell {} has VTK type {}, only lines (3) are supported",
                    i, types[i]
                )));
            }
        }
        let mut prev = 0usize;
        mesh.lines.reserve(n_cells);
        for (i, &o) in offs.iter().enumerate() {
            let o = o as usize;
            if o != prev + 2 || o > conn.len() {
                return Err(fmt_err(format!("cell {} is not a line of two points", i)));
            }
            let (a, b) = (conn[prev], conn[prev + 1]);
            if a < 0.0 || b < 0.0 || a as usize >= n_points || b as usize >= n_points {
                return Err(fmt_err(format!(
                    "cell {} names a point beyond the {} points",
                    i, n_points
                )));
            }
            mesh.lines.push([a as u32, b as u32]);
            prev = o;
        }
    }
    Ok(mesh)
}

// ---------------------------------------------------------------------------------------------
// PVD collections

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
    let mut pos = 0;
    let mut saw_collection = false;
    let mut out = Vec::new();
    while let Some(tag) = next_tag(&text, pos).map_err(&fmt_err)? {
        pos = tag.end;
        if tag.closing {
            continue;
        }
        match tag.name {
            "VTKFile" if tag.attr("type") != Some("Collection") => {
                return Err(fmt_err(format!(
                    "VTKFile type is {:?}, expected \"Collection\"",
                    tag.attr("type").unwrap_or("")
                )));
            }
            "Collection" => saw_collection = true,
            "DataSet" => {
                let file = tag
                    .attr("file")
                    .ok_or_else(|| fmt_err("DataSet without file".into()))?;
                let t = match tag.attr("timestep") {
                    Some(t) => t
                        .trim()
                        .parse::<f64>()
                        .map_err(|_| fmt_err(format!("timestep {:?} is not a number", t)))?,
                    None => out.len() as f64,
                };
                out.push((t, file.to_string()));
            }
            _ => {}
        }
    }
    if !saw_collection {
        return Err(fmt_err("no <Collection> element".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trip_all_lengths() {
        for n in 0..40usize {
            let data: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
            let mut out = Vec::new();
            let mut enc = Base64Writer::new(&mut out);
            // feed in odd pieces to exercise the pending bytes
            for piece in data.chunks(5) {
                enc.write(piece).unwrap();
            }
            enc.finish().unwrap();
            assert_eq!(out.len(), n.div_ceil(3) * 4);
            let back = base64_decode(std::str::from_utf8(&out).unwrap()).unwrap();
            assert_eq!(back, data);
        }
        // a known value
        let mut out = Vec::new();
        let mut enc = Base64Writer::new(&mut out);
        enc.write(b"Man is").unwrap();
        enc.finish().unwrap();
        assert_eq!(out, b"TWFuIGlz");
    }
}
