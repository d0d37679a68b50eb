//! `ldem study STUDY.toml [--jobs N] [--out DIR]` (docs/user-guide.md, "Run a study"): one deck run
//! for every seed and every combination of the varied keys, each into `DIR/<case>/seed-<n>/`,
//! `--jobs` runs at a time sharing the cores; finished runs are skipped and interrupted ones
//! resumed from their checkpoints; then `DIR/study.csv` (one row per run) and `DIR/summary.csv`
//! (per case and metric: n, mean, standard deviation, CV and the 95 % confidence interval of the
//! mean, Student's t), and the study's figures and `DIR/report.html` (ldem-report's study module).

use anyhow::{bail, Context, Result};
use ldem::{run, RunOptions};
use ldem::{Deck, Model};
use serde::Deserialize;
use std::collections::{BTreeMap, VecDeque};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// Arguments of `ldem study`.
#[derive(clap::Args)]
pub struct StudyArgs {
    /// The study file (TOML).
    pub study: PathBuf,
    /// Runs at a time; the cores are shared among them.
    #[arg(long, default_value_t = 1)]
    pub jobs: usize,
    /// The study folder (default runs/<study file name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not draw the study's figures and report.html
    #[arg(long)]
    pub no_report: bool,
    /// Check every run's deck and list the runs, without running them or writing anything
    #[arg(long)]
    pub check: bool,
}

/// A study file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    #[serde(default)]
    title: Option<String>,
    /// A deck, relative to the study file.
    #[serde(default)]
    deck: Option<PathBuf>,
    /// Or a preset.
    #[serde(default)]
    preset: Option<String>,
    #[serde(default = "one_seed")]
    seeds: Vec<u64>,
    /// `--set` overrides of every run.
    #[serde(default)]
    set: Vec<String>,
    #[serde(default)]
    vary: Vec<Vary>,
}

fn one_seed() -> Vec<u64> {
    vec![1]
}

/// `[[vary]]`: a key that `--set` accepts and its values.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Vary {
    key: String,
    values: Vec<toml::Value>,
    /// Keys that change in step with `key`: one value for each of its values (a finer lattice
    /// with more modules, the same specimen).
    #[serde(default)]
    with: BTreeMap<String, Vec<toml::Value>>,
}

impl Vary {
    /// The `(key, value)` pairs of its `i`-th value: its key's, then those of `with`.
    fn pairs(&self, i: usize) -> impl Iterator<Item = (String, String)> + '_ {
        let first = (self.key.clone(), self.values[i].to_string());
        let companions = self
            .with
            .iter()
            .map(move |(k, v)| (k.clone(), v[i].to_string()));
        std::iter::once(first).chain(companions)
    }

    /// Its keys in the order of [`Vary::pairs`].
    fn keys(&self) -> impl Iterator<Item = String> + '_ {
        std::iter::once(self.key.clone()).chain(self.with.keys().cloned())
    }
}

/// One combination of the varied values: its folder name and `(key, value)` pairs.
struct Case {
    name: String,
    values: Vec<(String, String)>,
}

/// The cases of `vary`: the product of its lists, in order (one case, `base`, without any).
fn cases(vary: &[Vary]) -> Vec<Case> {
    let mut out = vec![Case {
        name: String::new(),
        values: Vec::new(),
    }];
    for v in vary {
        let short = v.key.rsplit('.').next().unwrap_or(&v.key);
        out = out
            .into_iter()
            .flat_map(|c| {
                v.values.iter().enumerate().map(move |(i, x)| {
                    let part = format!("{short}={}", x.to_string().trim_matches('"'));
                    Case {
                        name: if c.name.is_empty() {
                            part
                        } else {
                            format!("{}+{part}", c.name)
                        },
                        values: c.values.iter().cloned().chain(v.pairs(i)).collect(),
                    }
                })
            })
            .collect();
    }
    for c in &mut out {
        if c.name.is_empty() {
            c.name = "base".into();
        }
        c.name = c
            .name
            .chars()
            .map(|ch| {
                // no comma: the name is a field of study.csv
                if ch.is_ascii_alphanumeric() || "=+.-_".contains(ch) {
                    ch
                } else {
                    '_'
                }
            })
            .collect();
    }
    out
}

