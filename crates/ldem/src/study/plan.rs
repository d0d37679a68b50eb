//! The plan of a study: its file (`[[vary]]` keys with their values, seeds, `--set`
//! overrides, a deck or a preset), the cases (the product of the varied values, each named for
//! its folder), each run's deck and overrides, checked before the first run starts.

use crate::deck::Deck;
use crate::study::StudyError;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A study file (docs/user-guide.md, "Run a study").
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    #[serde(default)]
    pub title: Option<String>,
    /// A deck, relative to the study file.
    #[serde(default)]
    pub deck: Option<PathBuf>,
    /// Or a preset.
    #[serde(default)]
    pub preset: Option<String>,
    #[serde(default = "one_seed")]
    pub seeds: Vec<u64>,
    /// `--set` overrides of every run.
    #[serde(default)]
    pub set: Vec<String>,
    #[serde(default)]
    pub vary: Vec<Vary>,
}

fn one_seed() -> Vec<u64> {
    vec![1]
}

/// `[[vary]]`: a key that `--set` accepts and its values.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vary {
    /// The key.
    pub key: String,
    /// Its values.
    pub values: Vec<toml::Value>,
    /// Keys that change in step with `key`: one value for each of its values (a finer lattice
    /// with more modules, the same specimen).
    #[serde(default)]
    pub with: BTreeMap<String, Vec<toml::Value>>,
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
pub struct Case {
    /// The folder name of its runs, and its name in study.csv.
    pub name: String,
    /// The varied keys and their values.
    pub values: Vec<(String, String)>,
}

/// The cases of `vary`: the product of its lists, in order (one case, `base`, without any).
pub fn cases(vary: &[Vary]) -> Vec<Case> {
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
fn case_decks(study: &StudyFile, file: &Path, cases: &[Case]) -> Result<Vec<String>, StudyError> {
    if !study.vary.iter().any(|v| v.key == PRESET_KEY) {
        let text = deck_text(study, file)?;
        return Ok(vec![text; cases.len()]);
    }
    if study.deck.is_some() || study.preset.is_some() {
        return Err(StudyError::Invalid(format!(
            "{}: [[vary]] key = \"preset\" gives each case its deck; leave out deck and preset",
            file.display()
        )));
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
            crate::presets::find(&name).map(|p| p.text).ok_or_else(|| {
                StudyError::Invalid(format!(
                    "{}: [[vary]] preset: no preset named \"{name}\" (ldem preset list)",
                    file.display()
                ))
            })
        })
        .collect()
}

/// The deck text of the study and the folder its relative paths start from.
fn deck_text(study: &StudyFile, file: &Path) -> Result<String, StudyError> {
    match (&study.deck, &study.preset) {
        (Some(d), None) => {
            let path = file.parent().unwrap_or(Path::new(".")).join(d);
            crate::deck::read_input(&path).map_err(|error| StudyError::Io {
                context: format!("{}: deck = {}", file.display(), path.display()),
                error,
            })
        }
        (None, Some(p)) => crate::presets::find(p).map(|p| p.text).ok_or_else(|| {
            StudyError::Invalid(format!("{}: no preset named \"{p}\"", file.display()))
        }),
        _ => Err(StudyError::Invalid(format!(
            "{}: give deck = \"FILE\" or preset = \"NAME\", one of them",
            file.display()
        ))),
    }
}

/// A study ready to run: its file, cases, each case's deck and the runs `(case, seed)`, every
/// run's deck checked.
pub struct Study {
    /// The study file's path.
    pub file: PathBuf,
    /// What it says.
    pub study: StudyFile,
    /// Its cases.
    pub cases: Vec<Case>,
    /// The deck text of each case.
    pub decks: Vec<String>,
    /// The runs, `(case index, seed)`, cases first.
    pub jobs: Vec<(usize, u64)>,
}

