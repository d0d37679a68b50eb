//! Round trips of `.vtu` and `.pvd` files through the writer and the reader, and the errors on
//! files that are not what the reader understands.

mod support;

use ldem_vtk::*;
use std::time::Instant;
use support::{temp_dir, write_snapshot};

/// A 2×2×1 module box: 4 corner nodes at z=0, 4 at z=1 and bars between them.
fn small_lattice() -> (Vec<[f64; 3]>, Vec<[u32; 2]>) {
    let mut pts = Vec::new();
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..2 {
                pts.push([
                    i as f64 * 0.01,
                    j as f64 * 0.01 + 1e-17,
                    k as f64 * 0.01 - 3.5e-9,
                ]);
            }
        }
    }
    let mut lines = Vec::new();
    for a in 0..8u32 {
        for b in a + 1..8u32 {
            lines.push([a, b]);
        }
    }
    (pts, lines)
}

#[test]
fn vtu_round_trip_keeps_exact_values_names_and_counts() {
    let dir = temp_dir("vtu");
    let (pts, lines) = small_lattice();
    let disp: Vec<[f64; 3]> = (0..pts.len())
        .map(|i| [i as f64 * 1e-6, -(i as f64) * 2e-7, std::f64::consts::PI])
        .collect();
    let mass: Vec<f32> = (0..pts.len()).map(|i| 0.5 + i as f32 * 0.25).collect();
    let state: Vec<u8> = (0..lines.len()).map(|i| (i % 3) as u8).collect();
    let damage: Vec<f64> = (0..lines.len())
        .map(|i| i as f64 / lines.len() as f64)
        .collect();
    let strain: Vec<f64> = (0..lines.len())
        .map(|i| 1.234e-4 * (i as f64).sin())
        .collect();
    let path = dir.join("snap_0001.vtu");
    write_vtu(
        &path,
        &pts,
        &lines,
        &[
            Field {
                name: "displacement",
                data: FieldData::Vec3(&disp),
            },
            Field {
                name: "mass",
                data: FieldData::F32(&mass),
            },
        ],
        &[
            Field {
                name: "state",
                data: FieldData::U8(&state),
            },
            Field {
                name: "damage",
                data: FieldData::F64(&damage),
            },
            Field {
                name: "strain",
                data: FieldData::F64(&strain),
            },
        ],
    )
    .unwrap();

    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("type=\"UnstructuredGrid\""));
    assert!(text.contains("header_type=\"UInt64\""));
    assert!(text.contains("format=\"binary\""));

    let m = read_vtu(&path).unwrap();
    assert_eq!(m.points, pts);
    assert_eq!(m.lines, lines);
    assert_eq!(m.point_fields.len(), 2);
    assert_eq!(m.cell_fields.len(), 3);
    let d = m.point_field("displacement").unwrap();
    assert_eq!(d.components, 3);
    assert_eq!(d.tuples(), pts.len());
    let flat: Vec<f64> = disp.iter().flatten().copied().collect();
    assert_eq!(d.values, flat);
    let ms = m.point_field("mass").unwrap();
    assert_eq!(
        ms.values,
        mass.iter().map(|&x| x as f64).collect::<Vec<_>>()
    );
    assert_eq!(
        m.cell_field("state").unwrap().values,
        state.iter().map(|&x| x as f64).collect::<Vec<_>>()
    );
    assert_eq!(m.cell_field("damage").unwrap().values, damage);
    assert_eq!(m.cell_field("strain").unwrap().values, strain);
    assert!(m.cell_field("force").is_none());
    assert!(m.point_field("state").is_none());
}

#[test]
fn empty_lattice_round_trips() {
    let dir = temp_dir("empty");
    let path = dir.join("e.vtu");
    write_vtu(&path, &[], &[], &[], &[]).unwrap();
    let m = read_vtu(&path).unwrap();
    assert!(m.points.is_empty() && m.lines.is_empty());
}

#[test]
fn mismatched_field_length_is_refused() {
    let dir = temp_dir("mismatch");
    let (pts, lines) = small_lattice();
    let short = vec![0.0; 3];
    let e = write_vtu(
        &dir.join("x.vtu"),
        &pts,
        &lines,
        &[],
        &[Field {
            name: "damage",
            data: FieldData::F64(&short),
        }],
    )
    .unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    assert!(e.to_string().contains("damage"));
    let bad_lines = vec![[0u32, 99u32]];
    assert!(write_vtu(&dir.join("y.vtu"), &pts, &bad_lines, &[], &[]).is_err());
}

