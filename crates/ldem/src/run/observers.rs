//! The observers of a run: each takes what a step measured at its own cadence, keeps its own
//! state and writes its own file — the bar events (`events.csv` and the counts of damaged and
//! broken bars), the sensors (`sensors.csv`), the snapshots (`snapshots.pvd`), the peaks of
//! the channels (with the platens' load cells), the history (`history.csv` and the energy
//! balance, theory.md §6) and the failure criterion — and [`Observers`], those of rank 0's run
//! loop together with the health monitor. A checkpoint is the solver's state plus theirs
//! ([`crate::run::checkpoint`]).

use crate::error::RunError;
use crate::model::Model;
use crate::run::checkpoint::{Checkpoint, EnergyTally, EventCounts};
use crate::run::health::HealthMonitor;
use crate::run::output::{
    event_row, history_header, history_row, mean_displacement, resistance, CsvFile, LoadCells,
    Snapshots,
};
use crate::solver::node_scan::NodeScan;
use crate::solver::{BarEvent, EventKind, Solver, State, StepMeasures};
use ldem_format::files::EVENTS_HEADER;
use ldem_format::Instability;
use ldem_format::{ChannelPeak, EnergySummary};
use std::path::Path;

/// Opens a CSV file of the run folder: afresh, or after the `rows` of a checkpoint.
fn open_csv(
    out: &Path,
    name: &str,
    header: &[String],
    rows: Option<u64>,
) -> Result<CsvFile, RunError> {
    match rows {
        Some(r) => CsvFile::resume(out.join(name), r),
        None => CsvFile::create(out.join(name), header),
    }
}

/// `events.csv` and the counts of the bar events.
pub struct Events {
    /// The file.
    pub file: CsvFile,
    /// The counts.
    pub counts: EventCounts,
}

impl Events {
    /// `out/events.csv`, afresh or after `rows`.
    pub fn open(out: &Path, counts: EventCounts, rows: Option<u64>) -> Result<Self, RunError> {
        let file = open_csv(out, "events.csv", &EVENTS_HEADER.map(String::from), rows)?;
        Ok(Events { file, counts })
    }

    /// Counts and writes the events of one step.
    pub fn record(&mut self, model: &Model, events: &[BarEvent]) -> Result<(), RunError> {
        let c = &mut self.counts;
        for e in events {
            match e.kind {
                EventKind::Damage => {
                    c.damaged += 1;
                    c.damage_events += 1;
                }
                EventKind::Rupture => {
                    c.damaged -= 1;
                    c.broken += 1;
                    c.rupture_events += 1;
                }
            }
            self.file.text(&event_row(e, model.deck.solver.duration))?;
        }
        Ok(())
    }
}

/// `sensors.csv`: the sensors' accelerations every `sensors_every` steps.
pub struct Sensors {
    /// The file.
    pub file: CsvFile,
    row: Vec<f64>,
}

impl Sensors {
    /// `out/sensors.csv`, afresh or after `rows`.
    pub fn open(out: &Path, model: &Model, rows: Option<u64>) -> Result<Self, RunError> {
        let mut header = vec!["time_s".to_string()];
        header.extend(model.sensors.iter().map(|s| s.name.clone()));
        let file = open_csv(out, "sensors.csv", &header, rows)?;
        Ok(Sensors {
            file,
            row: vec![0.0; model.sensors.len() + 1],
        })
    }

    /// Writes the row of step `s`, at its cadence.
    pub fn record(&mut self, model: &Model, s: u64, m: &StepMeasures) -> Result<(), RunError> {
        if s.is_multiple_of(model.deck.output.sensors_every as u64) && !model.sensors.is_empty() {
            self.row[0] = m.time;
            self.row[1..].copy_from_slice(&m.sensor_acceleration);
            self.file.numbers(&self.row)?;
        }
        Ok(())
    }
}

/// The snapshots at steps `i·steps/N`, `i = 0..N−1`, and the final state.
pub struct SnapshotSchedule {
    /// The writer (none when `output.snapshots = 0`).
    pub writer: Option<Snapshots>,
    /// Index of the next scheduled snapshot.
    pub next: u64,
    planned: u64,
}