impl Study {
    /// Reads and checks the study file `file`: its values, every case's deck with every
    /// seed's overrides.
    pub fn load(file: &Path) -> Result<Study, StudyError> {
        let text = crate::deck::read_input(file).map_err(|error| StudyError::Io {
            context: format!("cannot read the study file {}", file.display()),
            error,
        })?;
        let study: StudyFile = toml::from_str(&text)
            .map_err(|e| StudyError::Invalid(format!("in {}: {e}", file.display())))?;
        check_lists(&study, file)?;
        check_seed_keys(&study, file)?;
        let cases = cases(&study.vary);
        check_distinct_folders(&study, &cases, file)?;
        let decks = case_decks(&study, file, &cases)?;
        let mut jobs = Vec::new();
        for (k, c) in cases.iter().enumerate() {
            for &seed in &study.seeds {
                Deck::parse(&decks[k], &run_sets(&study, c, seed)).map_err(|error| {
                    StudyError::Deck {
                        context: format!("case {} seed {seed} of {}", c.name, file.display()),
                        error,
                    }
                })?;
                jobs.push((k, seed));
            }
        }
        Ok(Study {
            file: file.to_path_buf(),
            study,
            cases,
            decks,
            jobs,
        })
    }

    /// The study's title (`study` without one).
    pub fn title(&self) -> String {
        self.study.title.clone().unwrap_or_else(|| "study".into())
    }
}

/// Refuses empty lists of seeds or values, and a `with` list of another length than its key's.
fn check_lists(study: &StudyFile, file: &Path) -> Result<(), StudyError> {
    if study.seeds.is_empty() || study.vary.iter().any(|v| v.values.is_empty()) {
        return Err(StudyError::Invalid(format!(
            "{}: seeds and every [[vary]] values must not be empty",
            file.display()
        )));
    }
    for v in &study.vary {
        if let Some((k, _)) = v.with.iter().find(|(_, w)| w.len() != v.values.len()) {
            return Err(StudyError::Invalid(format!(
                "{}: [[vary]] {}: with.\"{k}\" needs one value for each of its {} values",
                file.display(),
                v.key,
                v.values.len()
            )));
        }
    }
    Ok(())
}

/// Refuses `solver.seed` in `set` or `[[vary]]`: each run's seed is one of `seeds`, which
/// would replace it without a word.
fn check_seed_keys(study: &StudyFile, file: &Path) -> Result<(), StudyError> {
    const SEED: &str = "solver.seed";
    let in_set = study
        .set
        .iter()
        .any(|s| s.split('=').next().is_some_and(|k| k.trim() == SEED));
    let varied = study.vary.iter().any(|v| v.keys().any(|k| k == SEED));
    if in_set || varied {
        let place = if in_set { "set" } else { "[[vary]]" };
        return Err(StudyError::Invalid(format!(
            "{}: {place} gives {SEED}, but each run's seed is one of seeds = [...]; list the \
             seeds there (integers, one folder seed-N each)",
            file.display()
        )));
    }
    Ok(())
}

/// Refuses two runs that would share a folder: a seed listed twice, or two cases whose names
/// (their folder, the varied values with every character but `=+.-_` and alphanumerics made
/// `_`) are the same.
fn check_distinct_folders(
    study: &StudyFile,
    cases: &[Case],
    file: &Path,
) -> Result<(), StudyError> {
    for (i, s) in study.seeds.iter().enumerate() {
        if study.seeds[..i].contains(s) {
            return Err(StudyError::Invalid(format!(
                "{}: seeds lists {s} twice; its runs would share the folder seed-{s}",
                file.display()
            )));
        }
    }
    for (j, b) in cases.iter().enumerate() {
        if let Some(a) = cases[..j].iter().find(|a| a.name == b.name) {
            let show = |c: &Case| {
                let v: Vec<String> = c.values.iter().map(|(k, v)| format!("{k} = {v}")).collect();
                v.join(", ")
            };
            return Err(StudyError::Invalid(format!(
                "{}: the cases {} and {} would run in one folder, {}; give each case values \
                 that differ in letters, digits or =+.-_",
                file.display(),
                show(a),
                show(b),
                b.name
            )));
        }
    }
    Ok(())
}

/// The varied keys, in the order of study.csv's columns.
pub fn study_keys(study: &StudyFile) -> Vec<String> {
    study.vary.iter().flat_map(Vary::keys).collect()
}

/// Each case's name and varied values, in the order of [`study_keys`].
pub fn cases_values(cases: &[Case]) -> Vec<(String, Vec<String>)> {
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
pub fn run_sets(study: &StudyFile, case: &Case, seed: u64) -> Vec<String> {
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

/// The run folder of a case's seed.
pub fn run_dir(out: &Path, case: &Case, seed: u64) -> PathBuf {
    out.join(&case.name).join(format!("seed-{seed}"))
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
