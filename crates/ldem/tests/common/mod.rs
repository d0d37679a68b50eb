//! Helpers shared by the physics tests: decks from TOML text and small measurements.
#![allow(dead_code)]

use ldem::{BarEvent, Solver, State};
use ldem::{Deck, Model};

/// The material of most tests: a concrete with E = 30 GPa, ν = 0.25, ρ = 2400 kg/m³,
/// G_f = 90 N/m, ε_p = 1e-4 (d_eq = 0.3 m).
pub const CONCRETE: &str = "
[material]
young_modulus = 30e9
poisson_ratio = 0.25
density = 2400.0
fracture_energy = 90.0
critical_strain = 1e-4
";

/// A block of `n` modules of length `l` of [`CONCRETE`]; more material keys may follow.
pub fn block(n: [usize; 3], l: f64) -> String {
    format!(
        "[lattice]\nmodule_length = {l}\nmodules = [{}, {}, {}]\n{CONCRETE}",
        n[0], n[1], n[2]
    )
}

/// The z− face sliding on a support (u_z fixed) and the z+ face moved along z by `motion`
/// (a motion value of the deck, e.g. `{ velocity = 0.02 }`).
pub fn pulled_along_z(motion: &str) -> String {
    format!(
        "[[boundary]]\nname = \"bottom\"\nnodes = {{ face = \"z-\" }}\nuz = \"fixed\"\n[[boundary]]\nname = \"top\"\nnodes = {{ face = \"z+\" }}\nuz = {motion}\n"
    )
}

/// Builds the model of a deck given as TOML text.
pub fn model(toml: &str) -> Model {
    let deck = Deck::parse(toml, &[]).expect("test deck parses");
    Model::build(&deck).expect("test model builds")
}

/// Mean of one displacement component over the nodes whose ideal coordinate `axis` is `value`
/// (within 1e-9 m), among corner and centre nodes alike.
pub fn layer_mean_displacement(
    model: &Model,
    state: &State,
    axis: usize,
    value: f64,
    component: usize,
) -> f64 {
    let mut s = 0.0;
    let mut n = 0;
    for (i, p) in model.lattice.positions.iter().enumerate() {
        if (p[axis] - value).abs() < 1e-9 {
            s += state.displacement(model, i)[component];
            n += 1;
        }
    }
    assert!(n > 0, "no node at {axis} = {value}");
    s / n as f64
}

/// Runs `steps` steps, measuring energies every `every` steps; returns the events.
pub fn run_steps(solver: &mut Solver, state: &mut State, steps: usize) -> Vec<BarEvent> {
    let mut events = Vec::new();
    for _ in 0..steps {
        solver.step(state, false, &mut events);
    }
    events
}

/// A run's `history.csv`: its column names and its rows.
pub struct History {
    pub names: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl History {
    /// Reads `RUN_DIR/history.csv`.
    pub fn read(run_dir: &std::path::Path) -> History {
        let text = std::fs::read_to_string(run_dir.join("history.csv")).expect("history");
        let mut lines = text.lines();
        let names = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        History { names, rows }
    }

    /// The index of column `name`.
    pub fn col(&self, name: &str) -> usize {
        let k = self.names.iter().position(|n| n == name);
        k.unwrap_or_else(|| panic!("no column {name}"))
    }

    /// Column `name`, row by row.
    pub fn column(&self, name: &str) -> Vec<f64> {
        let k = self.col(name);
        self.rows.iter().map(|r| r[k]).collect()
    }
}