impl SnapshotSchedule {
    /// The schedule of `model`, afresh or after `written` snapshots of a checkpoint.
    pub fn open(
        out: &Path,
        model: &Model,
        next: u64,
        written: Option<u64>,
    ) -> Result<Self, RunError> {
        let writer = match (model.deck.output.snapshots > 0, written) {
            (false, _) => None,
            (true, Some(w)) => Some(Snapshots::resume(out, w as usize)?),
            (true, None) => Some(Snapshots::create(out)?),
        };
        // at most one snapshot a step
        let planned = (model.deck.output.snapshots as u64).min(model.steps);
        Ok(SnapshotSchedule {
            writer,
            next,
            planned,
        })
    }

    /// Whether a snapshot is due before step `s`.
    pub fn due(&self, model: &Model, s: u64) -> bool {
        self.next < self.planned && s == self.next * model.steps / self.planned
    }

    /// Writes the snapshot due before step `s`, if one is.
    pub fn before_step(
        &mut self,
        model: &Model,
        s: u64,
        state: &State,
        solver: &mut Solver,
    ) -> Result<(), RunError> {
        if self.due(model, s) {
            self.next += 1;
            if let Some(w) = self.writer.as_mut() {
                w.write(model, state, solver)?;
            }
        }
        Ok(())
    }

    /// Whether a snapshot is written before step `s` (one is due and the run writes them).
    pub fn written_before(&self, model: &Model, s: u64) -> bool {
        self.writer.is_some() && self.due(model, s)
    }

    /// Snapshots written.
    pub fn written(&self) -> u64 {
        self.writer.as_ref().map_or(0, |w| w.count() as u64)
    }
}

/// The channels — boundaries, loads, then platens — and the peak of each, with the platens'
/// load cells (their force as a mean over each history interval).
pub struct Peaks {
    /// Channel names.
    pub names: Vec<String>,
    /// The direction each channel moves in (zero: it resists by the magnitude of its force).
    pub directions: Vec<[f64; 3]>,
    /// Peak of each channel.
    pub peaks: Vec<ChannelPeak>,
    /// The platens' load cells.
    pub cells: LoadCells,
}

impl Peaks {
    /// The channel names of `model`.
    pub fn names(model: &Model) -> Vec<String> {
        let mut names: Vec<String> = model.boundaries.iter().map(|b| b.name.clone()).collect();
        names.extend(model.loads.iter().map(|l| l.name.clone()));
        names.extend(model.platens.iter().map(|p| p.name.clone()));
        names
    }

    /// The channels of `model` with `peaks` and `cells` (fresh: none).
    pub fn new(model: &Model, peaks: Option<Vec<ChannelPeak>>, cells: Option<LoadCells>) -> Self {
        let names = Peaks::names(model);
        let directions = model
            .boundaries
            .iter()
            .map(|b| b.motion_direction)
            .chain(model.loads.iter().map(|_| [0.0; 3]))
            .chain(model.platens.iter().map(|p| p.normal))
            .collect();
        Peaks {
            peaks: peaks.unwrap_or_else(|| vec![ChannelPeak::default(); names.len()]),
            names,
            directions,
            cells: cells.unwrap_or_else(|| LoadCells::new(model.platens.len())),
        }
    }

    /// The force of channel `c` in the last step (a platen's: its load cell's mean).
    pub fn force(&self, m: &StepMeasures, c: usize) -> [f64; 3] {
        m.boundary_force
            .iter()
            .chain(&m.load_force)
            .chain(&self.cells.mean)
            .nth(c)
            .copied()
            .unwrap_or_default()
    }