/// The key of a `[[vary]]` whose values are presets: each case runs its own preset.
const PRESET_KEY: &str = "preset";

/// The deck text of each case: the preset a `[[vary]] key = "preset"` gives it, else the
/// study's deck or preset.
fn case_decks(study: &StudyFile, file: &Path, cases: &[Case]) -> Result<Vec<String>> {
    if !study.vary.iter().any(|v| v.key == PRESET_KEY) {
        let text = deck_text(study, file)?;
        return Ok(vec![text; cases.len()]);
    }
    if study.deck.is_some() || study.preset.is_some() {
        bail!(
            "{}: [[vary]] key = \"preset\" gives each case its deck; leave out deck and preset",
            file.display()
        );
    }
    cases
        .iter()
        .map(|c| {
            let name = c
                .values
                .iter()
                .find(|v| v.0 == PRESET_KEY)
                .expect("varied")
                .1
                .trim_matches('"')
                .to_string();
            ldem::presets::find(&name).map(|p| p.text).with_context(|| {
                format!(
                    "{}: [[vary]] preset: no preset named \"{name}\" (ldem preset list)",
                    file.display()
                )
            })
        })
        .collect()
}

/// The deck text of the study and the folder its relative paths start from.
fn deck_text(study: &StudyFile, file: &Path) -> Result<String> {
    match (&study.deck, &study.preset) {
        (Some(d), None) => {
            let path = file.parent().unwrap_or(Path::new(".")).join(d);
            std::fs::read_to_string(&path)
                .with_context(|| format!("{}: deck = {}", file.display(), path.display()))
        }
        (None, Some(p)) => ldem::presets::find(p)
            .map(|p| p.text)
            .with_context(|| format!("{}: no preset named \"{p}\"", file.display())),
        _ => bail!(
            "{}: give deck = \"FILE\" or preset = \"NAME\", one of them",
            file.display()
        ),
    }
}

/// Runs `ldem study`; returns the exit status (130 when interrupted).
pub fn execute(args: StudyArgs) -> Result<i32> {
    let text = std::fs::read_to_string(&args.study)
        .with_context(|| format!("cannot read the study file {}", args.study.display()))?;
    let study: StudyFile =
        toml::from_str(&text).with_context(|| format!("in {}", args.study.display()))?;
    if study.seeds.is_empty() || study.vary.iter().any(|v| v.values.is_empty()) {
        bail!(
            "{}: seeds and every [[vary]] values must not be empty",
            args.study.display()
        );
    }
    for v in &study.vary {
        if let Some((k, _)) = v.with.iter().find(|(_, w)| w.len() != v.values.len()) {
            bail!(
                "{}: [[vary]] {}: with.\"{k}\" needs one value for each of its {} values",
                args.study.display(),
                v.key,
                v.values.len()
            );
        }
    }
    if args.jobs == 0 {
        bail!("--jobs 0: give the number of runs at a time, 1 or more");
    }
    let cases = cases(&study.vary);
    let decks = case_decks(&study, &args.study, &cases)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| crate::cmd_run::default_out(&args.study));
    // every run's deck is checked before the first starts
    let mut jobs = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        for &seed in &study.seeds {
            let sets = run_sets(&study, c, seed);
            Deck::parse(&decks[k], &sets).with_context(|| {
                format!("case {} seed {seed} of {}", c.name, args.study.display())
            })?;
            jobs.push((k, seed));
        }
    }
    if args.check {
        for (k, seed) in &jobs {
            println!("{}", run_dir(&out, &cases[*k], *seed).display());
        }
        eprintln!(
            "{}: {} runs, every deck checked; nothing run",
            args.study.display(),
            jobs.len()
        );
        return Ok(0);
    }
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let title = study.title.clone().unwrap_or_else(|| "study".into());
    eprintln!(
        "{title}: {} cases x {} seeds = {} runs, {} at a time -> {}",
        cases.len(),
        study.seeds.len(),
        jobs.len(),
        args.jobs,
        out.display()
    );
    run_all(&study, &decks, &cases, &jobs, &out, args.jobs, &interrupt)?;
    let rows = crate::study_table::write(
        &out,
        &study_keys(&study),
        &cases_values(&cases),
        &jobs,
        |k, s| run_dir(&out, &cases[k], s),
    )?;
    eprintln!(
        "wrote {}/study.csv ({rows} runs) and {}/summary.csv",
        out.display(),
        out.display()
    );
    if interrupt.load(Ordering::Relaxed) {
        return Ok(130);
    }
    if !args.no_report {
        let opts = ldem_report::ReportOptions::default();
        match ldem_report::study_report(&out, &title, &opts) {
            Ok(o) => crate::cmd_report::print_outcome(&o),
            Err(e) => {
                eprintln!("error: the study's report could not be drawn: {e}");
                return Ok(crate::cmd_run::EXIT_REPORT);
            }
        }
    }
    Ok(0)
}

