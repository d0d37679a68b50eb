//! The files of a run folder (docs/files.md): `history.csv`, `events.csv`, `sensors.csv`,
//! `snapshots.pvd` with `snapshots/*.vtu`, and `summary.json`. Each writer flushes as the run
//! goes, so a run cut short keeps what it had.

use crate::error::RunError;
use crate::geometry::lattice::BarType;
use crate::model::Model;
use crate::solver::snapshot_arrays::{
    material_arrays, snapshot_arrays, SnapshotArray, STATE_ARRAYS,
};
use crate::solver::{bar_state, BarEvent, Solver, State, StepMeasures};
use ldem_format::Records;
use ldem_vtk::{Field, FieldData, Lines, Producer, Push, PvdWriter, Values};
use std::cell::{Cell, RefCell};
use std::fs::File;
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

/// An I/O error on `path`.
pub fn io_error(path: &Path, error: std::io::Error) -> RunError {
    RunError::Io {
        path: path.display().to_string(),
        error,
    }
}

/// A CSV file written row by row through [`ldem_format::Records`]. Rows gather in a buffer of
/// whole records that goes to the file at a flush or when it passes [`CSV_BUFFER`], in one
/// write: the file always ends on a complete row, also when the run is killed, and when a
/// write fails (a full disk, a file-size limit) the file is cut back to its last whole row.
pub struct CsvFile {
    path: PathBuf,
    out: File,
    buffer: Records,
    /// Bytes of the file known written, all of them whole rows.
    written: u64,
    /// Data rows written (the header not counted).
    pub rows: u64,
}

impl Drop for CsvFile {
    /// Writes what is left (a run that ends on an error keeps its rows).
    fn drop(&mut self) {
        let _ = self.flush();
    }
}

/// Bytes of rows a [`CsvFile`] gathers before it writes them.
pub const CSV_BUFFER: usize = 1 << 20;

impl CsvFile {
    /// Creates `path` and writes the header.
    pub fn create(path: PathBuf, header: &[String]) -> Result<Self, RunError> {
        let f = File::create(&path).map_err(|e| io_error(&path, e))?;
        let mut c = CsvFile {
            out: f,
            buffer: Records::new(),
            written: 0,
            path,
            rows: 0,
        };
        c.text(header)?;
        c.rows = 0;
        c.flush()?;
        Ok(c)
    }

    /// Opens `path` to go on writing after its header and first `rows` data rows, the rest
    /// (rows written after a checkpoint, a partial last row) cut off.
    pub fn resume(path: PathBuf, rows: u64) -> Result<Self, RunError> {
        let text = std::fs::read(&path).map_err(|e| io_error(&path, e))?;
        let mut keep = 0;
        for _ in 0..=rows {
            match text[keep..].iter().position(|&b| b == b'\n') {
                Some(i) => keep += i + 1,
                None => {
                    let short = format!("it holds fewer than the checkpoint's {rows} rows");
                    return Err(io_error(&path, std::io::Error::other(short)));
                }
            }
        }
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .map_err(|e| io_error(&path, e))?;
        f.set_len(keep as u64).map_err(|e| io_error(&path, e))?;
        let mut f = f;
        std::io::Seek::seek(&mut f, std::io::SeekFrom::End(0)).map_err(|e| io_error(&path, e))?;
        Ok(CsvFile {
            out: f,
            buffer: Records::new(),
            written: keep as u64,
            path,
            rows,
        })
    }

    /// Writes a row of text fields (quoted where one holds a comma).
    pub fn text<T: AsRef<[u8]>>(&mut self, fields: &[T]) -> Result<(), RunError> {
        self.rows += 1;
        self.buffer.text(fields);
        self.spill()
    }

    /// Writes a row of numbers.
    pub fn numbers(&mut self, values: &[f64]) -> Result<(), RunError> {
        self.rows += 1;
        self.buffer.numbers(values);
        self.spill()
    }