#[test]
fn bad_files_give_errors_naming_the_file() {
    let dir = temp_dir("bad");
    // missing
    let missing = dir.join("nope.vtu");
    let e = read_vtu(&missing).unwrap_err();
    assert!(matches!(e, VtkError::Io { .. }));
    assert!(e.to_string().contains("nope.vtu"), "{}", e);

    // not XML at all
    let junk = dir.join("junk.vtu");
    std::fs::write(&junk, "hello world").unwrap();
    let e = read_vtu(&junk).unwrap_err();
    assert!(matches!(e, VtkError::Format { .. }));
    assert!(e.to_string().contains("junk.vtu"), "{}", e);

    // a real file cut in half
    let (pts, lines) = small_lattice();
    let good = dir.join("good.vtu");
    write_vtu(&good, &pts, &lines, &[], &[]).unwrap();
    let text = std::fs::read_to_string(&good).unwrap();
    let cut = dir.join("cut.vtu");
    std::fs::write(&cut, &text[..text.len() / 2]).unwrap();
    let e = read_vtu(&cut).unwrap_err();
    assert!(e.to_string().contains("cut.vtu"), "{}", e);

    // corrupt base64 inside a data array
    let corrupt = dir.join("corrupt.vtu");
    let i = text.find("format=\"binary\">").unwrap() + "format=\"binary\">".len() + 20;
    let mut bad = text.clone();
    bad.replace_range(i..i + 1, "#");
    std::fs::write(&corrupt, bad).unwrap();
    let e = read_vtu(&corrupt).unwrap_err();
    assert!(e.to_string().contains("base64"), "{}", e);

    // a polydata file is refused
    let other = dir.join("other.vtu");
    std::fs::write(
        &other,
        "<?xml version=\"1.0\"?><VTKFile type=\"PolyData\"></VTKFile>",
    )
    .unwrap();
    let e = read_vtu(&other).unwrap_err();
    assert!(e.to_string().contains("UnstructuredGrid"), "{}", e);

    // a pvd that is not one
    let e = read_pvd(&good).unwrap_err();
    assert!(e.to_string().contains("Collection"), "{}", e);
}

#[test]
fn reads_ascii_arrays_too() {
    let dir = temp_dir("ascii");
    let p = dir.join("a.vtu");
    std::fs::write(
        &p,
        r#"<?xml version="1.0"?>
<VTKFile type="UnstructuredGrid" version="0.1" byte_order="LittleEndian">
 <UnstructuredGrid><Piece NumberOfPoints="2" NumberOfCells="1">
  <CellData><DataArray type="Float64" Name="force" format="ascii">12.5</DataArray></CellData>
  <Points><DataArray type="Float32" NumberOfComponents="3" format="ascii">0 0 0 1 2 3</DataArray></Points>
  <Cells>
   <DataArray type="Int32" Name="connectivity" format="ascii">0 1</DataArray>
   <DataArray type="Int32" Name="offsets" format="ascii">2</DataArray>
   <DataArray type="UInt8" Name="types" format="ascii">3</DataArray>
  </Cells>
 </Piece></UnstructuredGrid></VTKFile>"#,
    )
    .unwrap();
    let m = read_vtu(&p).unwrap();
    assert_eq!(m.points, vec![[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]]);
    assert_eq!(m.lines, vec![[0, 1]]);
    assert_eq!(m.cell_field("force").unwrap().values, vec![12.5]);
}

#[test]
fn pvd_round_trip_and_always_valid() {
    let dir = temp_dir("pvd");
    let p = dir.join("snapshots.pvd");
    let mut w = PvdWriter::create(&p).unwrap();
    assert!(read_pvd(&p).unwrap().is_empty());
    let times = [0.0, 1.25e-3, 2.5e-3, 0.1 / 3.0];
    for (i, &t) in times.iter().enumerate() {
        w.add(t, &format!("snapshots/snap_{:04}.vtu", i)).unwrap();
        // valid after every add
        let back = read_pvd(&p).unwrap();
        assert_eq!(back.len(), i + 1);
    }
    let back = read_pvd(&p).unwrap();
    for (i, (t, f)) in back.iter().enumerate() {
        assert_eq!(*t, times[i]);
        assert_eq!(f, &format!("snapshots/snap_{:04}.vtu", i));
    }
    assert_eq!(w.entries().len(), 4);
    // names with XML special characters survive
    w.add(1.0, "a&b<c>.vtu").unwrap();
    assert_eq!(read_pvd(&p).unwrap().last().unwrap().1, "a&b<c>.vtu");
}

