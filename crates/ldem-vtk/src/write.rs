//! The writer of `.vtu` snapshots ([`write_vtu`]): the XML of an unstructured grid of lines,
//! each data array inline as the base64 (the `base64` crate's standard alphabet, padded) of one
//! UInt64 byte count and the little-endian values, streamed through a buffer a block at a time.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use base64::engine::general_purpose::STANDARD;
use base64::write::EncoderWriter;

use crate::{replace, Field, FieldData, Lines, Producer, Values};

/// Input bytes of a data array encoded per block (a multiple of 3, so that every block but the
/// last encodes whole).
const BLOCK_BYTES: usize = 3 * 16 * 1024;

/// `s` with the five XML special characters escaped, for an attribute value.
pub(crate) fn xml_escape(s: &str) -> String {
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
    let mut enc = EncoderWriter::new(out, &STANDARD);
    enc.write_all(&total.to_le_bytes())?;
    let chunk = (BLOCK_BYTES / bytes_per_item.max(1)).max(1);
    let mut scratch = Vec::with_capacity(chunk * bytes_per_item);
    for start in (0..n).step_by(chunk) {
        scratch.clear();
        fill(&mut scratch, start..(start + chunk).min(n));
        enc.write_all(&scratch)?;
    }
    enc.finish().map(|_| ())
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
        } => {
            let encoding = if as_u8 { Encoding::U8 } else { Encoding::F64 };
            write_streamed(out, f.name, tuples * components, encoding, produce)?
        }
    }
    end_array(out)
}

/// How the values of a streamed array are stored: `Float64`, `UInt8` (each a whole number
/// 0–255), or the connectivity's integers of 4 or 8 bytes (each a whole number below the
/// number of points).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    F64,
    U8,
    Int { bytes: usize, points: usize },
}

impl Encoding {
    fn size(self) -> usize {
        match self {
            Encoding::F64 => 8,
            Encoding::U8 => 1,
            Encoding::Int { bytes, .. } => bytes,
        }
    }

    /// Appends the bytes of `values`, or says why one cannot be stored so.
    fn put(self, values: &[f64], bytes: &mut Vec<u8>) -> Result<(), &'static str> {
        let whole_below = |top: f64| {
            values
                .iter()
                .all(|&v| (0.0..top).contains(&v) && v.fract() == 0.0)
        };
        match self {
            Encoding::F64 => values
                .iter()
                .for_each(|v| bytes.extend_from_slice(&v.to_le_bytes())),
            Encoding::U8 if whole_below(256.0) => bytes.extend(values.iter().map(|&v| v as u8)),
            Encoding::U8 => return Err("of UInt8 has a value that is not a whole number 0-255"),
            Encoding::Int {
                bytes: size,
                points,
            } if whole_below(points as f64) => {
                values.iter().for_each(|&v| put_int(bytes, size, v as i64))
            }
            Encoding::Int { .. } => return Err("names a point beyond the points"),
        }
        Ok(())
    }
}

