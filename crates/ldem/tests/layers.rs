//! The engine's modules are layers (`src/lib.rs` lists them in order): no cycle among the
//! top-level modules of `src/`, none among the files of any folder of modules (a folder's
//! `mod.rs`, which declares its files and holds what they share, such as `Solver` itself,
//! is not one of them), and no module names another through lib.rs's re-exports
//! (`crate::Deck` for `crate::deck::Deck`) nor a file through the re-exports of its own
//! folder (`super::State` for `super::state::State` in `solver/`), which would hide a cycle.
//! Another folder's re-exports are its public face (`crate::solver::State` from `run/`). The paths are read from the source text: every `crate::…` and `super::…`, with
//! `{…}` groups expanded; comments are left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path, as the names of its components from the crate root.
type ModPath = Vec<String>;

/// Every `.rs` file under `dir`.
fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src is readable") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module a file is (`solver/mod.rs` is `solver`, `lib.rs` the root).
fn module_of(src: &Path, file: &Path) -> ModPath {
    let rel = file
        .strip_prefix(src)
        .expect("under src")
        .with_extension("");
    let mut m: ModPath = rel
        .iter()
        .map(|c| c.to_string_lossy().into_owned())
        .collect();
    if matches!(m.last().map(String::as_str), Some("mod" | "lib")) {
        m.pop();
    }
    m
}

/// The text without its comments (`//` to the end of the line) and without its inline test
/// module (`#[cfg(test)] mod tests { … }`, at the end of a file), whose `super` is the file.
fn code(text: &str) -> String {
    let text = text
        .find("#[cfg(test)]\nmod tests {")
        .map_or(text, |i| &text[..i]);
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The paths of a `use`-like tree at the start of `s` (`a::b`, `a::{b, c::d}`), each prefixed
/// with `prefix`.
fn paths_at(s: &[u8], prefix: ModPath, out: &mut Vec<ModPath>) {
    let mut path = prefix;
    let mut i = if s.starts_with(b"::") && !s.starts_with(b"::{") {
        2
    } else {
        0
    };
    loop {
        let start = i;
        while i < s.len() && (s[i].is_ascii_alphanumeric() || s[i] == b'_') {
            i += 1;
        }
        if i > start {
            path.push(String::from_utf8_lossy(&s[start..i]).into_owned());
        }
        if s[i..].starts_with(b"::{") {
            let body = &s[i + 3..];
            let mut depth = 0;
            let mut item = 0;
            for (k, &c) in body.iter().enumerate() {
                match c {
                    b'{' => depth += 1,
                    b'}' if depth == 0 => {
                        paths_at(body[item..k].trim_ascii_start(), path.clone(), out);
                        return;
                    }
                    b'}' => depth -= 1,
                    b',' if depth == 0 => {
                        paths_at(body[item..k].trim_ascii_start(), path.clone(), out);
                        item = k + 1;
                    }
                    _ => {}
                }
            }
            return;
        }
        if s[i..].starts_with(b"::") && i > start {
            i += 2;
            continue;
        }
        // an empty item (after a group's trailing comma) names nothing
        if i > start {
            out.push(path);
        }
        return;
    }
}

/// Every path a file names from the crate root: its `crate::…` paths, and its `super::…` paths
/// resolved against `module`.
fn named_paths(module: &ModPath, text: &str) -> Vec<ModPath> {
    let text = code(text);
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    // `super` of a file `a/b.rs` (module a::b) is `a`; of `a/mod.rs` (module a) the root
    let parent: ModPath = module[..module.len().saturating_sub(1)].to_vec();
    for (key, base) in [("crate::", ModPath::new()), ("super::", parent)] {
        let mut from = 0;
        while let Some(k) = text[from..].find(key) {
            let at = from + k;
            from = at + key.len();
            let before = at.checked_sub(1).map(|b| bytes[b]);
            if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == b'_' || c == b':') {
                continue;
            }
            // `crate::{…}` and `super::{…}` are groups at the base itself
            let rest = &bytes[at + key.len() - 2..];
            paths_at(rest, base.clone(), &mut out);
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

/// The items a module's file re-exports (`pub use …::Name;`, `pub use …::{A, B};`).
fn reexports(text: &str) -> BTreeSet<String> {
    let mut names = BTreeSet::new();
    for stmt in code(text).split(';') {
        let s = stmt.trim();
        if let Some(tree) = s.strip_prefix("pub use ") {
            let mut paths = Vec::new();
            paths_at(tree.as_bytes(), ModPath::new(), &mut paths);
            names.extend(paths.into_iter().filter_map(|p| p.last().cloned()));
        }
    }
    names
}

/// A cycle of the directed graph `edges`, if it has one (depth-first search).
fn find_cycle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        done: &mut BTreeSet<String>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = stack.iter().position(|s| s == n) {
            let mut cycle = stack[i..].to_vec();
            cycle.push(n.to_string());
            return Some(cycle);
        }
        if done.contains(n) {
            return None;
        }
        stack.push(n.to_string());
        for m in edges.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, edges, done, stack) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(n.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|n| visit(n, edges, &mut done, &mut Vec::new()))
}

/// One file of the crate: its module, whether it is a folder's `mod.rs`, the paths it names.
struct SourceFile {
    module: ModPath,
    is_mod_rs: bool,
    text: String,
    names: Vec<ModPath>,
}

fn sources() -> Vec<SourceFile> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).expect("readable source");
            let module = module_of(&src, f);
            let is_mod_rs = f
                .file_name()
                .is_some_and(|n| n == "mod.rs" || n == "lib.rs");
            let names = named_paths(&module, &text);
            SourceFile {
                module,
                is_mod_rs,
                text,
                names,
            }
        })
        .collect()
}

