//! Reading one run folder: every input file is optional, and each one that is missing, empty or
//! cut short adds a problem instead of stopping the report.

use ldem_format::{read_csv, read_problem, AeSummary, Table};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The bar events of `events.csv`, as columns.
#[derive(Debug, Clone, Default)]
pub struct Events {
    pub time: Vec<f64>,
    pub t_norm: Vec<f64>,
    pub rupture: Vec<bool>,
    pub diagonal: Vec<bool>,
    pub pos: Vec<[f64; 3]>,
    pub eps: Vec<f64>,
    pub energy: Vec<f64>,
}

impl Events {
    pub fn len(&self) -> usize {
        self.time.len()
    }
}

/// The load–displacement curve of the loaded boundary, signs chosen so both are positive.
#[derive(Debug, Clone)]
pub struct LoadCurve {
    pub channel: String,
    /// Whether the channel is a `[[platen]]` (else a `[[boundary]]`).
    pub platen: bool,
    /// The gauge `disp` is the reading of, instead of the channel's own displacement.
    pub against: Option<String>,
    /// "x", "y" or "z"
    pub component: char,
    pub time: Vec<f64>,
    pub disp: Vec<f64>,
    pub force: Vec<f64>,
}

impl LoadCurve {
    /// Index of the peak force.
    pub fn peak(&self) -> Option<usize> {
        let mut best: Option<usize> = None;
        for (i, f) in self.force.iter().enumerate() {
            if f.is_finite() && best.is_none_or(|b| *f > self.force[b]) {
                best = Some(i);
            }
        }
        best
    }
}

/// Files of the AE analysis (`RUN_DIR/ae/`), when present.
#[derive(Debug, Clone, Default)]
pub struct AeData {
    pub hits: Option<Table>,
    pub bvalue: Option<Table>,
    pub cumulative: Option<Table>,
    /// `ae_summary.json`, when it could be read into its structure.
    pub summary: Option<AeSummary>,
    /// `located_events.csv` and `catalogue_events.csv`, when they could be read (optional: a
    /// figure that needs them says so).
    pub located: Option<Table>,
    pub catalogue: Option<Table>,
}

/// The tables of `ae/`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AeFile {
    Hits,
    Bvalue,
    Cumulative,
}

impl AeFile {
    pub const ALL: [AeFile; 3] = [AeFile::Hits, AeFile::Bvalue, AeFile::Cumulative];

    /// The file name in `ae/`.
    pub fn name(self) -> &'static str {
        match self {
            AeFile::Hits => "hits.csv",
            AeFile::Bvalue => "bvalue_time.csv",
            AeFile::Cumulative => "cumulative.csv",
        }
    }

    /// The columns read as text, and those the file must have.
    fn columns(self) -> (&'static [&'static str], &'static [&'static str]) {
        match self {
            AeFile::Hits => (&["sensor", "class"], &[]),
            AeFile::Bvalue => (&["source"], &["window_end_time_s", "b"]),
            AeFile::Cumulative => (&["source"], &["time_s", "cumulative_hits"]),
        }
    }
}

impl AeData {
    /// The table read from `file`, if it could be read.
    pub fn table(&self, file: AeFile) -> Option<&Table> {
        match file {
            AeFile::Hits => self.hits.as_ref(),
            AeFile::Bvalue => self.bvalue.as_ref(),
            AeFile::Cumulative => self.cumulative.as_ref(),
        }
    }
}

/// Everything read from one run folder.
#[derive(Debug, Clone)]
pub struct Run {
    pub dir: PathBuf,
    pub label: String,
    pub summary: Option<Value>,
    pub model: Option<Value>,
    pub history: Option<Table>,
    pub events: Option<Events>,
    pub sensors: Option<Table>,
    /// `(time, path)` of each snapshot file that exists
    pub snapshots: Vec<(f64, PathBuf)>,
    /// Whether the deck asked for snapshots (`output.snapshots` above 0, or no readable deck):
    /// a run with `output.snapshots = 0` has none, and that is no problem.
    pub snapshots_asked: bool,
    pub ae: Option<AeData>,
    pub load: Option<LoadCurve>,
    /// the time that `t_norm` divides by
    pub t_ref: Option<f64>,
    /// Whether the folder is a laboratory test's AE analysis, not a run.
    pub laboratory: bool,
    pub problems: Vec<String>,
}