/// The payload of a streamed array of `n` values ([`FieldData::Streamed`], or streamed
/// lines' connectivity): its byte count, then each value pushed, stored as `encoding` says;
/// an error if the producer pushes more or fewer than `n`, or a value `encoding` cannot store.
fn write_streamed<W: Write>(
    out: &mut W,
    name: &str,
    n: usize,
    encoding: Encoding,
    Producer(produce): Producer,
) -> io::Result<()> {
    let mut enc = EncoderWriter::new(out, &STANDARD);
    enc.write_all(&((n * encoding.size()) as u64).to_le_bytes())?;
    let invalid = |what: String| io::Error::new(io::ErrorKind::InvalidData, what);
    let mut pushed = 0usize;
    let mut bytes = Vec::new();
    // the first error is kept here too, whatever the producer returns
    let mut failed: Option<io::Error> = None;
    let produced = produce(&mut |values: &[f64]| {
        pushed += values.len();
        bytes.clear();
        let step = if failed.is_some() {
            Ok(())
        } else if pushed > n {
            Err(invalid(format!(
                "streamed field {name:?} has {pushed} values or more, expected {n}"
            )))
        } else {
            match encoding.put(values, &mut bytes) {
                Ok(()) => enc.write_all(&bytes),
                Err(why) => Err(invalid(format!("streamed field {name:?} {why}"))),
            }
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
    enc.finish().map(|_| ())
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
    write_vtu_of(path, points, Lines::Given(lines), point_fields, cell_fields)
}

/// [`write_vtu`] of lines given or streamed ([`Lines`]): the same bytes for the same lines.
/// Streamed lines that name a point beyond the points are an `InvalidData` error, and nothing
/// is written.
pub fn write_vtu_of(
    path: &Path,
    points: &[[f64; 3]],
    lines: Lines,
    point_fields: &[Field],
    cell_fields: &[Field],
) -> io::Result<()> {
    for f in point_fields {
        check_len("point", f.name, f.data.len(), points.len())?;
    }
    for f in cell_fields {
        check_len("cell", f.name, f.data.len(), lines.len())?;
    }
    let given = match lines {
        Lines::Given(given) => given,
        Lines::Streamed { .. } => &[],
    };
    if let Some(bad) = given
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
    lines: Lines,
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

    write_data_section(w, "PointData", point_fields, true)?;
    write_data_section(w, "CellData", cell_fields, false)?;

    // points
    w.write_all(b"      <Points>\n")?;
    begin_array(w, "Float64", "Points", 3)?;
    write_vec3s(w, points)?;
    end_array(w)?;
    w.write_all(b"      </Points>\n")?;

    // cells
    w.write_all(b"      <Cells>\n")?;
    let n = lines.len();
    let small = points.len() <= i32::MAX as usize && n.saturating_mul(2) <= i32::MAX as usize;
    let (int_type, size) = if small { ("Int32", 4) } else { ("Int64", 8) };
    begin_array(w, int_type, "connectivity", 1)?;
    match lines {
        Lines::Given(lines) => write_payload(w, lines, 2 * size, |b, p| {
            for l in p {
                put_int(b, size, l[0] as i64);
                put_int(b, size, l[1] as i64);
            }
        })?,
        Lines::Streamed { produce, .. } => {
            let points = points.len();
            let encoding = Encoding::Int {
                bytes: size,
                points,
            };
            write_streamed(w, "connectivity", 2 * n, encoding, produce)?
        }
    }
    end_array(w)?;
    begin_array(w, int_type, "offsets", 1)?;
    write_payload_of(w, n, size, |b, range| {
        range.for_each(|i| put_int(b, size, 2 * (i as i64 + 1)))
    })?;
    end_array(w)?;
    begin_array(w, "UInt8", "types", 1)?;
    write_payload_of(w, n, 1, |b, range| b.resize(range.len(), 3u8))?;
    end_array(w)?;
    w.write_all(b"      </Cells>\n")?;

    w.write_all(b"    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n")
}

/// Appends `v` as a little-endian integer of `size` (4 or 8) bytes.
fn put_int(b: &mut Vec<u8>, size: usize, v: i64) {
    if size == 4 {
        b.extend_from_slice(&(v as i32).to_le_bytes());
    } else {
        b.extend_from_slice(&v.to_le_bytes());
    }
}

/// A `<PointData>` or `<CellData>` element and its arrays, naming its first scalar array
/// (and, with `vectors`, its first 3-component one) as the active ones.
fn write_data_section<W: Write>(
    w: &mut W,
    tag: &str,
    fields: &[Field],
    vectors: bool,
) -> io::Result<()> {
    let first = |components| {
        fields
            .iter()
            .find(|f| f.data.components() == components)
            .map(|f| f.name)
    };
    write!(w, "      <{tag}")?;
    if let Some(s) = first(1) {
        write!(w, " Scalars=\"{}\"", xml_escape(s))?;
    }
    if let Some(v) = first(3).filter(|_| vectors) {
        write!(w, " Vectors=\"{}\"", xml_escape(v))?;
    }
    w.write_all(b">\n")?;
    for f in fields {
        write_field(w, f)?;
    }
    writeln!(w, "      </{tag}>")
}

#[cfg(test)]
mod tests {
    use super::{write_payload, BLOCK_BYTES};
    use crate::read::decode_base64;

    #[test]
    fn a_payload_is_its_byte_count_and_its_bytes_in_base64() {
        // the count (8 bytes, little-endian) and "Man is" as Python's base64.b64encode gives them
        let mut out = Vec::new();
        write_payload(&mut out, b"Man is", 1, |b, p| b.extend_from_slice(p)).unwrap();
        assert_eq!(out, b"BgAAAAAAAABNYW4gaXM=");
        // every length of a last group of three, and payloads of several blocks, read back
        let b = BLOCK_BYTES;
        for n in (0..40usize).chain([b - 1, b, b + 1, 2 * b + 2]) {
            let data: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
            let mut out = Vec::new();
            write_payload(&mut out, &data, 1, |b, p| b.extend_from_slice(p)).unwrap();
            assert_eq!(out.len(), (8 + n).div_ceil(3) * 4);
            let back = decode_base64(std::str::from_utf8(&out).unwrap()).unwrap();
            assert_eq!(back[..8], (n as u64).to_le_bytes());
            assert_eq!(back[8..], data[..]);
        }
    }
}
