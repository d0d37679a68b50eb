//! The immutable model built from a deck: per-bar constants
//! (`E·A` of Eqs. 1–2 with face/edge shares, perturbed `ℓ0` of Eq. 17, random `ε_p` of Eq. 13
//! from the `G_f` field, `ε_r = K_r·ε_p` of Eqs. 14–15, region factors), lumped masses (Eq. 3),
//! the sensors, and the time step (its stability bound, theory.md §3, is estimated in
//! `crate::model::stability`). The build runs in stages, each a function of its own: the lattice, the
//! material's constants, the perturbed positions, the bars' constants, the boundaries and loads
//! (`crate::loading::boundary`), sensors, gauges and platens, the time step, and last the renumbering.

pub(crate) mod cut;
pub mod derived;
pub(crate) mod scan;
mod stability;

use crate::deck::{Deck, DirectionDeck, TimeStepDeck};
use crate::error::ModelError;
use crate::geometry::lattice::BarType;
use crate::geometry::lattice::{in_box, Lattice, GEOMETRY_TOLERANCE};
use crate::geometry::nodeset;
use crate::geometry::random::{perturb, rng, Stream, WeibullField};
use crate::loading::boundary::{AppliedLoad, Boundary, Constraints, PrescribedNode};
use crate::loading::gauge::Gauge;
use crate::loading::platen::Platen;
use crate::loading::time_function::TimeFunction;
use crate::material::MaterialParams;
use crate::model::cut::SweepCut;

/// An operation on each of the model's arrays of the bars ([`Model::each_bar_array`]).
pub trait BarArrayOp {
    /// Applies the operation to one array of the bars.
    fn apply<T: Copy>(&mut self, v: &mut Vec<T>);
}

/// A virtual AE sensor.
#[derive(Clone, Debug)]
pub struct Sensor {
    /// Column name.
    pub name: String,
    /// The surface node it sits on.
    pub node: u32,
    /// Unit direction of the recorded acceleration.
    pub direction: [f64; 3],
}

/// The model: everything that does not change during a run.
#[derive(Clone)]
pub struct Model {
    /// The deck it was built from (overrides applied).
    pub deck: Deck,
    /// Derived material constants.
    pub material: MaterialParams,
    /// The ideal lattice: its positions (freed on a process of a run over several, as only the
    /// build reads them: `crate::parallel::held`), bar types and area shares in the sweep's numbering.
    /// Its bars were moved into [`Model::bar_nodes`] (its `bars` is empty, so that the largest
    /// array of the model is not held twice), and what only the build reads of its nodes (their
    /// kinds, mass shares and surface normals) is freed: those are empty too.
    pub lattice: Lattice,
    /// Initial (perturbed) node positions, m.
    pub x0: Vec<[f64; 3]>,
    /// Lumped nodal masses, kg.
    pub mass: Vec<f64>,
    /// Bar end nodes, the first below the second; bars sorted by first node, then second
    /// (the solver's sweep order, see [`Model::build`]'s numbering). This and every other
    /// array of the bars (here, in the lattice and in the state) holds the bars
    /// [`Model::held_bars`], all of them but on a process of a run over several
    /// (`crate::parallel::held`), and is indexed from the first of them ([`Model::local_bars`]).
    pub bar_nodes: Vec<[u32; 2]>,
    /// `E·A` of each bar, N.
    pub ea: Vec<f64>,
    /// Initial length `ℓ0`, m.
    pub l0: Vec<f64>,
    /// `1/ℓ0`, 1/m: the strain is `ℓ·(1/ℓ0) − 1` ([`crate::solver::State::bar_strain_force`]).
    pub inv_l0: Vec<f64>,
    /// Critical strain `ε_p` of each bar.
    pub critical_strain: Vec<f64>,
    /// Limit strain `ε_r = K_r·ε_p` of each bar.
    pub limit_strain: Vec<f64>,
    /// Young's modulus of each bar, Pa, the random field's value; empty when `E` is not random
    /// (every bar has the deck's): read it with [`Model::bar_young_modulus`].
    pub young_modulus: Vec<f64>,
    /// Per node: bit c set if component c is not integrated (prescribed or plane strain).
    pub constrained: Vec<u8>,
    /// Nodes with prescribed components, in boundary then node order.
    pub prescribed: Vec<PrescribedNode>,
    /// Time functions of the prescribed motions.
    pub time_functions: Vec<TimeFunction>,
    /// Named boundaries.
    pub boundaries: Vec<Boundary>,
    /// Applied loads.
    pub loads: Vec<AppliedLoad>,
    /// Sensors.
    pub sensors: Vec<Sensor>,
    /// Platens, rollers and jaws.
    pub platens: Vec<Platen>,
    /// Gauges.
    pub gauges: Vec<Gauge>,
    /// Damping `D_f`, 1/s.
    pub damping: f64,
    /// Stiffness-proportional damping `β`, s.
    pub stiffness_damping: f64,
    /// Time step, s.
    pub time_step: f64,
    /// Estimated stability limit `2/ω_max`, s.
    pub stable_time_step: f64,
    /// The rigorous but pessimistic Gershgorin bound, s.
    pub gershgorin_time_step: f64,
    /// Number of steps of the run.
    pub steps: u64,
    /// Power iterations the stable-step estimate took.
    pub power_iterations: usize,
    /// What `ldem check` and the run warn about (a sensor far from the point asked for, …).
    pub warnings: Vec<String>,
    /// The diagonal of the lattice's bounding box, m: the specimen's size, the scale of the
    /// health checks (read after the build instead of the lattice's positions, which a process
    /// of a run over several frees: `crate::parallel::held`).
    pub size: f64,
    /// The cut of the sweep into chunks, made from all the bars.
    pub cut: SweepCut,
    /// The first bar held ([`Model::held_bars`]).
    pub first_held_bar: usize,
    /// What `model.json` says of all the bars (counts by type, the random fields as
    /// realised), kept when process 0 gives up the others' bars; `None` while it holds them
    /// all (`crate::model::derived` computes it from them), and on the other processes of a run over
    /// several, which write no `model.json` and never see all the bars' constants.
    pub all_bars: Option<crate::model::derived::AllBars>,
}