fn read_json(dir: &Path, name: &str, problems: &mut Vec<String>) -> Option<Value> {
    let text = std::fs::read_to_string(dir.join(name))
        .map_err(|e| problems.push(read_problem(name, &e)))
        .ok()?;
    let value = serde_json::from_str::<Value>(&text)
        .map_err(|e| {
            problems.push(format!(
                "{} unreadable ({}): its values are not shown",
                name, e
            ))
        })
        .ok()?;
    // a file of a newer major format is not read: its keys may mean something else
    ldem_format::json::check_value(name, &value)
        .map_err(|e| problems.push(format!("{e}: its values are not shown")))
        .ok()?;
    Some(value)
}

/// The `title = "..."` of a deck, read without a TOML library: the first top-level `title` key.
pub fn deck_title(text: &str) -> Option<String> {
    for line in text.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            return None; // past the top-level keys
        }
        let Some(rest) = l.strip_prefix("title") else {
            continue;
        };
        let rest = rest.trim_start();
        let Some(rest) = rest.strip_prefix('=') else {
            continue;
        };
        let rest = rest.trim();
        let (q, body) = match rest.chars().next()? {
            '"' => ('"', &rest[1..]),
            '\'' => ('\'', &rest[1..]),
            _ => return None,
        };
        let mut out = String::new();
        let mut chars = body.chars();
        while let Some(c) = chars.next() {
            if c == q {
                return Some(out);
            }
            if c == '\\' && q == '"' {
                match chars.next() {
                    Some('n') => out.push('\n'),
                    Some('t') => out.push('\t'),
                    Some(o) => out.push(o),
                    None => break,
                }
            } else {
                out.push(c);
            }
        }
        return None;
    }
    None
}

fn events_from(t: &Table) -> Events {
    let n = t.rows;
    let col = |name: &str| {
        t.col(name)
            .map(|c| c.to_vec())
            .unwrap_or_else(|| vec![f64::NAN; n])
    };
    let time = col("time_s");
    let t_norm = col("t_norm");
    let x = col("x_m");
    let y = col("y_m");
    let z = col("z_m");
    let eps = col("critical_strain");
    let energy = col("energy_j");
    // whether the text column `name` is `value` (any case), row by row
    let is = |name: &str, value: &str| -> Vec<bool> {
        match t.text(name) {
            Some(k) => k.iter().map(|s| s.eq_ignore_ascii_case(value)).collect(),
            None => vec![false; n],
        }
    };
    let rupture = is("kind", "rupture");
    let diagonal = is("type", "diagonal");
    let pos = (0..n).map(|i| [x[i], y[i], z[i]]).collect();
    Events {
        time,
        t_norm,
        rupture,
        diagonal,
        pos,
        eps,
        energy,
    }
}

/// Boundary names of a history table: NAME for which `NAME_fx` exists.
pub fn boundaries(h: &Table) -> Vec<String> {
    h.names
        .iter()
        .filter_map(|n| n.strip_suffix("_fx").map(|s| s.to_string()))
        .collect()
}

/// The objects of the array `key` of model.json (`boundaries`, `platens`), none without it.
fn model_list<'r>(run: &'r Run, key: &str) -> &'r [serde_json::Value] {
    run.model
        .as_ref()
        .and_then(|m| m.get(key))
        .and_then(|p| p.as_array())
        .map_or(&[], |v| v.as_slice())
}

/// The `name` of a model.json object.
fn name_of(v: &serde_json::Value) -> Option<&str> {
    v.get("name").and_then(|n| n.as_str())
}

/// Platens of model.json that move (any drive but `fixed`): loaded channels, as boundaries with
/// a prescribed motion are.
fn moving_platens(run: &Run) -> Vec<String> {
    model_list(run, "platens")
        .iter()
        .filter(|p| p.get("drive").and_then(|d| d.as_str()) != Some("fixed"))
        .filter_map(|p| name_of(p).map(String::from))
        .collect()
}