    /// Writes the gathered rows once they pass [`CSV_BUFFER`].
    fn spill(&mut self) -> Result<(), RunError> {
        if self.buffer.len() >= CSV_BUFFER {
            self.flush()?;
        }
        Ok(())
    }

    /// Writes the gathered rows to the file, whole: on an error, the rows that reached the
    /// file whole stay and the part of a row after them is cut off.
    pub fn flush(&mut self) -> Result<(), RunError> {
        if self.buffer.is_empty() {
            return Ok(());
        }
        let bytes = self.buffer.take();
        let mut done = 0;
        while done < bytes.len() {
            match self.out.write(&bytes[done..]) {
                Ok(0) => return Err(self.cut_back(&bytes[..done], ErrorKind::WriteZero.into())),
                Ok(n) => done += n,
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(self.cut_back(&bytes[..done], e)),
            }
        }
        self.written += bytes.len() as u64;
        Ok(())
    }

    /// After a write of `partial` that failed with `error`: the file cut back to the end of the
    /// last whole row in `partial`, and the error.
    fn cut_back(&mut self, partial: &[u8], error: std::io::Error) -> RunError {
        let whole = partial
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        self.written += whole as u64;
        let _ = self.out.set_len(self.written);
        let _ = std::io::Seek::seek(&mut self.out, std::io::SeekFrom::End(0));
        io_error(&self.path, error)
    }
}

/// Columns of `history.csv` for a model.
pub fn history_header(model: &Model) -> Vec<String> {
    let mut h = vec!["time_s".to_string()];
    let names = model
        .boundaries
        .iter()
        .map(|b| &b.name)
        .chain(model.loads.iter().map(|l| &l.name));
    for n in names {
        for s in ["ux", "uy", "uz", "fx", "fy", "fz"] {
            h.push(format!("{n}_{s}"));
        }
    }
    for p in &model.platens {
        for s in ["ux", "uy", "uz", "fx", "fy", "fz", "u", "f", "contacts"] {
            h.push(format!("{}_{s}", p.name));
        }
        if p.seat.is_some() {
            h.extend(["tilt1", "tilt2"].map(|s| format!("{}_{s}", p.name)));
        }
    }
    for g in &model.gauges {
        h.extend(g.columns());
    }
    for s in [
        "kinetic_j",
        "elastic_j",
        "damping_j",
        "damage_j",
        "external_work_j",
        "bars_damaged",
        "bars_broken",
    ] {
        h.push(s.to_string());
    }
    h
}

/// Mean displacement of a node set at the time `t_n` of the step just done, m. The state holds
/// `x_{n+1} = x_n + Δt·v_{n+½}` after a step (prescribed and constrained components too), so
/// `x_n` is recovered exactly and the displacement goes with the forces measured at `t_n`.
pub fn mean_displacement(model: &Model, state: &State, nodes: &[u32]) -> [f64; 3] {
    let dt = model.time_step;
    let mut s = [0.0; 3];
    for &n in nodes {
        let n = n as usize;
        let (x, v, x0) = (state.x[n], state.v[n], model.x0[n]);
        for c in 0..3 {
            s[c] += x[c] - dt * v[c] - x0[c];
        }
    }
    let k = nodes.len().max(1) as f64;
    [s[0] / k, s[1] / k, s[2] / k]
}