/// Fraction of the P-wave speed a free node may reach (the run-health check, `crate::run::health`, says why).
pub const SPEED_FRACTION_OF_CP: f64 = 0.05;
/// Multiple of the fastest prescribed motion a free node may reach.
pub const SPEED_FACTOR_OF_MOTION: f64 = 10.0;
/// Kinetic energy allowed as a multiple of the largest external work so far.
pub const KINETIC_FACTOR_OF_WORK: f64 = 1.5;

/// Prescribed speeds above this fraction of `sqrt(E/ρ)` draw a warning: a quasi-static test
/// loads at well under a thousandth of the P-wave speed (the presets at 1e-3 to 1e-2 m/s).
pub const QUASI_STATIC_FRACTION_OF_CP: f64 = 0.01;

/// Bytes per bar and per node of the whole block of modules that building and running a model
/// take at most, beside [`RUN_BASE_BYTES`]: the model's and the state's arrays (see
/// [`Model::memory_estimate_bytes`]) plus the lattice and the copies of the renumbering during
/// the build. 1.2–1.7 times the measured peaks of the presets and of the bench lattice
/// (docs/performance.md, "Memory").
const BUILD_BYTES_PER_BAR: u128 = 90;
const BUILD_BYTES_PER_NODE: u128 = 250;

/// Bytes per bar of the whole block of modules that a process other than 0 of a run over
/// several needs at most beside its nodes' ([`BUILD_BYTES_PER_NODE`]): the lattice's bars
/// (end nodes, type, area share) and the sort of their renumbering while it builds the model
/// without the bars' constants (`crate::parallel::held`), and after it [`HELD_BYTES_PER_BAR`] for each of
/// the bars it keeps, about one `N`-th of them. With the nodes, twice the measured peak of
/// process 1 of `mpirun -n 2 ldem bench --modules 120x60x60` (673 against 312 MB:
/// docs/performance.md), as [`BUILD_BYTES_PER_BAR`] is 1.2–1.7 times one process's.
const PART_BYTES_PER_BAR: u128 = 24;
/// See [`PART_BYTES_PER_BAR`]: the bars' constants, end nodes, type and state a process keeps,
/// and their share of the solver's layout.
const HELD_BYTES_PER_BAR: u128 = 72;

/// The resident memory of `ldem run` before a model: the program, its libraries and threads.
pub const RUN_BASE_BYTES: usize = 8_500_000;
/// Peak resident bytes of a run per bar and per node: the model's arrays (bar nodes, E·A,
/// lengths, strains, type, area share; the lattice kept with it), the state (largest strain,
/// bar state; positions, velocities), the solver's layout, the snapshots' displacements and bar
/// types (their other fields are computed as they are written) and the transient copies of the
/// build. Calibrated on the measured peak (`/usr/bin/time -v ldem run`,
/// 20 snapshots) of the demo, Brazilian disk, notched beam and shear plate: docs/performance.md.
pub const RUN_BYTES_PER_BAR: usize = 87;
/// See [`RUN_BYTES_PER_BAR`].
pub const RUN_BYTES_PER_NODE: usize = 90;
/// Bytes per bar more when Young's modulus is random: its value per bar is kept.
pub const RUN_BYTES_PER_RANDOM_E: usize = 8;

/// The memory the machine has free, bytes (`MemAvailable` of `/proc/meminfo`; `None` elsewhere).
fn available_memory() -> Option<u128> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Refuses, before anything is allocated, a lattice whose nodes or bars cannot be numbered in
/// 32 bits or whose build would need more memory than the machine has free: the counts of
/// [`size_bound`] in integer arithmetic that cannot overflow.
pub fn check_size(deck: &Deck) -> Result<(), ModelError> {
    check_size_shared(deck, [1, 1])
}