fn load_curve(
    run: &Run,
    channel_opt: Option<&str>,
    problems: &mut Vec<String>,
) -> Option<LoadCurve> {
    let h = run.history.as_ref()?;
    let names = boundaries(h);
    if names.is_empty() {
        problems.push("history.csv has no boundary force columns (NAME_fx): no load curve".into());
        return None;
    }
    let channel = choose_channel(run, h, &names, channel_opt, problems);
    let comp = largest_component(h, &channel);
    let f = h.col(&format!("{}_f{}", channel, comp))?;
    let time = h
        .col("time_s")
        .map(|c| c.to_vec())
        .unwrap_or_else(|| (0..h.rows).map(|i| i as f64).collect());
    let sf = sign_of_extreme(f);
    let force: Vec<f64> = f.iter().map(|v| v * sf).collect();
    let disp = match h.col(&format!("{}_u{}", channel, comp)) {
        Some(u) => {
            let su = sign_of_extreme(u);
            u.iter().map(|v| v * su).collect()
        }
        None => {
            problems.push(format!(
                "history.csv has no {}_u{}: load plotted against time",
                channel, comp
            ));
            time.clone()
        }
    };
    let platen = model_list(run, "platens")
        .iter()
        .any(|p| name_of(p) == Some(channel.as_str()));
    Some(LoadCurve {
        channel,
        platen,
        against: None,
        component: comp,
        time,
        disp,
        force,
    })
}