/// One row of `history.csv`.
pub fn history_row(
    model: &Model,
    state: &State,
    m: &StepMeasures,
    cells: &LoadCells,
    damaged: usize,
    broken: usize,
) -> Vec<f64> {
    let mut row = vec![m.time];
    for (b, f) in model.boundaries.iter().zip(&m.boundary_force) {
        row.extend(mean_displacement(model, state, &b.nodes));
        row.extend(f);
    }
    for (l, f) in model.loads.iter().zip(&m.load_force) {
        row.extend(mean_displacement(model, state, &l.nodes));
        row.extend(f);
    }
    for (j, p) in model.platens.iter().enumerate() {
        let (u, f) = (m.platen_u[j], cells.mean[j]);
        row.extend(p.normal.map(|e| e * u));
        row.extend(f);
        row.extend([u, resistance(f, p.normal), m.platen_contacts[j] as f64]);
        if p.seat.is_some() {
            row.extend(m.platen_tilt[j]);
        }
    }
    for (g, v) in model.gauges.iter().zip(&m.gauge) {
        if g.columns().len() == 4 {
            row.push(g.scalar(*v));
        }
        row.extend(v);
    }
    let e = &m.energies;
    row.extend([
        e.kinetic,
        e.elastic,
        e.damping,
        e.damage,
        e.external_work,
        damaged as f64,
        broken as f64,
    ]);
    row
}

/// Whether `name` is a snapshot file ldem writes: `snapshot_` and four or more digits, `.vtu`
/// (also the temporary `.vtu.tmp` of one being written).
pub fn is_snapshot_name(name: &str) -> bool {
    let stem = name
        .strip_suffix(".vtu")
        .or_else(|| name.strip_suffix(".vtu.tmp"));
    stem.and_then(|s| s.strip_prefix("snapshot_"))
        .is_some_and(|d| d.len() >= 4 && d.chars().all(|c| c.is_ascii_digit()))
}

/// Removes from a run folder the files of an earlier run that a new one would not overwrite:
/// its snapshots (`snapshots/snapshot_NNNN.vtu`, and the folder if nothing else is left in it),
/// `snapshots.pvd` and `report.html`. Every other file stays, the user's included.
pub fn remove_own_files(out: &Path) -> Result<(), RunError> {
    let remove = |p: &Path| match std::fs::remove_file(p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io_error(p, e)),
        _ => Ok(()),
    };
    let snaps = out.join("snapshots");
    if let Ok(rd) = std::fs::read_dir(&snaps) {
        for e in rd.flatten() {
            if e.file_name().to_str().is_some_and(is_snapshot_name) {
                remove(&e.path())?;
            }
        }
        // fails harmlessly when the user keeps files there
        let _ = std::fs::remove_dir(&snaps);
    }
    remove(&out.join("snapshots.pvd"))?;
    remove(&out.join("report.html"))
}

/// The platens' forces as a load cell reads them: the mean over the steps since the last
/// history row. The force of one step is the impulse that puts the nodes that touch a rigid
/// platen back on it, which chatters from step to step as single nodes touch and leave; a load
/// cell, like this mean, passes only the load's slow part.
#[derive(Clone, Debug)]
pub struct LoadCells {
    sum: Vec<[f64; 3]>,
    steps: u32,
    /// The mean force of each platen over the last closed interval, N.
    pub mean: Vec<[f64; 3]>,
}

impl LoadCells {
    /// Load cells for `n` platens.
    pub fn new(n: usize) -> Self {
        LoadCells {
            sum: vec![[0.0; 3]; n],
            steps: 0,
            mean: vec![[0.0; 3]; n],
        }
    }

    /// Adds the forces of one step.
    pub fn add(&mut self, forces: &[[f64; 3]]) {
        for (s, f) in self.sum.iter_mut().zip(forces) {
            for c in 0..3 {
                s[c] += f[c];
            }
        }
        self.steps += 1;
    }

    /// Its running sums, the steps in them and its last means (a checkpoint).
    pub fn parts(&self) -> (Vec<[f64; 3]>, u32, Vec<[f64; 3]>) {
        (self.sum.clone(), self.steps, self.mean.clone())
    }

    /// Load cells as [`LoadCells::parts`] gave them.
    pub fn from_parts((sum, steps, mean): (Vec<[f64; 3]>, u32, Vec<[f64; 3]>)) -> Self {
        LoadCells { sum, steps, mean }
    }

