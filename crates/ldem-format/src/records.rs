//! Writing the run folder's CSV rows through the `csv` crate: a field that holds a comma, a
//! quote or a line break is quoted, every other field written as it is (docs/files.md). Rows
//! gather in a buffer of whole records, which the engine writes to its file at once, so that a
//! file always ends on a complete row.

use std::io::Write;

/// CSV records gathered in memory, whole.
pub struct Records {
    writer: csv::Writer<Vec<u8>>,
    field: Vec<u8>,
}

impl Default for Records {
    fn default() -> Self {
        Records::new()
    }
}

impl Records {
    /// No records yet.
    pub fn new() -> Records {
        Records {
            writer: csv::WriterBuilder::new().from_writer(Vec::new()),
            field: Vec::with_capacity(32),
        }
    }

    /// Adds one record of text fields.
    pub fn text<I, T>(&mut self, fields: I)
    where
        I: IntoIterator<Item = T>,
        T: AsRef<[u8]>,
    {
        // writing into a Vec cannot fail
        let _ = self.writer.write_record(fields);
        let _ = self.writer.flush();
    }

    /// Adds one record of numbers, each as `{:.9e}` (ten significant digits).
    pub fn numbers(&mut self, values: &[f64]) {
        for v in values {
            self.field.clear();
            let _ = write!(self.field, "{v:.9e}");
            let _ = self.writer.write_field(&self.field);
        }
        let _ = self.writer.write_record(std::iter::empty::<&[u8]>());
        let _ = self.writer.flush();
    }

    /// Bytes gathered.
    pub fn len(&self) -> usize {
        self.writer.get_ref().len()
    }

    /// Whether nothing is gathered.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The gathered records' bytes, which leave the buffer.
    pub fn take(&mut self) -> Vec<u8> {
        let full = std::mem::replace(
            &mut self.writer,
            csv::WriterBuilder::new().from_writer(Vec::new()),
        );
        full.into_inner().unwrap_or_default()
    }
}

/// One CSV record of text fields as a line (with its `\n`).
pub fn record<I, T>(fields: I) -> String
where
    I: IntoIterator<Item = T>,
    T: AsRef<[u8]>,
{
    let mut r = Records::new();
    r.text(fields);
    String::from_utf8(r.take()).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field with a comma or a quote is quoted (RFC 4180, the quote doubled), the others are
    /// written bare; numbers take ten significant digits; the `csv` reader gives the fields
    /// back.
    #[test]
    fn fields_with_commas_are_quoted_and_read_back() {
        let mut r = Records::new();
        r.text(["case", "k"]);
        r.text(["a,b", "say \"x\""]);
        r.numbers(&[1.5, -2.0e-7]);
        let text = String::from_utf8(r.take()).unwrap();
        assert_eq!(
            text,
            "case,k\n\"a,b\",\"say \"\"x\"\"\"\n1.500000000e0,-2.000000000e-7\n"
        );
        let mut back = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(text.as_bytes());
        let rows: Vec<Vec<String>> = back
            .records()
            .map(|r| r.unwrap().iter().map(String::from).collect())
            .collect();
        assert_eq!(rows[1], vec!["a,b".to_string(), "say \"x\"".to_string()]);
        assert!(r.is_empty());
    }
}