/// A lattice of about a million bars, as in the paper's runs; run with `--ignored`.
#[test]
#[ignore]
fn million_bar_snapshot_writes_fast() {
    let dir = temp_dir("big");
    let n = 63usize; // 64^3 nodes ≈ 262k, 4 bars per node ≈ 1M bars
    let idx = |i: usize, j: usize, k: usize| (i + (n + 1) * (j + (n + 1) * k)) as u32;
    let mut pts = Vec::new();
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                pts.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    let mut lines = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let a = idx(i, j, k);
                lines.push([a, idx(i + 1, j, k)]);
                lines.push([a, idx(i, j + 1, k)]);
                lines.push([a, idx(i, j, k + 1)]);
                lines.push([a, idx(i + 1, j + 1, k + 1)]);
            }
        }
    }
    let disp: Vec<[f64; 3]> = pts.iter().map(|p| [p[0] * 1e-6, 0.0, 0.0]).collect();
    let state: Vec<u8> = (0..lines.len()).map(|i| (i % 3) as u8).collect();
    let f: Vec<f64> = (0..lines.len()).map(|i| i as f64).collect();
    let path = dir.join("big.vtu");
    let t0 = Instant::now();
    write_snapshot(&path, &pts, &lines, &disp, &state, [&f, &f, &f]).unwrap();
    let tw = t0.elapsed();
    let t1 = Instant::now();
    let m = read_vtu(&path).unwrap();
    let tr = t1.elapsed();
    let size = std::fs::metadata(&path).unwrap().len();
    eprintln!(
        "{} bars, {} nodes: write {:.3} s, read {:.3} s, {:.1} MB",
        lines.len(),
        pts.len(),
        tw.as_secs_f64(),
        tr.as_secs_f64(),
        size as f64 / 1e6
    );
    assert_eq!(m.lines.len(), lines.len());
    assert!(tw.as_secs_f64() < 2.0);
}

/// A computed cell field (`FieldData::Computed`) writes the same bytes as the array of its
/// values (`FieldData::F64`), across many of the writer's blocks and a partial last one, and
/// reads back as those values exactly.
#[test]
fn a_computed_field_writes_the_bytes_of_its_values() {
    let dir = temp_dir("computed");
    let pts = [[0.0, 0.0, 0.0], [1.0, 0.5, 0.25]];
    let n = 50_001;
    let lines = vec![[0u32, 1u32]; n];
    let value = |i: usize| (i as f64).sqrt() * 1e-3 - 7.0 / (i as f64 + 1.0);
    let values: Vec<f64> = (0..n).map(value).collect();
    let (held, computed) = (dir.join("held.vtu"), dir.join("computed.vtu"));
    for (path, data) in [
        (&held, FieldData::F64(&values)),
        (&computed, FieldData::Computed(n, Values(&value))),
    ] {
        let cells = [Field { name: "v", data }];
        write_vtu(path, &pts, &lines, &[], &cells).expect("written");
    }
    assert_eq!(
        std::fs::read(&held).unwrap(),
        std::fs::read(&computed).unwrap(),
        "the two files differ"
    );
    let back = read_vtu(&computed).expect("read");
    let v = back.cell_field("v").expect("the field");
    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&v.values), bits(&values));
}

/// Pushes `values` in pieces of 1, 2, …, `longest` values, again and again, as the parts of
/// several processes of uneven sizes arrive.
fn push_in_pieces(values: &[f64], push: Push, longest: usize) -> std::io::Result<()> {
    let mut at = 0;
    for len in (1..=longest).cycle() {
        if at == values.len() {
            return Ok(());
        }
        let end = (at + len).min(values.len());
        push(&values[at..end])?;
        at = end;
    }
    Ok(())
}