/// The same for `sharing` processes on this machine of a run over `processes` (`mpirun -n N`
/// puts several on one): one of them counted as process 0, which builds the whole model, and
/// the others as processes that build it without the bars' constants and keep the bars of
/// their own part (`PART_BYTES_PER_BAR`, `crate::parallel::held`); all of them read the machine's
/// free memory before any allocates.
pub fn check_size_shared(deck: &Deck, [sharing, processes]: [usize; 2]) -> Result<(), ModelError> {
    let [nx, ny, nz] = deck.lattice.modules.map(|n| n as u128);
    let [nodes, bars] = size_bound(deck);
    let base = RUN_BASE_BYTES as u128 + nodes * BUILD_BYTES_PER_NODE;
    let one = base + bars * BUILD_BYTES_PER_BAR;
    let (sharing, processes) = (sharing.max(1) as u128, processes.max(1) as u128);
    let part = base + bars * PART_BYTES_PER_BAR + bars * HELD_BYTES_PER_BAR / processes;
    let need = one + (sharing - 1) * part;
    let what = format!(
        "{nx} x {ny} x {nz} modules: up to {nodes} nodes and {bars} bars, about {:.3e} bytes",
        one as f64
    );
    if nodes >= u32::MAX as u128 || bars >= u32::MAX as u128 {
        return Err(ModelError::invalid(
            "lattice.modules",
            format!("{what}; ldem numbers nodes and bars in 32 bits (at most 4.29e9): use fewer modules"),
        ));
    }
    match available_memory() {
        Some(free) if need > free => Err(too_large_for(&what, free, [sharing, part, need])),
        _ => Ok(()),
    }
}

/// The refusal of a lattice that needs more than the `free` bytes of this machine, `need` in
/// all for its `sharing` processes, `part` for each but process 0.
fn too_large_for(what: &str, free: u128, [sharing, part, need]: [u128; 3]) -> ModelError {
    let (free, part, need) = (free as f64, part as f64, need as f64);
    let message = if sharing == 1 {
        format!(
            "{what}, more than the {free:.3e} bytes this machine has free: use fewer or larger \
             modules (memory grows with the cube of 1/module_length)"
        )
    } else {
        format!(
            "{what} for process 0, which builds the whole model, and about {part:.3e} for each \
             of the {} other processes of this run on this machine, which build their parts: \
             {need:.3e} bytes in all, more than the {free:.3e} bytes it has free: run fewer \
             processes on each machine and give each more --threads (the run's files are the \
             same), or use fewer or larger modules",
            sharing - 1
        )
    };
    ModelError::invalid("lattice.modules", message)
}

/// The most nodes and bars the lattice of `deck` can have: a node per kept corner and module
/// centre, and per module at most its 8 centre bars, 3 centre-to-centre bars and 3 edges per
/// corner. The modules and corners are those its shape keeps (counted on the grid, so that a
/// disk cut from a large block is sized as the disk), or the whole block's when the grid is
/// too large to count (`geometry::lattice::COUNTED_MODULES`); cuts only remove bars.
pub fn size_bound(deck: &Deck) -> [u128; 2] {
    let [nx, ny, nz] = deck.lattice.modules.map(|n| n as u128);
    let block = [nx * ny * nz, (nx + 1) * (ny + 1) * (nz + 1)];
    let [modules, corners] = crate::geometry::lattice::kept_size(&deck.lattice).unwrap_or(block);
    [corners + modules, 14 * modules + 3 * corners]
}

/// Seconds a bar of the lattice takes to build, on one core: about 4 µs on the machine of
/// docs/performance.md ("Left undone"), most of it the power iterations of the stable step.
pub const BUILD_SECONDS_PER_BAR: f64 = 4e-6;

/// Most steps a run may take: at 1e10 steps even a 100-bar model runs for days.
pub const MAX_STEPS: f64 = 1e10;

/// `round(duration/Δt)`; refused when the step is not a positive finite number no longer than
/// the duration (a modulus or density out of all proportion makes it NaN or astronomically
/// long) or the count exceeds [`MAX_STEPS`].
fn step_count(duration: f64, dt: f64) -> Result<u64, ModelError> {
    if !(dt.is_finite() && dt > 0.0 && dt <= duration) {
        return Err(ModelError::Unstable(format!(
            "the time step is {dt:e} s for a duration of {duration:e} s: check \
             material.young_modulus, material.density and solver.time_step, which set it"
        )));
    }
    let steps = (duration / dt).round().max(1.0);
    if steps > MAX_STEPS {
        return Err(ModelError::invalid(
            "solver.duration",
            format!(
                "{duration:e} s at a step of {dt:.4e} s is {steps:.3e} steps, more than the \
                 {MAX_STEPS:e} ldem runs: shorten the duration or coarsen the lattice"
            ),
        ));
    }
    Ok(steps as u64)
}

