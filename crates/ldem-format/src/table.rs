//! A tolerant reader of the run folder's CSV files into columns, through the `csv` crate
//! (a quoted field may hold a comma).
//!
//! The files of a run that was cut short may end in a half-written line: such a last line is
//! dropped and reported ("events.csv truncated at line 123: drew the 121 rows before"), never
//! fatal. An unreadable line in the middle is skipped and counted. Numeric columns are `f64`
//! (an empty field or `nan` reads as NaN); the columns named by the caller are kept as text.

use std::path::Path;

/// Columns of one CSV file.
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// The header's column names.
    pub names: Vec<String>,
    /// One vector per column; text columns hold NaN here.
    pub cols: Vec<Vec<f64>>,
    /// For text columns, the text of each row.
    pub text: Vec<Option<Vec<String>>>,
    /// Rows read.
    pub rows: usize,
}

impl Table {
    /// The column named `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The numbers of column `name`.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.index(name).map(|i| self.cols[i].as_slice())
    }

    /// The text of column `name`, if it was read as text.
    pub fn text(&self, name: &str) -> Option<&[String]> {
        self.index(name).and_then(|i| self.text[i].as_deref())
    }
}

/// What reading a CSV file gave: the table (if any) and the problems met.
pub struct Loaded {
    /// The table, unless the file could not be read at all.
    pub table: Option<Table>,
    /// What was wrong, one sentence each.
    pub problems: Vec<String>,
}

impl Loaded {
    fn failed(problem: String) -> Self {
        Loaded {
            table: None,
            problems: vec![problem],
        }
    }
}

/// The problem of a run-folder file `name` that could not be read: "NAME missing" or
/// "NAME unreadable: why".
pub fn read_problem(name: &str, e: &std::io::Error) -> String {
    if e.kind() == std::io::ErrorKind::NotFound {
        format!("{} missing", name)
    } else {
        format!("{} unreadable: {}", name, e)
    }
}

/// A field as a number: empty or `nan` is NaN, `inf` infinite, `true`/`false` 1/0.
fn parse_num(s: &str) -> Option<f64> {
    if s.is_empty() {
        return Some(f64::NAN);
    }
    match s.parse::<f64>() {
        Ok(v) => Some(v),
        Err(_) => match s.to_ascii_lowercase().as_str() {
            "nan" => Some(f64::NAN),
            "inf" | "+inf" | "infinity" => Some(f64::INFINITY),
            "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
            "true" => Some(1.0),
            "false" => Some(0.0),
            _ => None,
        },
    }
}

/// The records of a CSV text with the line each starts on (1-based), trimmed, blank lines
/// left out; a record the `csv` crate cannot read ends the list.
fn records(bytes: &[u8]) -> Vec<(usize, Vec<String>)> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(bytes);
    let mut out = Vec::new();
    for r in reader.byte_records() {
        let Ok(r) = r else { break };
        let line = r.position().map_or(0, |p| p.line() as usize);
        let fields: Vec<String> = r
            .iter()
            .map(|f| String::from_utf8_lossy(f).into_owned())
            .collect();
        if !(fields.len() == 1 && fields[0].is_empty()) {
            out.push((line, fields));
        }
    }
    out
}

/// The `text_cols` of [`read_csv`] that keep every column as text.
pub const ALL_COLUMNS: &[&str] = &["*"];