/// The channel of the load curve among the boundaries `names` of `h`: the one asked for, else
/// the moving one with the largest peak in `summary.json`, else the most loaded in `h`.
fn choose_channel(
    run: &Run,
    h: &Table,
    names: &[String],
    channel_opt: Option<&str>,
    problems: &mut Vec<String>,
) -> String {
    if let Some(c) = channel_opt {
        if names.iter().any(|n| n == c) {
            return c.to_string();
        }
        problems.push(format!(
            "channel {:?} is not a boundary of history.csv (it has {}): used the most loaded one",
            c,
            names.join(", ")
        ));
    }
    let moving = moving_channels(run, names);
    if let Some(ch) = run
        .summary
        .as_ref()
        .and_then(|s| s.get("channels"))
        .and_then(|c| c.as_object())
    {
        let mut best: Option<(String, f64)> = None;
        for (name, v) in ch {
            let p = v
                .get("peak_force_n")
                .and_then(|p| p.as_f64())
                .unwrap_or(f64::NAN);
            if names.contains(name)
                && (moving.is_empty() || moving.contains(name))
                && p.is_finite()
                && best.as_ref().is_none_or(|b| p.abs() > b.1)
            {
                best = Some((name.clone(), p.abs()));
            }
        }
        if let Some(b) = best {
            return b.0;
        }
    }
    let max_abs = |name: &str| -> f64 {
        ["fx", "fy", "fz"]
            .iter()
            .filter_map(|c| h.col(&format!("{}_{}", name, c)))
            .flat_map(|c| c.iter())
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    names
        .iter()
        .max_by(|a, b| max_abs(a).total_cmp(&max_abs(b)))
        .cloned()
        .unwrap_or_default()
}

/// The loaded channels among `names`: boundaries with a prescribed motion (model.json: a
/// non-zero motion_direction) and moving platens; a fixed support reacts with the same force
/// but does not move.
fn moving_channels(run: &Run, names: &[String]) -> Vec<String> {
    model_list(run, "boundaries")
        .iter()
        .filter(|b| {
            b.get("motion_direction")
                .and_then(|d| d.as_array())
                .is_some_and(|d| d.iter().any(|x| x.as_f64().is_some_and(|v| v != 0.0)))
        })
        .filter_map(|b| name_of(b).map(String::from))
        .filter(|n| names.contains(n))
        .chain(
            moving_platens(run)
                .into_iter()
                .filter(|n| names.contains(n)),
        )
        .collect()
}

/// The component of `channel`'s force in `h` with the largest magnitude (y when none has one).
fn largest_component(h: &Table, channel: &str) -> char {
    let mut comp = 'y';
    let mut best = -1.0;
    for c in ['x', 'y', 'z'] {
        if let Some(col) = h.col(&format!("{}_f{}", channel, c)) {
            let m = col
                .iter()
                .filter(|v| v.is_finite())
                .fold(0.0f64, |m, v| m.max(v.abs()));
            if m > best {
                best = m;
                comp = c;
            }
        }
    }
    comp
}

/// The sign of the finite value of `v` with the largest magnitude (+1 when none).
fn sign_of_extreme(v: &[f64]) -> f64 {
    let mut best = 0.0f64;
    for x in v.iter().filter(|x| x.is_finite()) {
        if x.abs() > best.abs() {
            best = *x;
        }
    }
    if best < 0.0 {
        -1.0
    } else {
        1.0
    }
}

/// The reading of gauge `g` in a history table: `g_d` of a relative gauge, or the magnitude of
/// `g_ux, g_uy, g_uz` of a mean-displacement one.
fn gauge_reading(h: &Table, g: &str) -> Option<Vec<f64>> {
    if let Some(d) = h.col(&format!("{g}_d")) {
        return Some(d.to_vec());
    }
    let c: Vec<&[f64]> = ["ux", "uy", "uz"]
        .iter()
        .map(|k| h.col(&format!("{g}_{k}")))
        .collect::<Option<_>>()?;
    Some(
        (0..c[0].len())
            .map(|i| (c[0][i].powi(2) + c[1][i].powi(2) + c[2][i].powi(2)).sqrt())
            .collect(),
    )
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    Some(v[v.len() / 2])
}

/// Reads a run folder, or the folder of a laboratory test's analysis (`ldem ae analyze
/// --pridb`: only `ae/`). Never fails: what cannot be read becomes a problem.
pub fn load_run(dir: &Path, channel: Option<&str>, against: Option<&str>) -> Run {
    if let Some(run) = load_laboratory(dir) {
        return run;
    }
    let mut problems = Vec::new();
    // `unfinished` is the folder's bookkeeping while the report itself is being drawn (it
    // lists "report"), not a result of the run: left out of the report's table
    let summary = read_json(dir, "summary.json", &mut problems).map(|mut v| {
        v.as_object_mut().map(|o| o.remove("unfinished"));
        v
    });
    let model = read_json(dir, "model.json", &mut problems);
    let deck = std::fs::read_to_string(dir.join("deck.toml")).ok();
    let label = run_label(dir, deck.as_deref(), &mut problems);
    let mut h = read_csv(dir, "history.csv", &[], &["time_s"]);
    problems.append(&mut h.problems);
    let mut e = read_csv(dir, "events.csv", &["kind", "type"], &["time_s"]);
    problems.append(&mut e.problems);
    let events = e.table.as_ref().map(events_from);
    let mut s = read_csv(dir, "sensors.csv", &[], &["time_s"]);
    problems.append(&mut s.problems);
    problems.extend(empty_history(h.table.as_ref()));
    problems.extend(non_finite_sensors(s.table.as_ref()));
    let snapshots_asked = deck.as_deref().is_none_or(deck_asks_snapshots);
    let snapshots = match snapshots_asked {
        true => read_snapshots(dir, &mut problems),
        false => Vec::new(),
    };
    let ae = read_ae(&dir.join("ae"), &mut problems);
    let mut run = Run {
        dir: dir.to_path_buf(),
        label,
        summary,
        model,
        history: h.table,
        events,
        sensors: s.table,
        snapshots,
        snapshots_asked,
        ae,
        load: None,
        t_ref: None,
        laboratory: false,
        problems: Vec::new(),
    };
    run.load = load_curve(&run, channel, &mut problems);
    against_gauge(&mut run, against, &mut problems);
    run.t_ref = reference_time(&run);
    run.problems = problems;
    run
}

/// The folder of a laboratory test's AE analysis, whose `ae/ae_summary.json` names its
/// `laboratory` files: its AE tables only (a laboratory test has none of a run's files), named
/// after its `.pridb`, its times normalised by the test's end. `None` for any other folder.
fn load_laboratory(dir: &Path) -> Option<Run> {
    let lab = AeSummary::laboratory_of(dir)?;
    let mut problems = Vec::new();
    let ae = read_ae(&dir.join("ae"), &mut problems);
    let name = lab.pridb.file_name().map_or_else(
        || lab.pridb.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    Some(Run {
        dir: dir.to_path_buf(),
        label: format!("laboratory: {name}"),
        summary: None,
        model: None,
        history: None,
        events: None,
        sensors: None,
        snapshots: Vec::new(),
        snapshots_asked: false,
        ae,
        load: None,
        t_ref: lab.end_time_s.is_finite().then_some(lab.end_time_s),
        laboratory: true,
        problems,
    })
}

/// The problem of a `history.csv` that holds its header only: no row was recorded, so the
/// load and energy figures are empty.
fn empty_history(h: Option<&Table>) -> Option<String> {
    (h?.rows == 0).then(|| {
        "history.csv holds its header only, no row: the run stopped before its first history \
         row (or the file was cut); the load and energy figures are empty"
            .into()
    })
}

/// The problems of `sensors.csv`'s channels that hold a value that is not finite (NaN or
/// infinite: a run that went wrong, or a file edited), each named with the count.
fn non_finite_sensors(s: Option<&Table>) -> Vec<String> {
    let Some(s) = s else { return Vec::new() };
    (s.names.iter().zip(&s.cols).skip(1))
        .filter_map(|(name, col)| {
            let bad = col.iter().filter(|v| !v.is_finite()).count();
            (bad > 0).then(|| {
                format!(
                    "sensors.csv: channel {name} is not finite (NaN or infinite) in {bad} of its \
                     {} rows (a run that went wrong, or an edited file): its AE-signal figure \
                     cannot show them",
                    s.rows
                )
            })
        })
        .collect()
}

/// The run's name: its deck's title, else its folder's name.
fn run_label(dir: &Path, deck: Option<&str>, problems: &mut Vec<String>) -> String {
    let folder_name = dir
        .canonicalize()
        .ok()
        .and_then(|p| p.file_name().map(|s| s.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string());
    match deck {
        Some(t) => deck_title(t)
            .filter(|s| !s.trim().is_empty())
            .unwrap_or(folder_name),
        None => {
            problems.push("deck.toml missing: the run is named after its folder".into());
            folder_name
        }
    }
}

/// False when the run's deck (the text of its `deck.toml`) sets `output.snapshots = 0`; true
/// otherwise, also when it is no valid TOML (a missing deck is a problem of its own,
/// [`run_label`]).
fn deck_asks_snapshots(text: &str) -> bool {
    let Ok(deck) = text.parse::<toml::Table>() else {
        return true;
    };
    let asked = deck
        .get("output")
        .and_then(|o| o.get("snapshots"))
        .and_then(|n| n.as_integer());
    asked != Some(0)
}

/// The snapshots of `snapshots.pvd` that are on disk, as (time, file).
fn read_snapshots(dir: &Path, problems: &mut Vec<String>) -> Vec<(f64, PathBuf)> {
    let mut snapshots = Vec::new();
    let pvd = dir.join("snapshots.pvd");
    if !pvd.exists() {
        problems.push("snapshots.pvd missing".into());
        return snapshots;
    }
    match ldem_vtk::read_pvd(&pvd) {
        Ok(list) => {
            let mut missing = 0;
            for (t, f) in list {
                let p = dir.join(&f);
                if p.exists() {
                    snapshots.push((t, p));
                } else {
                    missing += 1;
                }
            }
            if missing > 0 {
                problems.push(format!(
                    "snapshots.pvd names {} snapshot files that are missing",
                    missing
                ));
            }
        }
        Err(err) => problems.push(format!("{}", err)),
    }
    snapshots
}

/// The AE analysis of the folder `ae_dir`, if there is one.
fn read_ae(ae_dir: &Path, problems: &mut Vec<String>) -> Option<AeData> {
    if !ae_dir.is_dir() {
        return None;
    }
    let mut ae_problems = Vec::new();
    let [hits, bvalue, cumulative] = AeFile::ALL.map(|f| {
        let (text, required) = f.columns();
        let mut l = read_csv(ae_dir, f.name(), text, required);
        ae_problems.append(&mut l.problems);
        l.table
    });
    let summary = read_json(ae_dir, "ae_summary.json", &mut ae_problems).and_then(|v| {
        serde_json::from_value(v)
            .map_err(|e| {
                ae_problems.push(format!(
                    "ae_summary.json unreadable ({e}): its units and RA–AF slope are not used"
                ))
            })
            .ok()
    });
    problems.extend(ae_problems.into_iter().map(|p| format!("ae/{}", p)));
    let optional = |name: &str| read_csv(ae_dir, name, &[], &["x_m", "y_m"]).table;
    Some(AeData {
        hits,
        bvalue,
        cumulative,
        summary,
        located: optional("located_events.csv"),
        catalogue: optional("catalogue_events.csv"),
    })
}

/// The load against a gauge: the one asked for, or the deck's `output.load_against`.
fn against_gauge(run: &mut Run, against: Option<&str>, problems: &mut Vec<String>) {
    let gauge = against.map(String::from).or_else(|| {
        run.model
            .as_ref()
            .and_then(|m| m.get("load_against"))
            .and_then(|g| g.as_str())
            .map(String::from)
    });
    if let (Some(g), Some(curve)) = (gauge, run.load.as_mut()) {
        match run.history.as_ref().and_then(|h| gauge_reading(h, &g)) {
            Some(d) => {
                curve.disp = d;
                curve.against = Some(g);
            }
            None => problems.push(format!(
                "history.csv has no gauge {g:?} (NAME_d or NAME_ux): the load is plotted against \
                 the displacement of its channel"
            )),
        }
    }
}

/// The time that normalizes the run's times: the median of `t / t_norm` over the bar events,
/// else the simulated time.
fn reference_time(run: &Run) -> Option<f64> {
    run.events
        .as_ref()
        .and_then(|e| {
            median(
                e.time
                    .iter()
                    .zip(&e.t_norm)
                    .filter(|(_, tn)| **tn > 1e-9)
                    .map(|(t, tn)| t / tn)
                    .take(10_000)
                    .collect(),
            )
        })
        .or_else(|| {
            run.summary
                .as_ref()
                .and_then(|s| s.get("simulated_time_s"))
                .and_then(|v| v.as_f64())
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deck_titles() {
        assert_eq!(
            deck_title("title = \"Brazilian \\\"0\\\"\"\n[lattice]\n"),
            Some("Brazilian \"0\"".into())
        );
        assert_eq!(deck_title("# c\ntitle='a b'  # x\n"), Some("a b".into()));
        assert_eq!(deck_title("[lattice]\ntitle = \"no\"\n"), None);
        assert_eq!(deck_title("titles = 3\n"), None);
    }

    /// A run folder without `snapshots.pvd`: a problem when its deck asks for snapshots (by
    /// default or with a number), none when it sets `output.snapshots = 0`.
    #[test]
    fn a_run_without_snapshots_is_a_problem_only_if_its_deck_asked_for_them() {
        let dir = ldem_scratch::Scratch::new("report-no-snapshots");
        let missing = |deck: &str| {
            std::fs::write(dir.join("deck.toml"), deck).unwrap();
            let run = load_run(&dir, None, None);
            let flagged = run.problems.iter().any(|p| p == "snapshots.pvd missing");
            (run.snapshots_asked, flagged)
        };
        assert_eq!(missing("title = \"a\"\n"), (true, true));
        assert_eq!(missing("[output]\nsnapshots = 4\n"), (true, true));
        assert_eq!(missing("[output]\nsnapshots = 0\n"), (false, false));
    }
}

#[cfg(test)]
mod gauge_tests {
    use super::load_run;

    /// A run folder whose history has a gauge `g`: the load is plotted against `g_d` when asked
    /// (`--against g`) or when model.json says `load_against = "g"`, and an unknown gauge is a
    /// problem that leaves the channel's own displacement.
    #[test]
    fn the_load_can_be_plotted_against_a_gauge() {
        let dir = ldem_scratch::Scratch::new("report-gauge");
        let mut h = String::from("time_s,top_ux,top_uy,top_uz,top_fx,top_fy,top_fz,g_d\n");
        for i in 0..5 {
            let t = i as f64 * 1e-3;
            h += &format!(
                "{t},0,{},0,0,{},0,{}\n",
                -1e-6 * i as f64,
                -10.0 * i as f64,
                3e-7 * i as f64
            );
        }
        std::fs::write(dir.join("history.csv"), h).unwrap();
        let model = |extra: &str| {
            format!(
                r#"{{"boundaries": [{{"name": "top", "nodes": 4, "motion_direction": [0.0, 1.0, 0.0]}}]{extra}}}"#
            )
        };
        std::fs::write(dir.join("model.json"), model("")).unwrap();
        let own = load_run(&dir, None, None).load.unwrap();
        assert_eq!((own.against.clone(), own.disp[4]), (None, 4e-6));
        let asked = load_run(&dir, None, Some("g")).load.unwrap();
        assert_eq!(asked.against.as_deref(), Some("g"));
        assert!((asked.disp[4] - 1.2e-6).abs() < 1e-18);
        std::fs::write(dir.join("model.json"), model(r#", "load_against": "g""#)).unwrap();
        assert_eq!(
            load_run(&dir, None, None).load.unwrap().against.as_deref(),
            Some("g")
        );
        let run = load_run(&dir, None, Some("nope"));
        assert!(
            run.problems.iter().any(|p| p.contains("no gauge \"nope\"")),
            "{:?}",
            run.problems
        );
        assert_eq!(run.load.unwrap().disp[4], 4e-6);
    }
}