    /// Closes the interval: `mean` becomes the mean since the last call.
    pub fn close(&mut self) {
        let k = self.steps.max(1) as f64;
        for (m, s) in self.mean.iter_mut().zip(self.sum.iter_mut()) {
            *m = s.map(|v| v / k);
            *s = [0.0; 3];
        }
        self.steps = 0;
    }
}

/// Resistance of a channel to its motion: the force component along the motion direction, or
/// the magnitude of the force for a channel that does not move (a fixed boundary, a load, a
/// fixed roller given no normal), N.
pub fn resistance(force: [f64; 3], direction: [f64; 3]) -> f64 {
    if direction == [0.0; 3] {
        (force[0] * force[0] + force[1] * force[1] + force[2] * force[2]).sqrt()
    } else {
        force[0] * direction[0] + force[1] * direction[1] + force[2] * direction[2]
    }
}

/// The fields of one row of `events.csv`, normalising time by `t_ref`.
pub fn event_row(e: &BarEvent, t_ref: f64) -> [String; 10] {
    let p = e.midpoint;
    [
        format!("{:.9e}", e.time),
        format!("{:.6e}", e.time / t_ref),
        e.bar.to_string(),
        e.kind.name().to_string(),
        e.bar_type.name().to_string(),
        format!("{:.6e}", p[0]),
        format!("{:.6e}", p[1]),
        format!("{:.6e}", p[2]),
        format!("{:.6e}", e.critical_strain),
        format!("{:.6e}", e.energy),
    ]
}

/// Rewrites the `t_norm` column of an events file for a new reference time (the time of
/// failure, known only at the end).
pub fn renormalise_events(path: &Path, t_ref: f64) -> Result<(), RunError> {
    let text = std::fs::read(path).map_err(|e| io_error(path, e))?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_slice());
    let mut out = Records::new();
    for (i, r) in reader.byte_records().enumerate() {
        let r = r.map_err(|e| io_error(path, std::io::Error::other(e)))?;
        if i == 0 || r.len() < 2 {
            out.text(&r);
            continue;
        }
        let t: f64 = std::str::from_utf8(&r[0])
            .ok()
            .and_then(|t| t.parse().ok())
            .unwrap_or(f64::NAN);
        let t_norm = format!("{:.6e}", t / t_ref);
        out.text(
            [&r[0], t_norm.as_bytes()]
                .into_iter()
                .chain(r.iter().skip(2)),
        );
    }
    ldem_vtk::replace::replace(path, &out.take()).map_err(|e| io_error(path, e))
}

/// Writes VTK snapshots and their collection file.
pub struct Snapshots {
    dir: PathBuf,
    pvd: PvdWriter,
    count: usize,
    displacement: Vec<[f64; 3]>,
    bar_type: Vec<u8>,
}

impl Snapshots {
    /// Creates `run_dir/snapshots/` and `run_dir/snapshots.pvd`.
    pub fn create(run_dir: &Path) -> Result<Self, RunError> {
        let dir = run_dir.join("snapshots");
        std::fs::create_dir_all(&dir).map_err(|e| io_error(&dir, e))?;
        let pvd_path = run_dir.join("snapshots.pvd");
        let pvd = PvdWriter::create(&pvd_path).map_err(|e| io_error(&pvd_path, e))?;
        Ok(Snapshots {
            dir,
            pvd,
            count: 0,
            displacement: Vec::new(),
            bar_type: Vec::new(),
        })
    }

    /// Goes on with the snapshots of `run_dir` after its first `count`, the collection cut to
    /// them.
    pub fn resume(run_dir: &Path, count: usize) -> Result<Self, RunError> {
        let pvd_path = run_dir.join("snapshots.pvd");
        let entries = ldem_vtk::read_pvd(&pvd_path)
            .map_err(|e| io_error(&pvd_path, std::io::Error::other(e.to_string())))?;
        if entries.len() < count {
            let short = format!("it lists fewer than the checkpoint's {count} snapshots");
            return Err(io_error(&pvd_path, std::io::Error::other(short)));
        }
        let mut s = Snapshots::create(run_dir)?;
        s.pvd = PvdWriter::resume(&pvd_path, entries.into_iter().take(count).collect())
            .map_err(|e| io_error(&pvd_path, e))?;
        s.count = count;
        Ok(s)
    }

