//! The keys in which two decks differ, named as `--set` and the messages name them
//! (`material.fracture_energy`, `platen[1].motion.servo.rate`): what a refused `--resume`
//! tells the user they changed. No equation.

/// The keys whose values differ between the decks `a` and `b` (TOML texts, the run folder's
/// `deck.toml` and the deck of a resume), table by table in the order of their keys (sorted),
/// those only in `b` after the others of their table.
/// `None` when either is not TOML.
pub fn changed_keys(a: &str, b: &str) -> Option<Vec<String>> {
    let (a, b): (toml::Table, toml::Table) = (toml::from_str(a).ok()?, toml::from_str(b).ok()?);
    let mut out = Vec::new();
    compare(&toml::Value::Table(a), &toml::Value::Table(b), "", &mut out);
    Some(out)
}

/// Adds to `out` the keys under `path` at which `a` and `b` differ: a table key by key, an
/// array of tables entry by entry, any other value as a whole.
fn compare(a: &toml::Value, b: &toml::Value, path: &str, out: &mut Vec<String>) {
    use toml::Value::{Array, Table};
    let child = |key: &str| {
        if path.is_empty() {
            key.to_string()
        } else {
            format!("{path}.{key}")
        }
    };
    match (a, b) {
        (Table(x), Table(y)) => {
            for (k, v) in x {
                match y.get(k) {
                    Some(w) => compare(v, w, &child(k), out),
                    None => out.push(child(k)),
                }
            }
            out.extend(y.keys().filter(|k| !x.contains_key(*k)).map(|k| child(k)));
        }
        (Array(x), Array(y)) if x.len() == y.len() && x.iter().all(toml::Value::is_table) => {
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                compare(v, w, &format!("{path}[{i}]"), out);
            }
        }
        _ if a != b => out.push(path.to_string()),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::changed_keys;

    /// A changed number, a key added, one removed and a changed entry of an array of tables are
    /// each named; identical decks differ in nothing.
    #[test]
    fn the_keys_that_differ_are_named_as_set_names_them() {
        let a = "title = \"t\"\n[material]\nfracture_energy = 30.0\ndensity = 2400.0\n\
                 [[platen]]\nname = \"top\"\n[[platen]]\nname = \"bottom\"\n";
        let b = "title = \"t\"\n[material]\nfracture_energy = 31.0\nyoung_modulus = 3e10\n\
                 [[platen]]\nname = \"top\"\n[[platen]]\nname = \"base\"\n";
        assert_eq!(
            changed_keys(a, b).unwrap(),
            [
                "material.density",
                "material.fracture_energy",
                "material.young_modulus",
                "platen[1].name"
            ]
        );
        assert_eq!(changed_keys(a, a).unwrap(), Vec::<String>::new());
    }
}
