//! The reader of `.vtu` files ([`read_vtu`]): the XML through `quick-xml`, each data array
//! decoded from inline base64 (a UInt64 or UInt32 byte count, then the values) or ASCII into
//! `f64`, and the lattice assembled from the points, the lines' connectivity and offsets, and the
//! point and cell data.

use std::path::Path;

use base64::alphabet;
use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
use base64::Engine;
use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

use crate::{OwnedField, VtkError, VtuMesh};

/// The standard base64 alphabet, padded or not.
const BASE64: GeneralPurpose = GeneralPurpose::new(
    &alphabet::STANDARD,
    GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
);

/// An element's name and its attributes, unescaped.
pub(crate) struct Tag {
    pub(crate) name: String,
    attrs: Vec<(String, String)>,
}

impl Tag {
    pub(crate) fn of(e: &BytesStart) -> Result<Tag, String> {
        let name = e.name().as_ref().to_string();
        let mut attrs = Vec::new();
        for a in e.attributes() {
            let a = a.map_err(|err| format!("malformed attribute in <{name}>: {err}"))?;
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|err| format!("attribute of <{name}>: {err}"))?;
            attrs.push((a.key.as_ref().to_string(), value.into_owned()));
        }
        Ok(Tag { name, attrs })
    }

    pub(crate) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// The next event of `reader`, a syntax error named with its byte offset.
pub(crate) fn next_event<'t>(reader: &mut Reader<&'t [u8]>) -> Result<Event<'t>, String> {
    reader
        .read_event()
        .map_err(|e| format!("{e} at byte {}", reader.error_position()))
}

/// One data array as found: its section (`Points`, `Cells`, `PointData`, `CellData`), name,
/// type, components, format and text.
struct RawArray {
    section: String,
    name: String,
    vtk_type: String,
    components: usize,
    format: String,
    text: String,
}

impl RawArray {
    /// The array a `<DataArray>` opens, in `section`.
    fn open(tag: &Tag, section: &str) -> Result<RawArray, String> {
        let components = match tag.attr("NumberOfComponents") {
            Some(c) => c
                .trim()
                .parse()
                .map_err(|_| format!("bad NumberOfComponents {c:?}"))?,
            None => 1,
        };
        Ok(RawArray {
            section: section.to_string(),
            name: tag.attr("Name").unwrap_or("").to_string(),
            vtk_type: tag
                .attr("type")
                .ok_or("DataArray without type")?
                .to_string(),
            components,
            format: tag.attr("format").unwrap_or("ascii").to_string(),
            text: String::new(),
        })
    }

    /// The values as `f64`.
    fn decode(&self, header_u64: bool) -> Result<Vec<f64>, String> {
        let what = || format!("DataArray {:?}", self.name);
        match self.format.as_str() {
            "ascii" => self
                .text
                .split_ascii_whitespace()
                .map(|t| {
                    t.parse::<f64>()
                        .map_err(|_| format!("{}: {:?} is not a number", what(), t))
                })
                .collect(),
            "binary" => {
                let bytes = decode_base64(&self.text).map_err(|e| format!("{}: {e}", what()))?;
                let data = payload(&bytes, header_u64).map_err(|e| format!("{}: {e}", what()))?;
                values_of(data, &self.vtk_type).map_err(|e| format!("{}: {e}", what()))
            }
            f => Err(format!(
                "{}: format {f:?} is not supported (only binary and ascii)",
                what()
            )),
        }
    }
}

/// Decodes base64 text, skipping whitespace. A run of padding ends one block and another may
/// follow: writers that encode a header and its data apart (VTK's own) give two.
pub(crate) fn decode_base64(text: &str) -> Result<Vec<u8>, String> {
    let valid = |c: char| c.is_ascii_whitespace() || c.is_ascii_alphanumeric() || "+/=".contains(c);
    if let Some((i, c)) = text.char_indices().find(|&(_, c)| !valid(c)) {
        return Err(format!("invalid base64 character {c:?} at offset {i}"));
    }
    let clean: Vec<u8> = text.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let mut out = Vec::with_capacity(clean.len() / 4 * 3);
    let mut start = 0;
    while start < clean.len() {
        let pad = clean[start..]
            .iter()
            .position(|&c| c == b'=')
            .map_or(clean.len(), |i| start + i);
        let end = pad + clean[pad..].iter().take_while(|&&c| c == b'=').count();
        BASE64
            .decode_vec(&clean[start..end], &mut out)
            .map_err(|e| format!("invalid base64: {e}"))?;
        start = end;
    }
    Ok(out)
}