    /// Takes the forces of one step (the platens' only at history rows, when their load cells
    /// close) and raises the peaks they pass, at `t_n`.
    pub fn record(&mut self, model: &Model, state: &State, m: &StepMeasures, measure: bool) {
        self.cells.add(&m.platen_force);
        if measure {
            self.cells.close();
        }
        let node_channels = model.boundaries.len() + model.loads.len();
        let platen_forces = self.cells.mean.iter().filter(|_| measure);
        let forces = m
            .boundary_force
            .iter()
            .chain(&m.load_force)
            .chain(platen_forces);
        for (c, f) in forces.enumerate() {
            let r = resistance(*f, self.directions[c]);
            if r > self.peaks[c].peak_force_n {
                let displacement = if c < node_channels {
                    let nodes = match model.boundaries.get(c) {
                        Some(b) => b.nodes.as_slice(),
                        None => model.loads[c - model.boundaries.len()].nodes.as_slice(),
                    };
                    let d = mean_displacement(model, state, nodes);
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                } else {
                    m.platen_u[c - node_channels].abs()
                };
                self.peaks[c] = ChannelPeak {
                    peak_force_n: r,
                    peak_time_s: m.time,
                    displacement_at_peak_m: displacement,
                };
            }
        }
    }
}

/// `history.csv` and the energy balance over its rows.
pub struct History {
    /// The file.
    pub file: CsvFile,
    /// The balance so far.
    pub energy: EnergyTally,
}

impl History {
    /// `out/history.csv`, afresh or after `rows`.
    pub fn open(
        out: &Path,
        model: &Model,
        energy: EnergyTally,
        rows: Option<u64>,
    ) -> Result<Self, RunError> {
        let file = open_csv(out, "history.csv", &history_header(model), rows)?;
        Ok(History { file, energy })
    }

    /// Writes the row of a measured step and takes its energies.
    pub fn record(
        &mut self,
        model: &Model,
        state: &State,
        m: &StepMeasures,
        cells: &LoadCells,
        counts: &EventCounts,
    ) -> Result<(), RunError> {
        let e = m.energies;
        let t = &mut self.energy;
        t.max_work = t.max_work.max(e.external_work.abs());
        t.worst_residual = t.worst_residual.max(e.balance_residual().abs());
        t.last = EnergySummary {
            external_work_j: e.external_work,
            kinetic_j: e.kinetic,
            elastic_j: e.elastic,
            damping_j: e.damping,
            damage_j: e.damage,
            balance_error: 0.0,
        };
        let row = history_row(model, state, m, cells, counts.damaged, counts.broken);
        self.file.numbers(&row)
    }
}

/// The failure criterion: the load of the failure channel below `failure_load_fraction` of its
/// peak, after bars have broken, from `failure_after` on, once the peak is one the specimen
/// has failed under.
pub struct Failure {
    /// The channel it watches.
    pub channel: Option<usize>,
    fraction: Option<f64>,
    after: f64,
    floor: f64,
}

impl Failure {
    /// The criterion of `model`'s deck on its channels `names`.
    pub fn new(model: &Model, names: &[String]) -> Self {
        let deck = &model.deck;
        let channel = deck
            .solver
            .failure_boundary
            .as_ref()
            .and_then(|n| names.iter().position(|x| x == n))
            .or_else(|| {
                model
                    .boundaries
                    .iter()
                    .position(|b| b.motion_direction != [0.0; 3])
            })
            .or_else(|| {
                let first = model.boundaries.len() + model.loads.len();
                model
                    .platens
                    .iter()
                    .position(|p| p.moves())
                    .map(|j| first + j)
            });
        // A load never larger than the force that takes one module's cross-section to its
        // critical strain, E·ε_p·L², is not one the specimen has failed under: the noise of a
        // specimen not yet loaded along that channel (a plate being pre-compressed before it
        // is sheared) can fall below any fraction of its peak.
        let floor = deck.material.young_modulus
            * model.material.critical_strain_mean
            * deck.lattice.module_length.powi(2);
        Failure {
            channel,
            fraction: deck.solver.failure_load_fraction,
            after: deck.solver.failure_after,
            floor,
        }
    }

    /// Whether the specimen has failed after the step measured `m`.
    pub fn failed(&self, m: &StepMeasures, peaks: &Peaks, counts: &EventCounts) -> bool {
        let (Some(frac), Some(c)) = (self.fraction, self.channel) else {
            return false;
        };
        counts.broken > 0
            && m.time >= self.after
            && peaks.peaks[c].peak_force_n > self.floor
            && resistance(peaks.force(m, c), peaks.directions[c])
                < frac * peaks.peaks[c].peak_force_n
    }
}

