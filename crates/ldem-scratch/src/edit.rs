//! Edits of a test's deck text that cannot miss: [`Edit::edited`] replaces a piece of the text
//! and fails the test when the piece is not there, where `str::replace` would leave the deck
//! unchanged and the test running on the wrong deck without a word.

/// Replacement in a deck's text that fails loudly when there is nothing to replace.
pub trait Edit {
    /// The text with every `from` replaced by `to`.
    ///
    /// # Panics
    /// When the text has no `from`: the deck the test meant to edit has changed.
    fn edited(&self, from: &str, to: &str) -> String;
}

impl Edit for str {
    fn edited(&self, from: &str, to: &str) -> String {
        assert!(
            self.contains(from),
            "the deck text has no `{from}` to replace by `{to}`: the test's deck has changed"
        );
        self.replace(from, to)
    }
}

#[cfg(test)]
mod tests {
    use super::Edit;

    #[test]
    fn an_edit_replaces_the_piece() {
        assert_eq!("a = 1\nb = 2".edited("b = 2", "b = 3"), "a = 1\nb = 3");
    }

    #[test]
    #[should_panic(expected = "has no `c = 1`")]
    fn an_edit_of_a_missing_piece_fails() {
        let _ = "a = 1".edited("c = 1", "c = 2");
    }
}
