//! The `ldem` binary: parses the command line and turns library errors into messages.
fn main() {}