    /// Snapshots written.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Writes the state at its time: points at the initial positions, point data
    /// `displacement`, cell data `state`, `damage` (1 − secant/initial stiffness), `strain`,
    /// `force` (N), `type` (0 normal, 1 diagonal), and the bar's material: `critical_strain`
    /// (`ε_p`), `fracture_energy` (`G_f`, N/m) and, when it is random, `young_modulus` (Pa).
    /// The bars' fields but `state` and `type` are computed as they are written, not held. In
    /// a run over several processes (rank 0; the others call [`Snapshots::send_parts`] at the
    /// same step) every array of the bars and of the state, and the connectivity, is written
    /// as the ranks' parts arrive (`snapshot_arrays`): rank 0 holds neither the others' state
    /// nor their bars (`crate::parallel::held`), and the bytes are the same.
    pub fn write(
        &mut self,
        model: &Model,
        state: &State,
        solver: &mut Solver,
    ) -> Result<(), RunError> {
        let name = format!("snapshot_{:04}.vtu", self.count);
        let path = self.dir.join(&name);
        let written = if solver.spread_over_ranks() {
            write_gathered(model, state, solver, &path)
        } else {
            self.write_whole(model, state, &path)
        };
        written.map_err(|e| io_error(&path, e))?;
        self.pvd
            .add(state.time, &format!("snapshots/{name}"))
            .map_err(|e| io_error(&self.dir, e))?;
        self.count += 1;
        Ok(())
    }

    /// The snapshot of one process, which holds every node and bar and their state.
    fn write_whole(&mut self, model: &Model, state: &State, path: &Path) -> std::io::Result<()> {
        let nb = model.bars();
        assert_eq!(model.held_bars(), 0..nb, "one process holds every bar");
        self.displacement.clear();
        self.displacement
            .extend((0..model.nodes()).map(|n| state.displacement(model, n)));
        if self.bar_type.len() != nb {
            self.bar_type = (0..nb)
                .map(|b| (model.bar_type(b) == BarType::Diagonal) as u8)
                .collect();
        }
        debug_assert!(state.bar_state.iter().all(|&s| s <= bar_state::BROKEN));
        let values = STATE_ARRAYS.map(|array| move |b: usize| array.bar_value(model, state, b));
        let points = [Field {
            name: SnapshotArray::Displacement.name(),
            data: FieldData::Vec3(&self.displacement),
        }];
        let mut cells: Vec<Field> = (1..STATE_ARRAYS.len())
            .map(|i| Field {
                name: STATE_ARRAYS[i].name(),
                data: match STATE_ARRAYS[i] {
                    SnapshotArray::Code => FieldData::U8(&state.bar_state),
                    _ => FieldData::Computed(nb, Values(&values[i])),
                },
            })
            .collect();
        let fracture_energy = |b: usize| model.bar_fracture_energy(b);
        cells.extend(material_fields(model, &self.bar_type, &fracture_energy));
        ldem_vtk::write_vtu(path, &model.x0, &model.bar_nodes, &points, &cells)
    }

    /// A rank other than 0 of a run over several processes: its part of each array of the
    /// snapshot rank 0 writes at this step ([`Snapshots::write`]).
    pub fn send_parts(solver: &mut Solver, state: &State) {
        let arrays = snapshot_arrays(solver.model);
        drop_gathers(solver, state, &arrays);
    }
}