fn study_keys(study: &StudyFile) -> Vec<String> {
    study.vary.iter().flat_map(Vary::keys).collect()
}

fn cases_values(cases: &[Case]) -> Vec<(String, Vec<String>)> {
    cases
        .iter()
        .map(|c| {
            (
                c.name.clone(),
                c.values.iter().map(|v| v.1.clone()).collect(),
            )
        })
        .collect()
}

/// The `--set` overrides of one run.
fn run_sets(study: &StudyFile, case: &Case, seed: u64) -> Vec<String> {
    study
        .set
        .iter()
        .cloned()
        .chain(
            case.values
                .iter()
                .filter(|(k, _)| k != PRESET_KEY)
                .map(|(k, v)| format!("{k}={v}")),
        )
        .chain([format!("solver.seed={seed}")])
        .collect()
}

fn run_dir(out: &Path, case: &Case, seed: u64) -> PathBuf {
    out.join(&case.name).join(format!("seed-{seed}"))
}

/// Whether the run folder holds a run that reached its end.
fn finished(dir: &Path) -> bool {
    ldem::format::Summary::read(dir)
        .is_ok_and(|s| s.completed && !dir.join("checkpoint.bin").exists())
}

/// Runs the jobs not yet finished, `jobs_at_once` at a time, with one line per run.
fn run_all(
    study: &StudyFile,
    decks: &[String],
    cases: &[Case],
    jobs: &[(usize, u64)],
    out: &Path,
    jobs_at_once: usize,
    interrupt: &Arc<AtomicBool>,
) -> Result<()> {
    let todo: VecDeque<(usize, u64)> = jobs
        .iter()
        .copied()
        .filter(|&(k, s)| !finished(&run_dir(out, &cases[k], s)))
        .collect();
    let skipped = jobs.len() - todo.len();
    if skipped > 0 {
        eprintln!("{skipped} runs already finished: skipped");
    }
    let total = todo.len();
    let cores = crate::cores::allowed_cores();
    let threads = (cores / jobs_at_once.min(total.max(1))).max(1);
    let queue = Mutex::new(todo);
    let done = Mutex::new((0usize, Vec::<String>::new()));
    let start = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..jobs_at_once.min(total) {
            scope.spawn(|| loop {
                if interrupt.load(Ordering::Relaxed) {
                    return;
                }
                let Some((k, seed)) = queue.lock().unwrap().pop_front() else {
                    return;
                };
                let dir = run_dir(out, &cases[k], seed);
                let line =
                    match one_run(study, &decks[k], &cases[k], seed, &dir, threads, interrupt) {
                        Ok(s) => s,
                        Err(e) => format!("error: {e:#}"),
                    };
                let mut d = done.lock().unwrap();
                d.0 += 1;
                let left = start.elapsed().as_secs_f64() / d.0 as f64 * (total - d.0) as f64;
                eprintln!(
                    "[{}/{total}] {} seed {seed}: {line}; about {:.1} min left",
                    d.0,
                    cases[k].name,
                    left / 60.0
                );
                if line.starts_with("error") {
                    d.1.push(format!("{} seed {seed}: {line}", cases[k].name));
                }
            });
        }
    });
    let errors = done.into_inner().unwrap().1;
    if !errors.is_empty() {
        bail!("{} runs failed:\n  {}", errors.len(), errors.join("\n  "));
    }
    Ok(())
}