/// The folders of modules and the files in each (a folder's module path → its files' names).
fn folders(files: &[SourceFile]) -> BTreeMap<ModPath, BTreeSet<String>> {
    let mut f: BTreeMap<ModPath, BTreeSet<String>> = BTreeMap::new();
    for s in files.iter().filter(|s| !s.module.is_empty()) {
        let (name, folder) = s.module.split_last().expect("not the root");
        f.entry(folder.to_vec()).or_default().insert(name.clone());
        if s.is_mod_rs {
            f.entry(s.module.clone()).or_default();
        }
    }
    f
}

#[test]
fn the_top_level_modules_form_no_cycle() {
    let files = sources();
    let tops = folders(&files)[&ModPath::new()].clone();
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for s in files.iter().filter(|s| !s.module.is_empty()) {
        for p in &s.names {
            if tops.contains(&p[0]) && p[0] != s.module[0] {
                edges
                    .entry(s.module[0].clone())
                    .or_default()
                    .insert(p[0].clone());
            }
        }
    }
    assert!(
        tops.len() >= 8,
        "the modules of src/ were not found: {tops:?}"
    );
    assert!(
        edges.get("solver").is_some_and(|e| e.contains("model")),
        "the scan of the paths misses solver → model: {edges:?}"
    );
    if let Some(c) = find_cycle(&edges) {
        panic!(
            "the top-level modules of crates/ldem/src import each other in a cycle: {}",
            c.join(" → ")
        );
    }
}

#[test]
fn the_files_of_each_folder_form_no_cycle() {
    let files = sources();
    for (folder, names) in folders(&files).iter().filter(|(f, _)| !f.is_empty()) {
        let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for s in files
            .iter()
            .filter(|s| !s.is_mod_rs && s.module.len() == folder.len() + 1)
        {
            if s.module[..folder.len()] != folder[..] {
                continue;
            }
            let me = &s.module[folder.len()];
            for p in &s.names {
                let sibling = p
                    .get(folder.len())
                    .filter(|n| names.contains(*n) && *n != me);
                if let (true, Some(n)) = (p.starts_with(folder), sibling) {
                    edges.entry(me.clone()).or_default().insert(n.clone());
                }
            }
        }
        if let Some(c) = find_cycle(&edges) {
            panic!(
                "the files of crates/ldem/src/{} import each other in a cycle: {}",
                folder.join("/"),
                c.join(" → ")
            );
        }
    }
}

#[test]
fn no_module_names_another_through_a_reexport() {
    let files = sources();
    let exported: BTreeMap<ModPath, BTreeSet<String>> = files
        .iter()
        .filter(|s| s.is_mod_rs)
        .map(|s| (s.module.clone(), reexports(&s.text)))
        .collect();
    assert!(
        exported[&ModPath::new()].contains("Deck"),
        "lib.rs's re-exports were not found"
    );
    let mut found = Vec::new();
    for s in &files {
        for p in &s.names {
            let (name, owner) = p.split_last().expect("not empty");
            // through lib.rs's re-exports, or through those of the folder the file is in
            let inside = owner.is_empty() || s.module.starts_with(owner);
            let through = exported.get(owner).is_some_and(|e| e.contains(name));
            if through && inside && !(s.is_mod_rs && *owner == s.module) {
                found.push(format!("{}: {}", s.module.join("::"), p.join("::")));
            }
        }
    }
    assert!(
        found.is_empty(),
        "name these by their module paths, not through a re-export: {found:#?}"
    );
}

/// The scan of the paths itself, on a made-up file: groups nested in groups, `super` of a file
/// and of a `mod.rs`, a path in a comment left out.
#[test]
fn the_scan_of_paths_reads_groups_and_super() {
    let text =
        "use crate::{a::{b, c::D,}, e};\nuse super::f::G; // crate::h\nlet x = crate::i::j(1);";
    let m: ModPath = vec!["k".into(), "l".into()];
    let names = named_paths(&m, text);
    let show: BTreeSet<String> = names.iter().map(|p| p.join("::")).collect();
    let want: BTreeSet<String> = ["a::b", "a::c::D", "e", "k::f::G", "i::j"]
        .map(String::from)
        .into();
    assert_eq!(show, want);
}

/// The library's API is its root's re-exports with the modules `bench`, `deck`, `error`,
/// `material` and `presets` (and `format`, the re-exported `ldem-format`); every other module is
/// `pub(crate)`, so that the compiler refuses a path into the engine's layers from the command
/// line, the report, the tests of `tests/` and the benchmarks. A module made public is a change
/// of the API: it fails here until this list names it.
#[test]
fn only_the_api_modules_are_public() {
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs");
    let text = code(&std::fs::read_to_string(&lib).expect("readable lib.rs"));
    let public: Vec<&str> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';').trim())
        .collect();
    assert_eq!(public, ["bench", "deck", "error", "material", "presets"]);
}