/// The bytes a binary array's header announces, after the header (UInt64 or UInt32).
fn payload(bytes: &[u8], header_u64: bool) -> Result<&[u8], String> {
    let hlen = if header_u64 { 8 } else { 4 };
    let Some((head, data)) = bytes.split_at_checked(hlen) else {
        return Err("binary data shorter than its header".into());
    };
    let count = if header_u64 {
        u64::from_le_bytes(head.try_into().expect("8 bytes")) as usize
    } else {
        u32::from_le_bytes(head.try_into().expect("4 bytes")) as usize
    };
    if data.len() < count {
        return Err(format!(
            "header announces {count} bytes but only {} are present (file cut short?)",
            data.len()
        ));
    }
    Ok(&data[..count])
}

/// Little-endian values of a VTK type as `f64`.
fn values_of(data: &[u8], vtk_type: &str) -> Result<Vec<f64>, String> {
    fn each<const N: usize>(data: &[u8], f: impl Fn([u8; N]) -> f64) -> Vec<f64> {
        data.chunks_exact(N)
            .map(|c| f(c.try_into().expect("N bytes")))
            .collect()
    }
    let size = match vtk_type {
        "Float64" | "Int64" | "UInt64" => 8,
        "Float32" | "Int32" | "UInt32" => 4,
        "Int16" | "UInt16" => 2,
        "Int8" | "UInt8" => 1,
        t => return Err(format!("unsupported type {t}")),
    };
    if !data.len().is_multiple_of(size) {
        return Err(format!(
            "{} bytes is not a whole number of {vtk_type} values",
            data.len()
        ));
    }
    Ok(match vtk_type {
        "Float64" => each(data, f64::from_le_bytes),
        "Int64" => each(data, |b| i64::from_le_bytes(b) as f64),
        "UInt64" => each(data, |b| u64::from_le_bytes(b) as f64),
        "Float32" => each(data, |b| f32::from_le_bytes(b) as f64),
        "Int32" => each(data, |b| i32::from_le_bytes(b) as f64),
        "UInt32" => each(data, |b| u32::from_le_bytes(b) as f64),
        "Int16" => each(data, |b| i16::from_le_bytes(b) as f64),
        "UInt16" => each(data, |b| u16::from_le_bytes(b) as f64),
        "Int8" => data.iter().map(|&c| c as i8 as f64).collect(),
        _ => data.iter().map(|&c| c as f64).collect(),
    })
}

/// What the XML of a `.vtu` holds: the header type, the piece's counts and its arrays.
struct Scan {
    header_u64: bool,
    n_points: usize,
    n_cells: usize,
    arrays: Vec<RawArray>,
}

/// What an opening tag of a `.vtu` says, into `scan`; `counts` the piece's, once one is read.
fn open_element(
    tag: &Tag,
    scan: &mut Scan,
    counts: &mut Option<(usize, usize)>,
) -> Result<(), String> {
    match tag.name.as_str() {
        "VTKFile" => {
            if tag.attr("type") != Some("UnstructuredGrid") {
                return Err(format!(
                    "VTKFile type is {:?}, expected \"UnstructuredGrid\"",
                    tag.attr("type").unwrap_or("")
                ));
            }
            if let Some(bo) = tag.attr("byte_order") {
                if bo != "LittleEndian" {
                    return Err(format!("byte_order {bo} is not supported"));
                }
            }
            if tag.attr("compressor").is_some() {
                return Err("compressed data is not supported".into());
            }
            scan.header_u64 = tag.attr("header_type") == Some("UInt64");
        }
        "Piece" => {
            if counts.is_some() {
                return Err("more than one Piece is not supported".into());
            }
            let num = |k: &str| -> Result<usize, String> {
                tag.attr(k)
                    .ok_or_else(|| format!("Piece has no {k}"))?
                    .trim()
                    .parse::<usize>()
                    .map_err(|_| format!("Piece {k} is not a count"))
            };
            *counts = Some((num("NumberOfPoints")?, num("NumberOfCells")?));
        }
        "AppendedData" => return Err("appended data is not supported".into()),
        _ => {}
    }
    Ok(())
}