/// The observers of rank 0's run loop and its health monitor: everything it keeps of a run
/// besides the state and the solver, and writes into the run folder.
pub struct Observers {
    /// The health checks of every step and history row.
    pub health: HealthMonitor,
    /// `history.csv` and the energy balance.
    pub history: History,
    /// `events.csv` and the counts.
    pub events: Events,
    /// `sensors.csv`.
    pub sensors: Sensors,
    /// The snapshots.
    pub snapshots: SnapshotSchedule,
    /// The peaks of the channels and the load cells.
    pub peaks: Peaks,
}

impl Observers {
    /// Opens them for `model` in the run folder `out`, going on from the checkpoint `resumed`.
    pub fn open(model: &Model, out: &Path, resumed: Option<&Checkpoint>) -> Result<Self, RunError> {
        let rows = |k: usize| resumed.map(|c| c.rows[k]);
        let mut health = HealthMonitor::new(model);
        if let Some(c) = resumed {
            health.set_largest_work(c.largest_work);
        }
        let energy = resumed.map_or_else(Default::default, |c| c.energy.clone());
        let history = History::open(out, model, energy, rows(0))?;
        let counts = resumed.map_or_else(Default::default, |c| c.counts);
        let events = Events::open(out, counts, rows(1))?;
        let sensors = Sensors::open(out, model, rows(2))?;
        let next = resumed.map_or(0, |c| c.next_snap);
        let snapshots = SnapshotSchedule::open(out, model, next, resumed.map(|c| c.snapshots))?;
        let peaks = match resumed {
            Some(c) => {
                let cells = LoadCells::from_parts(c.cells.clone());
                Peaks::new(model, Some(c.peaks.clone()), Some(cells))
            }
            None => Peaks::new(model, None, None),
        };
        Ok(Observers {
            health,
            history,
            events,
            sensors,
            snapshots,
            peaks,
        })
    }

    /// Writes what the CSV files hold back.
    pub fn flush(&mut self) -> Result<(), RunError> {
        [
            &mut self.history.file,
            &mut self.events.file,
            &mut self.sensors.file,
        ]
        .into_iter()
        .try_for_each(|f| f.flush())
    }

    /// Checkpoint number `generation` of `state`, before its step, with the solver's last
    /// contact forces and the observers' state (their files flushed).
    pub fn checkpoint<'s>(
        &self,
        state: &'s State,
        solver: &Solver,
        generation: u64,
        wall_seconds: f64,
    ) -> Checkpoint<&'s State> {
        Checkpoint {
            state,
            platen_force: solver.measures.platen_force.clone(),
            platen_moment: solver.measures.platen_moment.clone(),
            largest_work: self.health.largest_work(),
            counts: self.events.counts,
            peaks: self.peaks.peaks.clone(),
            cells: self.peaks.cells.parts(),
            energy: self.history.energy.clone(),
            next_snap: self.snapshots.next,
            snapshots: self.snapshots.written(),
            rows: [
                self.history.file.rows,
                self.events.file.rows,
                self.sensors.file.rows,
            ],
            generation,
            wall_seconds,
        }
    }

    /// Takes what step `s` measured (`m`; the state after it): its bar events, sensor readings
    /// and peaks, and at a history row (`measure`) the row, with the files flushed.
    pub fn record(
        &mut self,
        model: &Model,
        s: u64,
        state: &State,
        m: &StepMeasures,
        events: &[BarEvent],
        measure: bool,
    ) -> Result<(), RunError> {
        self.events.record(model, events)?;
        self.sensors.record(model, s, m)?;
        // peaks at t_n (mean_displacement steps back from the x_{n+1} the state holds)
        self.peaks.record(model, state, m, measure);
        if measure {
            let (cells, counts) = (&self.peaks.cells, &self.events.counts);
            self.history.record(model, state, m, cells, counts)?;
            self.flush()?;
        }
        Ok(())
    }

    /// The health checks of the step (and of the row, with the row's scan of the nodes).
    pub fn check(
        &mut self,
        model: &Model,
        state: &State,
        m: &StepMeasures,
        scan: Option<&NodeScan>,
    ) -> Option<Instability> {
        let health = &mut self.health;
        health
            .check_step(model, state, m)
            .or_else(|| scan.and_then(|scan| health.check_row(model, state, m, scan)))
    }
}
