//! ldem-format: the run folder of ldem (docs/files.md) in one place, for the engine that
//! writes it and every reader — the report, the AE analysis, the command line, the tests:
//! `summary.json`, `model.json` and `ae/ae_summary.json` as typed structures ([`Summary`],
//! [`DerivedModel`], [`AeSummary`]), the format version the JSON files carry and its check
//! ([`FORMAT_VERSION`]), the statistics of a study's tables ([`stats`]), the tolerant reader of
//! the CSV files ([`read_csv`]) and their writer ([`Records`]), both through the `csv` crate, and
//! the names that several programs rely on ([`files`]: the columns of `events.csv`, the
//! checkpoint's files). No
//! equation of the paper.

#![forbid(unsafe_code)]

mod ae_summary;
mod error;
pub mod files;
pub mod json;
mod model;
mod num;
mod records;
pub mod stats;
mod summary;
mod table;
mod version;

pub use ae_summary::{
    AeSummary, BEntry, BStats, CatalogueSummary, LaboratoryTest, LocationSummary, RaAfCounts,
    SensorSummary, Synthesis,
};
pub use error::FormatError;
pub use model::{
    BarTypeInfo, BoundaryInfo, DerivedModel, MaterialInfo, NodeSetInfo, PlatenInfo,
    RandomFieldInfo, Realised, RegionField, RequestedField, SensorInfo,
};
pub use records::{record, Records};
pub use summary::{ChannelPeak, EnergySummary, Instability, Summary};
pub use table::{read_csv, read_problem, Loaded, Table, ALL_COLUMNS};
pub use version::{check as check_version, FORMAT_VERSION};