/// A sensor placed on the surface node nearest to `at`: a warning when that node lies farther
/// than one module length from `at`, an error when farther than the specimen's size (the
/// diagonal of its bounding box: a position in mm instead of m, say).
fn sensor_distance_check(
    lattice: &Lattice,
    key: &str,
    name: &str,
    at: [f64; 3],
    node: u32,
) -> Result<Option<String>, ModelError> {
    let p = lattice.positions[node as usize];
    let dist = (0..3).map(|c| (p[c] - at[c]).powi(2)).sum::<f64>().sqrt();
    let size = lattice.diagonal();
    let l = lattice.module_length;
    if dist > size {
        return Err(ModelError::invalid(
            key,
            format!(
                "sensor {name} at {at:?} m is {dist:.4e} m from the nearest surface node, farther \
                 than the specimen's size ({size:.4e} m); positions are in metres"
            ),
        ));
    }
    Ok((dist > l).then(|| {
        format!(
            "{key}: sensor {name} sits on the surface node at {p:?} m, {dist:.4e} m from the \
             point asked for, more than one module length ({l:e} m)"
        )
    }))
}

/// Fewest power iterations of the stable-step estimate (the fixed count of earlier versions).
pub const POWER_MIN_ITERATIONS: usize = 100;
/// Most power iterations; past them the Gershgorin bound is used.
pub const POWER_MAX_ITERATIONS: usize = 5000;
/// Iterations over which the Rayleigh quotient's growth is measured.
pub const POWER_WINDOW: usize = 20;
/// Relative growth of the Rayleigh quotient over [`POWER_WINDOW`] iterations below which the
/// estimate has converged: 1e-4, fifty times below the 5 % margin the step carries.
pub const POWER_TOLERANCE: f64 = 1e-4;

/// Fraction of the estimated stability limit taken by `time_step = "auto"`.
pub const AUTO_STEP_FRACTION: f64 = 0.9;

/// The virtual sensors of `deck`, each on the surface node nearest to its point, and the
/// warnings of sensors placed more than a module length from their point.
fn sensors(deck: &Deck, lattice: &Lattice) -> Result<(Vec<Sensor>, Vec<String>), ModelError> {
    let mut sensors = Vec::new();
    let mut warnings = Vec::new();
    for (si, sd) in deck.sensor.iter().enumerate() {
        let key = format!("sensor[{si}].at");
        let node = nodeset::nearest(lattice, sd.at, |n| lattice.surface_normal[n] != [0.0; 3])
            .ok_or_else(|| ModelError::invalid(&key, "the lattice has no surface node"))?;
        if let Some(w) = sensor_distance_check(lattice, &key, &sd.name, sd.at, node)? {
            warnings.push(w);
        }
        let direction = match &sd.direction {
            DirectionDeck::Vector(v) => crate::deck::platen::unit(&key, *v)?,
            DirectionDeck::Keyword(_) => lattice.surface_normal[node as usize],
        };
        sensors.push(Sensor {
            name: sd.name.clone(),
            node,
            direction,
        });
    }
    Ok((sensors, warnings))
}

/// The lattice of `deck` with its shape and cuts applied; refused when they keep no module or
/// no bar.
fn kept_lattice(deck: &Deck) -> Result<Lattice, ModelError> {
    let lattice = Lattice::build(&deck.lattice);
    if lattice.modules == 0 {
        return Err(ModelError::invalid(
            "lattice.shape",
            "keeps no module of the block: check its centre and size against lattice.modules × module_length",
        ));
    }
    if lattice.bars.is_empty() {
        return Err(ModelError::invalid(
            "lattice.cut",
            "the cuts remove every bar of the lattice: check their boxes",
        ));
    }
    Ok(lattice)
}

/// The bar-type constants of `deck`'s material (Eqs. 1–2, 12–16), with `d_eq` given or from
/// the mean critical strain (Eq. 12); refused when a bar type would have `K_r < 1` (Eq. 16).
fn material_params(deck: &Deck) -> Result<MaterialParams, ModelError> {
    let (m, l) = (&deck.material, deck.lattice.module_length);
    let e = m.young_modulus;
    let d_eq = match (m.d_eq, m.critical_strain) {
        (Some(d), _) => d,
        (None, Some(eps)) => m.fracture_energy / (e * eps * eps),
        _ => unreachable!("validated"),
    };
    let material = MaterialParams::new(l, e, m.poisson_ratio, m.fracture_energy, d_eq);
    material.check_stability(l)?;
    Ok(material)
}

/// The initial positions: the lattice perturbed (Eq. 17), drawn for every node in the
/// lattice's order, then the nodes of unperturbed regions put back on the ideal lattice (so the
/// rest of the mesh is the same realisation with or without such a region).
fn perturbed_positions(deck: &Deck, lattice: &Lattice) -> Vec<[f64; 3]> {
    let (m, l) = (&deck.material, deck.lattice.module_length);
    let mut x0 = lattice.positions.clone();
    let draws = rng(deck.solver.seed, Stream::Perturbation);
    perturb(&mut x0, m.mesh_perturbation_cv, l, draws);
    let tol = GEOMETRY_TOLERANCE * l;
    for r in m.region.iter().filter(|r| r.unperturbed) {
        for (x, p) in x0.iter_mut().zip(&lattice.positions) {
            if in_box(*p, &r.bounds, tol) {
                *x = *p;
            }
        }
    }
    x0
}