/// Reads the XML of a `.vtu`: its header, its one piece and its arrays with their text.
fn scan(text: &str) -> Result<Scan, String> {
    let mut reader = Reader::from_str(text);
    let mut scan = Scan {
        header_u64: false,
        n_points: 0,
        n_cells: 0,
        arrays: Vec::new(),
    };
    let (mut counts, mut saw_vtkfile, mut closed) = (None, false, false);
    let mut stack: Vec<String> = Vec::new();
    let mut open_array: Option<RawArray> = None;
    loop {
        match next_event(&mut reader)? {
            Event::Start(e) => {
                let tag = Tag::of(&e)?;
                saw_vtkfile |= tag.name == "VTKFile";
                open_element(&tag, &mut scan, &mut counts)?;
                if tag.name == "DataArray" {
                    let section = stack.last().map_or("", |s| s.as_str());
                    open_array = Some(RawArray::open(&tag, section)?);
                }
                stack.push(tag.name);
            }
            Event::Empty(e) => {
                let tag = Tag::of(&e)?;
                saw_vtkfile |= tag.name == "VTKFile";
                if tag.name == "DataArray" {
                    return Err("empty DataArray element".into());
                }
                open_element(&tag, &mut scan, &mut counts)?;
            }
            // an array's own text, not that of elements inside it (VTK's information keys)
            Event::Text(t) if stack.last().is_some_and(|s| s == "DataArray") => {
                if let Some(a) = open_array.as_mut() {
                    a.text.push_str(&t.xml10_content());
                }
            }
            Event::GeneralRef(_) | Event::CData(_) if open_array.is_some() => {
                return Err("an entity or CDATA inside a DataArray is not supported".into());
            }
            Event::End(_) => {
                let name = stack.pop().unwrap_or_default();
                if name == "DataArray" {
                    scan.arrays.extend(open_array.take());
                }
                closed |= name == "VTKFile";
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if !saw_vtkfile {
        return Err("no <VTKFile> element".into());
    }
    if !closed {
        return Err("file ends before </VTKFile> (cut short?)".into());
    }
    let (n_points, n_cells) = counts.ok_or("no <Piece> element")?;
    (scan.n_points, scan.n_cells) = (n_points, n_cells);
    Ok(scan)
}

/// The lines of `connectivity` and `offsets` (each cell a line of two of the `n_points`
/// points; `types`, if given, all VTK_LINE).
fn lines_of(
    connectivity: Option<Vec<f64>>,
    offsets: Option<Vec<f64>>,
    types: Option<Vec<f64>>,
    n_points: usize,
) -> Result<Vec<[u32; 2]>, String> {
    let conn = connectivity.ok_or("Cells has no connectivity array")?;
    let offs = offsets.ok_or("Cells has no offsets array")?;
    if let Some(types) = types {
        if let Some(i) = types.iter().position(|&t| t != 3.0) {
            return Err(format!(
                "cell {i} has VTK type {}, only lines (3) are supported",
                types[i]
            ));
        }
    }
    let mut prev = 0usize;
    let mut lines = Vec::with_capacity(offs.len());
    for (i, &o) in offs.iter().enumerate() {
        let o = o as usize;
        if o != prev + 2 || o > conn.len() {
            return Err(format!("cell {i} is not a line of two points"));
        }
        let (a, b) = (conn[prev], conn[prev + 1]);
        if a < 0.0 || b < 0.0 || a as usize >= n_points || b as usize >= n_points {
            return Err(format!(
                "cell {i} names a point beyond the {n_points} points"
            ));
        }
        lines.push([a as u32, b as u32]);
        prev = o;
    }
    Ok(lines)
}

/// The lattice of a scanned `.vtu`.
fn assemble(scan: Scan) -> Result<VtuMesh, String> {
    let (n_points, n_cells) = (scan.n_points, scan.n_cells);
    let mut mesh = VtuMesh::default();
    let (mut connectivity, mut offsets, mut types) = (None, None, None);
    for a in &scan.arrays {
        let values = a.decode(scan.header_u64)?;
        let count_ok = |n: usize| -> Result<(), String> {
            if values.len() != n * a.components {
                return Err(format!(
                    "{} array {:?} has {} values, expected {} ({n} tuples of {})",
                    a.section,
                    a.name,
                    values.len(),
                    n * a.components,
                    a.components
                ));
            }
            Ok(())
        };
        let field = |values| OwnedField {
            name: a.name.clone(),
            components: a.components,
            values,
        };
        match (a.section.as_str(), a.name.as_str()) {
            ("Points", _) => {
                if a.components != 3 {
                    return Err("Points must have 3 components".into());
                }
                count_ok(n_points)?;
                mesh.points = values.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            }
            ("Cells", "connectivity") => connectivity = Some(values),
            ("Cells", "offsets") => {
                count_ok(n_cells)?;
                offsets = Some(values)
            }
            ("Cells", "types") => {
                count_ok(n_cells)?;
                types = Some(values)
            }
            ("PointData", _) => {
                count_ok(n_points)?;
                mesh.point_fields.push(field(values));
            }
            ("CellData", _) => {
                count_ok(n_cells)?;
                mesh.cell_fields.push(field(values));
            }
            _ => {}
        }
    }
    if mesh.points.len() != n_points {
        return Err("no Points array".into());
    }
    if n_cells > 0 {
        mesh.lines = lines_of(connectivity, offsets, types, n_points)?;
    }
    Ok(mesh)
}

/// Reads a `.vtu` file of lines as [`write_vtu`](crate::write_vtu) writes it.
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
    scan(&text).and_then(assemble).map_err(fmt_err)
}

#[cfg(test)]
mod tests {
    use super::{assemble, decode_base64, scan};

    /// A line of two points in ASCII, with `inside` in its Points array.
    fn ascii_vtu(inside: &str) -> String {
        format!(
            r#"<VTKFile type="UnstructuredGrid"><UnstructuredGrid>
<Piece NumberOfPoints="2" NumberOfCells="1">
<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">
0 0 0 1 0 0 {inside}</DataArray></Points>
<Cells><DataArray type="Int32" Name="connectivity" format="ascii">0 1</DataArray>
<DataArray type="Int32" Name="offsets" format="ascii">2</DataArray></Cells>
</Piece></UnstructuredGrid></VTKFile>"#
        )
    }

    #[test]
    fn an_information_key_inside_an_array_is_not_read_as_its_values() {
        let key =
            "<InformationKey name=\"L2_NORM_RANGE\"><Value index=\"0\">9</Value></InformationKey>";
        let mesh = scan(&ascii_vtu(key)).and_then(assemble).unwrap();
        assert_eq!(mesh.points, vec![[0.0; 3], [1.0, 0.0, 0.0]]);
        assert_eq!(mesh.lines, vec![[0, 1]]);
    }

    #[test]
    fn an_entity_inside_an_array_is_refused() {
        let e = scan(&ascii_vtu("&#50;")).map(|_| ()).unwrap_err();
        assert!(e.contains("entity"), "{e}");
    }

    #[test]
    fn base64_blocks_decode_with_whitespace_and_padding_between_them() {
        // RFC 4648 §10: "Man is" <-> "TWFuIGlz"; "ab" <-> "YWI=", "cd" <-> "Y2Q="
        assert_eq!(decode_base64("TWFu\n  IGlz").unwrap(), b"Man is");
        assert_eq!(decode_base64("YWI=Y2Q=").unwrap(), b"abcd");
        assert_eq!(decode_base64("YQ==").unwrap(), b"a");
        assert_eq!(
            decode_base64("YW\n#=").unwrap_err(),
            "invalid base64 character '#' at offset 3"
        );
    }
}
