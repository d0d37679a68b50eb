//! Reading an input file — a deck, a study file — as text, refusing one too large to be one
//! (`/dev/zero`, a run's CSV given by mistake) before it fills the memory. No equation.

use std::io::Read;
use std::path::Path;

/// The largest input file read, bytes (16 MiB): the presets' decks are a few kilobytes, and a
/// `table` motion of 200 000 rows fits in 16 MiB.
pub const MAX_INPUT_BYTES: u64 = 16 * 1024 * 1024;

/// The text of the input file `path`, read whole if it is at most [`MAX_INPUT_BYTES`] long;
/// a larger file (or an endless one) is refused with `InvalidData` after that many bytes.
pub fn read_input(path: &Path) -> std::io::Result<String> {
    let file = std::fs::File::open(path)?;
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "larger than {} MB: an input file is text of a few kilobytes; is it the right \
                 file?",
                MAX_INPUT_BYTES >> 20
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}