/// `1/ℓ0` of each of the lengths `l0` ([`Model::inv_l0`]).
pub fn inverse_lengths(l0: &[f64]) -> Vec<f64> {
    l0.iter().map(|l| 1.0 / l).collect()
}

/// The per-bar constants, in the lattice's bar order (none: `default`).
#[derive(Default)]
struct BarConstants {
    /// `E·A` with the face/edge shares (Eqs. 1–2), N.
    ea: Vec<f64>,
    /// Length between the perturbed nodes (Eq. 17), m.
    l0: Vec<f64>,
    /// `ε_p` (Eq. 13, times the regions' factors).
    eps_p: Vec<f64>,
    /// `ε_r = K_r·ε_p` (Eqs. 14–15).
    eps_r: Vec<f64>,
    /// Young's modulus of the field, Pa; empty when it is not random.
    young: Vec<f64>,
}

impl BarConstants {
    /// The constants of `lattice`'s bars; the random fields of `G_f` and `E` are evaluated at
    /// the ideal midpoints (Eq. 18 of theory.md §5), the lengths between the nodes `x0`.
    fn of(deck: &Deck, lattice: &Lattice, material: &MaterialParams, x0: &[[f64; 3]]) -> Self {
        let m = &deck.material;
        let origin = lattice.bounding_box()[0];
        let field = |mean, cv, stream| {
            let (c, length) = (m.correlation, m.correlation_length);
            WeibullField::new(mean, cv, c, length, origin, deck.solver.seed, stream)
        };
        let gf_bars = field(
            m.fracture_energy,
            m.fracture_energy_cv,
            Stream::FractureEnergy,
        )
        .bar_values(lattice);
        let e_bars =
            field(m.young_modulus, m.young_modulus_cv, Stream::YoungModulus).bar_values(lattice);
        let (d_eq, tol) = (
            material.d_eq_m,
            GEOMETRY_TOLERANCE * deck.lattice.module_length,
        );
        let nb = lattice.bars.len();
        let mut c = BarConstants {
            ea: Vec::with_capacity(nb),
            l0: Vec::with_capacity(nb),
            eps_p: Vec::with_capacity(nb),
            eps_r: Vec::with_capacity(nb),
            young: Vec::new(),
        };
        for (b, &[na, nb_]) in lattice.bars.iter().enumerate() {
            let mid = lattice.bar_midpoint(b);
            let p = material.of(lattice.bar_type[b]);
            let (e_bar, gf_bar) = (e_bars[b], gf_bars[b]);
            c.ea.push(e_bar * p.area_m2 * lattice.area_factor(b));
            let (qa, qb) = (x0[na as usize], x0[nb_ as usize]);
            c.l0.push(
                ((qb[0] - qa[0]).powi(2) + (qb[1] - qa[1]).powi(2) + (qb[2] - qa[2]).powi(2))
                    .sqrt(),
            );
            let mut ep = (gf_bar / (d_eq * e_bar)).sqrt();
            for r in &m.region {
                if in_box(mid, &r.bounds, tol) {
                    ep *= r.critical_strain_factor;
                }
            }
            c.eps_p.push(ep);
            c.eps_r.push(p.kr * ep);
        }
        // the field's values are Young's modulus of each bar, kept when they differ; those of
        // G_f are spent (freed here, before the stable-step estimate, which is the peak of the
        // build's memory), as a bar's G_f is d_eq·E·ε_p² (Model::bar_fracture_energy)
        if m.young_modulus_cv > 0.0 {
            c.young = e_bars;
        }
        c
    }
}

impl Model {
    /// Builds and checks the model of a validated deck.
    ///
    /// Numbering: the random fields, the mesh perturbation and the time step are drawn in the
    /// lattice's own order (corners, then centres, then bars by type); then nodes are renumbered
    /// plane by plane across the lattice's longest axis (corner and centre planes interleaved)
    /// and bars oriented from their lower to their higher node and sorted by first node, so
    /// that the solver's sweep reads positions and accumulates forces within a band of about two
    /// planes of nodes (see [`crate::solver`]). Every node- and bar-indexed field, node set,
    /// sensor and load is renumbered with them, so all outputs use this one numbering.
    pub fn build(deck: &Deck) -> Result<Model, ModelError> {
        Model::build_stages(deck, true)
    }

    /// The model of `deck` without its bars' constants (`E·A`, `ℓ0`, `1/ℓ0`, `ε_p`, `ε_r`, `E`:
    /// empty) and its time step (zero): the lattice, its numbering and cut, the nodes and
    /// everything built from them. What a process of a run over several builds, which gets the
    /// constants of its own bars and the time step from process 0 (`crate::parallel::held`): it draws no
    /// random field and makes no stable-step estimate, so that its peak of memory is the
    /// lattice's.
    pub fn build_without_bar_constants(deck: &Deck) -> Result<Model, ModelError> {
        Model::build_stages(deck, false)
    }

