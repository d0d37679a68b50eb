//! ldem-ae: acoustic-emission analysis.