/// Reads `dir/name`; `text_cols` are kept as text ([`ALL_COLUMNS`]: every column, as the tables
/// of a study, whose varied values may be words). `required` columns must be in the header.
pub fn read_csv(dir: &Path, name: &str, text_cols: &[&str], required: &[&str]) -> Loaded {
    let bytes = match std::fs::read(dir.join(name)) {
        Ok(b) => b,
        Err(e) => return Loaded::failed(read_problem(name, &e)),
    };
    let mut all = records(&bytes).into_iter();
    let Some((_, names)) = all.next() else {
        return Loaded::failed(format!("{} is empty", name));
    };
    let missing: Vec<&str> = required
        .iter()
        .copied()
        .filter(|r| !names.iter().any(|n| n == r))
        .collect();
    if !missing.is_empty() {
        return Loaded::failed(format!("{} has no column {}", name, missing.join(", ")));
    }
    let is_text: Vec<bool> = names
        .iter()
        .map(|n| text_cols.contains(&n.as_str()) || text_cols == ALL_COLUMNS)
        .collect();
    let mut table = Table {
        cols: vec![Vec::new(); names.len()],
        text: is_text.iter().map(|&t| t.then(Vec::new)).collect(),
        names,
        rows: 0,
    };
    let rows: Vec<(usize, Vec<String>)> = all.collect();
    let mut bad: Vec<usize> = Vec::new();
    let mut last_bad_is_last = false;
    for (k, (line, fields)) in rows.iter().enumerate() {
        let values: Option<Vec<f64>> = (fields.len() == is_text.len())
            .then(|| {
                fields
                    .iter()
                    .zip(&is_text)
                    .map(|(f, &t)| if t { Some(f64::NAN) } else { parse_num(f) })
                    .collect()
            })
            .flatten();
        let Some(values) = values else {
            bad.push(*line);
            last_bad_is_last = k + 1 == rows.len();
            continue;
        };
        for (j, v) in values.into_iter().enumerate() {
            table.cols[j].push(v);
            if let Some(t) = table.text[j].as_mut() {
                t.push(fields[j].clone());
            }
        }
        table.rows += 1;
    }
    Loaded {
        problems: problems(name, bad, last_bad_is_last, table.rows),
        table: Some(table),
    }
}

/// The problems of the unreadable lines `bad`: a last one is a truncation, the others skipped.
fn problems(name: &str, mut bad: Vec<usize>, last_is_bad: bool, rows: usize) -> Vec<String> {
    let mut problems = Vec::new();
    if last_is_bad {
        let line = bad.pop().expect("the last line is among the bad ones");
        problems.push(format!(
            "{name} truncated at line {line}: drew the {rows} rows before"
        ));
    }
    if let Some(first) = bad.first() {
        let s = if bad.len() == 1 { "" } else { "s" };
        problems.push(format!(
            "{name}: {} unreadable line{s} skipped (first at line {first})",
            bad.len()
        ));
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A half-written last line is dropped and named; a bad line in the middle skipped and
    /// counted; a missing file is a problem, not a panic; a quoted field keeps its comma.
    #[test]
    fn truncated_last_line_is_dropped_and_reported() {
        let d = ldem_scratch::Scratch::new("format-table");
        std::fs::write(d.join("a.csv"), "t,kind,v\n0,damage,1\n1,rupture,2\n2,dam").unwrap();
        let l = read_csv(&d, "a.csv", &["kind"], &["t"]);
        let t = l.table.unwrap();
        assert_eq!(t.rows, 2);
        assert_eq!(t.col("v").unwrap(), &[1.0, 2.0]);
        assert_eq!(
            t.text("kind").unwrap(),
            &["damage".to_string(), "rupture".to_string()]
        );
        assert_eq!(
            l.problems,
            vec!["a.csv truncated at line 4: drew the 2 rows before".to_string()]
        );

        std::fs::write(d.join("b.csv"), "t,v\n0,1\nx,y\n2,3\n").unwrap();
        let l = read_csv(&d, "b.csv", &[], &[]);
        assert_eq!(l.table.unwrap().rows, 2);
        assert!(l.problems[0].contains("1 unreadable line skipped (first at line 3)"));

        let l = read_csv(&d, "none.csv", &[], &[]);
        assert!(l.table.is_none());
        assert_eq!(l.problems, vec!["none.csv missing".to_string()]);

        std::fs::write(d.join("c.csv"), "case,k,v\na,\"x, y\",1\n").unwrap();
        let l = read_csv(&d, "c.csv", &["case", "k"], &[]);
        let t = l.table.unwrap();
        assert_eq!(t.text("k").unwrap(), &["x, y".to_string()]);
        assert!(l.problems.is_empty(), "{:?}", l.problems);
    }
}