    /// [`Model::build`], with the bars' constants and the time step when `constants`.
    fn build_stages(deck: &Deck, constants: bool) -> Result<Model, ModelError> {
        deck.validate()?;
        check_size(deck)?;
        let mut lattice = kept_lattice(deck)?;
        let material = material_params(deck)?;
        let x0 = perturbed_positions(deck, &lattice);
        let l = deck.lattice.module_length;
        let density = deck.material.density;
        let mass: Vec<f64> = (lattice.mass_share.iter())
            .map(|s| s * density * l * l * l)
            .collect();
        let bars = if constants {
            BarConstants::of(deck, &lattice, &material, &x0)
        } else {
            BarConstants::default()
        };
        let Constraints {
            constrained,
            prescribed,
            time_functions,
            boundaries,
        } = crate::loading::boundary::constraints(deck, &lattice, &x0)?;
        let loads = crate::loading::boundary::loads(deck, &lattice)?;
        let (sensors, mut warnings) = sensors(deck, &lattice)?;
        let gauges = deck
            .gauge
            .iter()
            .enumerate()
            .map(|(i, g)| Gauge::build(i, g, &lattice))
            .collect::<Result<Vec<_>, _>>()?;
        let gauge_names: Vec<String> = gauges.iter().map(|g| g.name.clone()).collect();
        let platens = (0..deck.platen.len())
            .map(|i| Platen::build(i, deck, &lattice, &x0, &mass, &gauge_names))
            .collect::<Result<Vec<_>, _>>()?;
        warnings.extend(crate::loading::platen::crowding_warning(&platens, &x0));
        let (duration, l) = (deck.solver.duration, deck.lattice.module_length);
        warnings.extend(crate::loading::platen_travel::travel_warnings(
            &platens, duration, l,
        ));
        warnings.extend(lattice.empty_cuts.iter().map(|i| {
            format!(
                "lattice.cut[{i}] removes no bar: its box {:?} lies outside the body (or only \
                 where an earlier cut removed the bars)",
                deck.lattice.cut[*i].bounds
            )
        }));
        let bar_nodes = std::mem::take(&mut lattice.bars);
        // what only the build reads of the nodes, spent: freed before the stable-step estimate,
        // the peak of the build's memory
        lattice.node_kind = Vec::new();
        lattice.mass_share = Vec::new();
        lattice.surface_normal = Vec::new();
        let size = lattice.diagonal();
        let mut model = Model {
            deck: deck.clone(),
            material,
            lattice,
            x0,
            mass,
            bar_nodes,
            ea: bars.ea,
            inv_l0: inverse_lengths(&bars.l0),
            l0: bars.l0,
            critical_strain: bars.eps_p,
            limit_strain: bars.eps_r,
            young_modulus: bars.young,
            constrained,
            prescribed,
            time_functions,
            boundaries,
            loads,
            sensors,
            platens,
            gauges,
            damping: deck.solver.damping,
            stiffness_damping: deck.solver.stiffness_damping,
            time_step: 0.0,
            stable_time_step: 0.0,
            gershgorin_time_step: 0.0,
            steps: 0,
            power_iterations: 0,
            warnings,
            size,
            cut: SweepCut::default(),
            first_held_bar: 0,
            all_bars: None,
        };
        if constants {
            model.choose_time_step()?;
        }
        // Last, so that the random fields, the perturbation and the time step stay those drawn
        // in the lattice's own numbering; the sweep's numbering is applied to the finished model.
        model.renumber();
        model.cut = SweepCut::of(&model.bar_nodes, model.nodes(), deck.solver.sweep_chunks);
        crate::sys::give_back_freed_memory();
        Ok(model)
    }

    /// The stable step (theory.md §3: estimated by power iterations, with the Gershgorin bound
    /// beside it, both reduced for stiffness damping), the run's step (`"auto"`: a fraction
    /// [`AUTO_STEP_FRACTION`] of it; a given one refused above it) and the number of steps, with
    /// the warnings of more snapshots than steps and of an impact-speed motion.
    fn choose_time_step(&mut self) -> Result<(), ModelError> {
        let (undamped, iterations) = self.estimate_stable_time_step(self.deck.solver.seed);
        self.power_iterations = iterations;
        self.stable_time_step = self.with_stiffness_damping(undamped);
        self.gershgorin_time_step = self.with_stiffness_damping(self.gershgorin_bound());
        self.time_step = match self.deck.solver.time_step {
            TimeStepDeck::Value(dt) => {
                if dt > self.stable_time_step {
                    return Err(ModelError::Unstable(format!(
                        "solver.time_step = {dt:.4e} s is above the stability limit {:.4e} s \
                         (2/ω_max of this lattice, less with solver.stiffness_damping); use at \
                         most that, or \"auto\" ({:.4e} s)",
                        self.stable_time_step,
                        AUTO_STEP_FRACTION * self.stable_time_step
                    )));
                }
                dt
            }
            TimeStepDeck::Keyword(_) => AUTO_STEP_FRACTION * self.stable_time_step,
        };
        self.steps = step_count(self.deck.solver.duration, self.time_step)?;
        if self.deck.output.snapshots as u64 > self.steps {
            self.warnings.push(format!(
                "output.snapshots = {} is more than the run's {} steps: one snapshot is written \
                 at every step",
                self.deck.output.snapshots, self.steps
            ));
        }
        let m = &self.deck.material;
        let c_p = (m.young_modulus / m.density).sqrt();
        let v = self.fastest_prescribed_speed();
        if v > QUASI_STATIC_FRACTION_OF_CP * c_p {
            self.warnings.push(format!(
                "a prescribed motion reaches {v:.4e} m/s, {:.1} % of the P-wave speed \
                 sqrt(E/ρ) = {c_p:.4e} m/s: an impact, not a quasi-static test",
                100.0 * v / c_p
            ));
        }
        Ok(())
    }