/// Streamed fields (`FieldData::Streamed`, pushed in pieces of uneven length, as the parts of
/// several processes arrive) write the same bytes as the arrays of their values: a vector
/// field as `Vec3`, a state code as `U8`; a producer that pushes one value too few or too many
/// is an error, not a file.
#[test]
fn a_streamed_field_writes_the_bytes_of_its_values() {
    let dir = temp_dir("streamed");
    let n = 40_003;
    let pts: Vec<[f64; 3]> = (0..n).map(|i| [i as f64, 0.5, -0.25]).collect();
    let lines: Vec<[u32; 2]> = (0..n as u32 - 1).map(|i| [i, i + 1]).collect();
    let vectors: Vec<[f64; 3]> = (0..n)
        .map(|i| [(i as f64).sqrt(), -1.0 / (i as f64 + 1.0), 1e-9 * i as f64])
        .collect();
    let codes: Vec<u8> = (0..lines.len()).map(|i| (i % 3) as u8).collect();
    let flat: Vec<f64> = vectors.iter().flatten().copied().collect();
    let as_f64: Vec<f64> = codes.iter().map(|&c| c as f64).collect();
    let in_pieces = |values: &[f64], push: Push| push_in_pieces(values, push, 997);
    let vector_producer = |push: Push| in_pieces(&flat, push);
    let code_producer = |push: Push| in_pieces(&as_f64, push);
    let (held, streamed) = (dir.join("held.vtu"), dir.join("streamed.vtu"));
    let write = |path: &std::path::Path, point: FieldData, cell: FieldData| {
        let points = [Field {
            name: "u",
            data: point,
        }];
        let cells = [Field {
            name: "state",
            data: cell,
        }];
        write_vtu(path, &pts, &lines, &points, &cells)
    };
    write(&held, FieldData::Vec3(&vectors), FieldData::U8(&codes)).expect("written");
    let point = FieldData::Streamed {
        tuples: n,
        components: 3,
        as_u8: false,
        produce: Producer(&vector_producer),
    };
    let cell = FieldData::Streamed {
        tuples: lines.len(),
        components: 1,
        as_u8: true,
        produce: Producer(&code_producer),
    };
    write(&streamed, point, cell).expect("written");
    assert_eq!(
        std::fs::read(&held).unwrap(),
        std::fs::read(&streamed).unwrap(),
        "the two files differ"
    );
    // a producer one value short, and one a value over
    for cut in [flat.len() - 1, flat.len() + 1] {
        let mut values = flat.clone();
        values.resize(cut, 0.0);
        let producer = |push: Push| in_pieces(&values, push);
        let point = FieldData::Streamed {
            tuples: n,
            components: 3,
            as_u8: false,
            produce: Producer(&producer),
        };
        let bad = dir.join("bad.vtu");
        let e = write(&bad, point, FieldData::U8(&codes)).expect_err("refused");
        assert!(e.to_string().contains("streamed field \"u\""), "{e}");
        assert!(!bad.exists(), "a file was left");
    }
    // a state code that is no whole number of 0-255
    let mut spoilt = as_f64.clone();
    spoilt[lines.len() / 2] = 7.5;
    let producer = |push: Push| in_pieces(&spoilt, push);
    let cell = FieldData::Streamed {
        tuples: lines.len(),
        components: 1,
        as_u8: true,
        produce: Producer(&producer),
    };
    let bad = dir.join("bad.vtu");
    let e = write(&bad, FieldData::Vec3(&vectors), cell).expect_err("refused");
    assert!(e.to_string().contains("not a whole number 0-255"), "{e}");
    assert!(!bad.exists(), "a file was left");
}

/// Streamed lines (`Lines::Streamed`, their point indices pushed in pieces of uneven length,
/// as the parts of several processes arrive) write the same bytes as the lines given; a line
/// that names a point beyond the points, or a count that is not the lines', is an error, not
/// a file.
#[test]
fn streamed_lines_write_the_bytes_of_the_lines_given() {
    let dir = temp_dir("streamed-lines");
    let n = 30_011;
    let pts: Vec<[f64; 3]> = (0..n).map(|i| [i as f64, -0.5, 0.125]).collect();
    // each point to a point some way on, so that no index is its position's
    let lines: Vec<[u32; 2]> = (0..n as u32 - 7).map(|i| [i, i + 1 + i % 7]).collect();
    let ends: Vec<f64> = lines.iter().flatten().map(|&i| i as f64).collect();
    let in_pieces = |values: &[f64], push: Push| push_in_pieces(values, push, 1000);
    let (given, streamed) = (dir.join("given.vtu"), dir.join("streamed.vtu"));
    write_vtu(&given, &pts, &lines, &[], &[]).expect("written");
    let producer = |push: Push| in_pieces(&ends, push);
    let of = |count: usize| Lines::Streamed {
        count,
        produce: Producer(&producer),
    };
    write_vtu_of(&streamed, &pts, of(lines.len()), &[], &[]).expect("written");
    assert_eq!(
        std::fs::read(&given).unwrap(),
        std::fs::read(&streamed).unwrap(),
        "the two files differ"
    );
    let bad = dir.join("bad.vtu");
    let e = write_vtu_of(&bad, &pts, of(lines.len() + 1), &[], &[]).expect_err("refused");
    assert!(e.to_string().contains("has only"), "{e}");
    assert!(!bad.exists(), "a file was left");
    let mut beyond = ends.clone();
    beyond[ends.len() / 3] = n as f64;
    let producer = |push: Push| in_pieces(&beyond, push);
    let lines_beyond = Lines::Streamed {
        count: lines.len(),
        produce: Producer(&producer),
    };
    let e = write_vtu_of(&bad, &pts, lines_beyond, &[], &[]).expect_err("refused");
    assert!(e.to_string().contains("names a point beyond"), "{e}");
    assert!(!bad.exists(), "a file was left");
}
