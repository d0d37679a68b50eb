//! RA–AF crack classification (tensile vs shear).
//!
//! In the RA–AF plane (RA = rise time / amplitude on the horizontal axis, AF = counts / duration
//! on the vertical one), tensile cracks give short rise times and high frequencies, shear cracks
//! long rise times and low frequencies. The dividing line through the origin is
//! `AF = slope · RA`: a hit on or above it (`AF >= slope·RA`) is tensile, one below it shear.
//!
//! The slope is in Hz per (s per signal unit). A common laboratory choice is 1 kHz per ms/V,
//! i.e. `1e6` Hz·V/s ([`DEFAULT_SLOPE`]); it depends on the specimen and the sensors, and for a
//! simulated sensor in m/s² it has to be chosen for the signal's scale.

use serde::{Deserialize, Serialize};

/// Numbers of hits in each class (the `ra_af` of `ae_summary.json`).
pub use ldem_format::RaAfCounts;

/// The default slope of the dividing line: 1 kHz per ms/V = 1e6 Hz per (s/V).
pub const DEFAULT_SLOPE: f64 = 1e6;

/// The class of a crack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackClass {
    /// On or above the dividing line.
    Tensile,
    /// Below the dividing line.
    Shear,
}

impl CrackClass {
    /// `"tensile"` or `"shear"`.
    pub fn name(self) -> &'static str {
        match self {
            CrackClass::Tensile => "tensile",
            CrackClass::Shear => "shear",
        }
    }
}

/// Classifies a hit of `ra` (s per unit) and `af_hz` (Hz) against the line `AF = slope·RA`.
pub fn classify(ra: f64, af_hz: f64, slope: f64) -> CrackClass {
    if af_hz >= slope * ra {
        CrackClass::Tensile
    } else {
        CrackClass::Shear
    }
}

/// Counts the classes of `(ra, af_hz)` points for `slope`.
pub fn count_classes(points: impl IntoIterator<Item = (f64, f64)>, slope: f64) -> RaAfCounts {
    let mut c = RaAfCounts::default();
    for (ra, af) in points {
        match classify(ra, af, slope) {
            CrackClass::Tensile => c.tensile += 1,
            CrackClass::Shear => c.shear += 1,
        }
    }
    c
}