    /// The largest speed a free node (or a platen) may reach before the run calls it a
    /// runaway, m/s: 5 % of the P-wave speed, or 10 times the fastest prescribed motion of a
    /// node or a platen (`crate::run::health`).
    pub fn speed_limit(&self) -> f64 {
        let m = &self.deck.material;
        let c_p = (m.young_modulus / m.density).sqrt();
        let platens = self.platens.iter().filter_map(|p| match &p.drive {
            crate::loading::platen::Drive::Prescribed(Some(f)) => Some(f.max_rate()),
            _ => None,
        });
        let motion = platens.fold(self.fastest_prescribed_speed(), f64::max);
        (SPEED_FRACTION_OF_CP * c_p).max(SPEED_FACTOR_OF_MOTION * motion)
    }

    /// The fastest prescribed motion of any node component, m/s.
    pub fn fastest_prescribed_speed(&self) -> f64 {
        self.prescribed
            .iter()
            .flat_map(|p| &p.dofs)
            .filter_map(|d| {
                d.function
                    .map(|f| d.scale.abs() * self.time_functions[f].max_rate())
            })
            .fold(0.0, f64::max)
    }

    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.x0.len()
    }

    /// Number of bars of the model, all of them (this process may hold fewer:
    /// [`Model::held_bars`], which sizes the arrays of the bars).
    pub fn bars(&self) -> usize {
        self.cut.bars()
    }

    /// The bars whose arrays this process holds, in the numbering of all bars: all of them,
    /// but on a process of a run over several, which holds those of its own chunks.
    pub fn held_bars(&self) -> std::ops::Range<usize> {
        self.first_held_bar..self.first_held_bar + self.bar_nodes.len()
    }

    /// The indices into the arrays of the bars of the bars `bars` (numbered among all), which
    /// this process holds.
    pub fn local_bars(&self, bars: std::ops::Range<usize>) -> std::ops::Range<usize> {
        let held = self.held_bars();
        if bars.is_empty() {
            return 0..0;
        }
        assert!(
            held.start <= bars.start && bars.end <= held.end,
            "bars {bars:?} not held ({held:?})"
        );
        bars.start - held.start..bars.end - held.start
    }

    /// Young's modulus of bar `b` (an index into the arrays of the bars held), Pa: the random
    /// field's value, or the deck's `E`.
    pub fn bar_young_modulus(&self, b: usize) -> f64 {
        if self.young_modulus.is_empty() {
            self.deck.material.young_modulus
        } else {
            self.young_modulus[b]
        }
    }

    /// Specific fracture energy of bar `b` (an index into the arrays of the bars held),
    /// `G_f = d_eq·E·ε_p²` (Eq. 12), N/m: the random field's value, times the square of a
    /// region's critical-strain factor.
    pub fn bar_fracture_energy(&self, b: usize) -> f64 {
        let ep = self.critical_strain[b];
        self.material.d_eq_m * self.bar_young_modulus(b) * ep * ep
    }

    /// The type of bar `b` (an index into the arrays of the bars held).
    pub fn bar_type(&self, b: usize) -> BarType {
        self.lattice.bar_type[b]
    }

    /// Renumbers nodes along the lattice planes and sorts bars by their lower node (see
    /// [`Model::build`]), permuting every node- and bar-indexed field.
    fn renumber(&mut self) {
        let nn = self.nodes();
        let l = self.lattice.module_length;
        let r = self.lattice.rotation;
        // Lattice coordinates (the rotation undone), doubled so that corner and centre nodes
        // lie on one integer grid.
        let q: Vec<[f64; 3]> = self
            .lattice
            .positions
            .iter()
            .map(|p| {
                [
                    r[0][0] * p[0] + r[1][0] * p[1] + r[2][0] * p[2],
                    r[0][1] * p[0] + r[1][1] * p[1] + r[2][1] * p[2],
                    r[0][2] * p[0] + r[1][2] * p[1] + r[2][2] * p[2],
                ]
            })
            .collect();
        let mut lo = [f64::INFINITY; 3];
        for p in &q {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
            }
        }
        let keys: Vec<[i64; 3]> = q
            .iter()
            .map(|p| std::array::from_fn(|i| ((p[i] - lo[i]) * 2.0 / l).round() as i64))
            .collect();
        let mut extent = [0i64; 3];
        for k in &keys {
            for i in 0..3 {
                extent[i] = extent[i].max(k[i]);
            }
        }
        // slowest along the longest axis, fastest along the shortest
        let mut axes = [0usize, 1, 2];
        axes.sort_by_key(|&a| std::cmp::Reverse(extent[a]));
        let mut new_to_old: Vec<u32> = (0..nn as u32).collect();
        new_to_old.sort_by_key(|&n| {
            let k = keys[n as usize];
            (k[axes[0]], k[axes[1]], k[axes[2]], n)
        });
        let mut old_to_new = vec![0u32; nn];
        for (new, &old) in new_to_old.iter().enumerate() {
            old_to_new[old as usize] = new as u32;
        }
        // (an array left empty, as Young's modulus when it is not random, stays so)
        fn permute<T: Copy>(v: &mut Vec<T>, new_to_old: &[u32]) {
            if v.is_empty() {
                return;
            }
            let p: Vec<T> = new_to_old.iter().map(|&o| v[o as usize]).collect();
            *v = p;
        }
        let lat = &mut self.lattice;
        permute(&mut lat.positions, &new_to_old);
        permute(&mut self.x0, &new_to_old);
        permute(&mut self.mass, &new_to_old);
        permute(&mut self.constrained, &new_to_old);
        let map = |n: &mut u32| *n = old_to_new[*n as usize];
        for b in &mut self.boundaries {
            b.nodes.iter_mut().for_each(map);
            b.nodes.sort_unstable();
        }
        for p in &mut self.prescribed {
            map(&mut p.node);
        }
        // boundary, then node order
        self.prescribed.sort_by_key(|p| (p.boundary, p.node));
        for ld in &mut self.loads {
            ld.nodes.iter_mut().for_each(map);
        }
        for s in &mut self.sensors {
            map(&mut s.node);
        }
        for p in &mut self.platens {
            p.renumber(&old_to_new);
        }
        for g in &mut self.gauges {
            g.renumber(&old_to_new);
        }
        // Bars: lower node first, sorted by (first, second).
        for b in self.bar_nodes.iter_mut() {
            let (a, c) = (old_to_new[b[0] as usize], old_to_new[b[1] as usize]);
            *b = [a.min(c), a.max(c)];
        }
        let mut bar_order: Vec<u32> = (0..self.bar_nodes.len() as u32).collect();
        bar_order.sort_by_key(|&b| {
            let [a, c] = self.bar_nodes[b as usize];
            ((a as u64) << 32) | c as u64
        });
        struct Permute<'a>(&'a [u32]);
        impl BarArrayOp for Permute<'_> {
            fn apply<T: Copy>(&mut self, v: &mut Vec<T>) {
                permute(v, self.0)
            }
        }
        self.each_bar_array(&mut Permute(&bar_order));
    }

    /// Applies `op` to each of the model's arrays of the bars (end nodes, type, area share,
    /// `E·A`, `ℓ0`, `1/ℓ0`, `ε_p`, `ε_r`, `E`; one left empty too): the one list of them, for
    /// what changes them all alike (the renumbering, `crate::parallel::held`).
    pub fn each_bar_array(&mut self, op: &mut impl BarArrayOp) {
        op.apply(&mut self.bar_nodes);
        op.apply(&mut self.lattice.bar_type);
        op.apply(&mut self.lattice.area_quarters);
        op.apply(&mut self.ea);
        op.apply(&mut self.l0);
        op.apply(&mut self.inv_l0);
        op.apply(&mut self.critical_strain);
        op.apply(&mut self.limit_strain);
        op.apply(&mut self.young_modulus);
    }

    /// The peak resident memory of `ldem run` on this model, bytes, an estimate
    /// ([`RUN_BYTES_PER_BAR`], [`RUN_BYTES_PER_RANDOM_E`]).
    pub fn memory_estimate_bytes(&self) -> usize {
        let per_bar =
            RUN_BYTES_PER_BAR + RUN_BYTES_PER_RANDOM_E * !self.young_modulus.is_empty() as usize;
        RUN_BASE_BYTES + per_bar * self.bars() + RUN_BYTES_PER_NODE * self.nodes()
    }
}

#[cfg(test)]
mod tests {
    /// Processes of one run on one machine each need memory: a lattice that fits the machine's
    /// free memory for one process is refused for as many processes as make at least twice
    /// that memory (each needs more than the program's base, `RUN_BASE_BYTES`; twice is
    /// more than enough for the free memory read twice to differ), with a message that names
    /// the processes and what to do; for one it is not.
    #[test]
    fn a_lattice_for_too_many_processes_on_one_machine_is_refused() {
        let Some(free) = super::available_memory() else {
            return; // no /proc/meminfo: nothing to compare with
        };
        let deck =
            crate::deck::Deck::parse(include_str!("../../tests/decks/tiny_tension.toml"), &[])
                .expect("deck");
        assert!(super::check_size_shared(&deck, [1, 1]).is_ok());
        let sharing = (2 * free / super::RUN_BASE_BYTES as u128 + 1) as usize;
        let e = super::check_size_shared(&deck, [sharing, sharing])
            .expect_err("refused")
            .to_string();
        assert!(
            e.contains("lattice.modules")
                && e.contains(&format!("each of the {} other processes", sharing - 1))
                && e.contains("--threads"),
            "{e}"
        );
    }
}