/// One run of the study (resumed when it has a checkpoint), with its AE analysis for the
/// b-values; returns a line saying how it ended.
fn one_run(
    study: &StudyFile,
    deck: &str,
    case: &Case,
    seed: u64,
    dir: &Path,
    threads: usize,
    interrupt: &Arc<AtomicBool>,
) -> Result<String> {
    let model = Model::build(&Deck::parse(deck, &run_sets(study, case, seed))?)?;
    let opts = RunOptions {
        threads,
        interrupt: Some(interrupt.clone()),
        resume: dir.join("checkpoint.bin").exists(),
        ranks: None,
    };
    let s = run(&model, dir, &opts, &mut |_| {})?;
    if s.completed {
        let _ = ldem_ae::analyze::analyze_run(dir, &ldem_ae::analyze::AnalyzeOptions::default());
    }
    let peak = s
        .channels
        .values()
        .map(|c| c.peak_force_n)
        .fold(0.0f64, f64::max);
    Ok(format!(
        "{} after {:.4e} s, peak {:.4e} N, {:.0} s",
        s.stopped_by, s.simulated_time_s, peak, s.wall_seconds
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two varied keys give their product of cases, each named by both values joined with `+`
    /// and no comma (the name is a field of study.csv), in the order of the lists.
    #[test]
    fn two_varied_keys_name_their_cases_without_a_comma() {
        let vary = vec![
            Vary {
                key: "lattice.rotation_deg".into(),
                values: vec![toml::Value::Float(0.0), toml::Value::Float(30.0)],
                with: BTreeMap::new(),
            },
            Vary {
                key: "material.fracture_energy".into(),
                values: vec![toml::Value::Float(60.0)],
                with: BTreeMap::new(),
            },
        ];
        let names: Vec<String> = cases(&vary).into_iter().map(|c| c.name).collect();
        assert_eq!(
            names,
            [
                "rotation_deg=0.0+fracture_energy=60.0",
                "rotation_deg=30.0+fracture_energy=60.0"
            ]
        );
    }

    /// A key varied `with` another changes in step with it: one case per value, named by the
    /// first key alone, each run given both values, and study.csv's columns in that order.
    #[test]
    fn a_key_varied_with_another_changes_in_step() {
        let v: StudyFile = toml::from_str(
            r#"
            deck = "d.toml"
            [[vary]]
            key = "lattice.module_length"
            values = [6e-3, 3e-3]
            with = { "lattice.modules" = [[8, 16, 2], [16, 32, 4]] }
            "#,
        )
        .unwrap();
        let cases = cases(&v.vary);
        assert_eq!(cases.len(), 2);
        assert_eq!(cases[1].name, "module_length=0.003");
        let sets = run_sets(&v, &cases[1], 7);
        assert_eq!(
            sets,
            [
                "lattice.module_length=0.003",
                "lattice.modules=[16, 32, 4]",
                "solver.seed=7"
            ]
        );
        assert_eq!(study_keys(&v), ["lattice.module_length", "lattice.modules"]);
    }
}
