//! ldem-format: the run folder of ldem (docs/files.md) in one place, for the engine that
//! writes it and every reader — the report, the AE analysis, the command line, the tests:
//! `summary.json` and `model.json` as typed structures ([`Summary`], [`DerivedModel`]), the format version the JSON files carry
//! and its check ([`FORMAT_VERSION`]), the tolerant reader of the CSV files ([`read_csv`]) and
//! their writer ([`Records`]), both through the `csv` crate. No equation of the paper.

#![forbid(unsafe_code)]

mod error;
pub mod json;
mod model;
mod num;
mod records;
pub mod stats;
mod summary;
mod table;
mod version;

pub use error::FormatError;
pub use model::{
    BarTypeInfo, BoundaryInfo, DerivedModel, MaterialInfo, NodeSetInfo, PlatenInfo,
    RandomFieldInfo, Realised, RequestedField, SensorInfo,
};
pub use records::{record, Records};
pub use summary::{ChannelPeak, EnergySummary, Instability, Summary};
pub use table::{read_csv, read_problem, Loaded, Table};
pub use version::{check as check_version, FORMAT_VERSION};