/// Rank 0's snapshot of a run over several processes: every array of the bars and of the
/// state, and the connectivity, gathered from the ranks as it is written, in the file's order
/// ([`snapshot_arrays`]), so that rank 0 needs neither the others' state nor their bars; the
/// same bytes as one process writes.
fn write_gathered(
    model: &Model,
    state: &State,
    solver: &mut Solver,
    path: &Path,
) -> std::io::Result<()> {
    let arrays = snapshot_arrays(model);
    let gathered = Gathered {
        solver: RefCell::new(solver),
        state,
        arrays: &arrays,
        done: Cell::new(0),
    };
    let producers: Vec<_> = (arrays.iter())
        .map(|&array| {
            let gathered = &gathered;
            move |push: Push| gathered.produce(array, push)
        })
        .collect();
    let streamed = |i: usize| {
        let array = arrays[i];
        Field {
            name: array.name(),
            data: FieldData::Streamed {
                tuples: if array.of_nodes() {
                    model.nodes()
                } else {
                    model.bars()
                },
                components: array.components(),
                as_u8: array.as_u8(),
                produce: Producer(&producers[i]),
            },
        }
    };
    let ends = arrays.len() - 1;
    let points: Vec<Field> = (0..ends)
        .filter(|&i| arrays[i].of_nodes())
        .map(streamed)
        .collect();
    let cells: Vec<Field> = (0..ends)
        .filter(|&i| !arrays[i].of_nodes())
        .map(streamed)
        .collect();
    let lines = Lines::Streamed {
        count: model.bars(),
        produce: Producer(&producers[ends]),
    };
    let written = ldem_vtk::write_vtu_of(path, &model.x0, lines, &points, &cells);
    // the other ranks wait on the gathers of the arrays a failed write did not reach
    let left = &arrays[gathered.done.get()..];
    drop_gathers(gathered.solver.into_inner(), state, left);
    written
}

/// The cell fields of a snapshot that hold the bars' material: `type`, `critical_strain`,
/// `fracture_energy` and, when it is random, `young_modulus` ([`material_arrays`]).
fn material_fields<'a>(
    model: &'a Model,
    bar_type: &'a [u8],
    fracture_energy: &'a dyn Fn(usize) -> f64,
) -> Vec<Field<'a>> {
    (material_arrays(model).into_iter())
        .map(|array| Field {
            name: array.name(),
            data: match array {
                SnapshotArray::Type => FieldData::U8(bar_type),
                SnapshotArray::CriticalStrain => FieldData::F64(&model.critical_strain),
                SnapshotArray::FractureEnergy => {
                    FieldData::Computed(model.bars(), Values(fracture_energy))
                }
                _ => FieldData::F64(&model.young_modulus),
            },
        })
        .collect()
}

/// Rank 0's gathers of a snapshot's arrays, in the order of `arrays`: `done` of them so far.
struct Gathered<'s, 'm> {
    solver: RefCell<&'s mut Solver<'m>>,
    state: &'s State,
    arrays: &'s [SnapshotArray],
    done: Cell<usize>,
}

impl Gathered<'_, '_> {
    /// Gathers `array`, the next one, into `push`; the first error of `push` after the gather
    /// has run to its end (the other ranks wait on all of it).
    fn produce(&self, array: SnapshotArray, push: Push) -> std::io::Result<()> {
        // the other ranks send the arrays in this order: a field out of it would take one
        // array's values for another's
        assert_eq!(self.arrays[self.done.get()], array, "fields out of order");
        self.done.set(self.done.get() + 1);
        let mut pushed = Ok(());
        let mut take = |block: &[f64]| {
            if pushed.is_ok() {
                pushed = push(block);
            }
        };
        (self.solver.borrow_mut()).gather_snapshot_array(self.state, array, &mut take);
        pushed
    }
}

/// The gathers of `arrays` of a snapshot, their values dropped: a rank other than 0 sends its
/// parts, and rank 0 lets the others finish those a failed write did not reach.
fn drop_gathers(solver: &mut Solver, state: &State, arrays: &[SnapshotArray]) {
    for &array in arrays {
        solver.gather_snapshot_array(state, array, &mut |_| {});
    }
}
