//! Each sensor's acquisition chain (docs/deck.md, `[[sensor]] acquisition`): the options of
//! [`crate::analyze::analyze_run`], over which the sensor's own keys of the run's
//! `model.json` (`sensors[].acquisition`: band, filter order, resonance, threshold,
//! sensitivity, and the pretrigger and length of its transient records) are put,
//! except those that the options mark as given by the user ([`FromDeck`]): the command line
//! overrides a deck, a deck overrides the defaults.

use crate::analyze::AnalyzeOptions;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Which of a sensor's deck keys the analysis takes (all by default; `ldem ae analyze` clears
/// those its command line gives).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default)]
pub struct FromDeck {
    pub band: bool,
    pub filter_order: bool,
    pub resonance: bool,
    pub threshold: bool,
    pub sensitivity: bool,
}

impl Default for FromDeck {
    fn default() -> Self {
        FromDeck {
            band: true,
            filter_order: true,
            resonance: true,
            threshold: true,
            sensitivity: true,
        }
    }
}

/// `band`: `[low, high]` Hz, or `"none"`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Band {
    Hz([f64; 2]),
    Keyword(String),
}

/// A sensor's `acquisition` keys, as `model.json` holds them.
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
pub struct SensorChain {
    #[serde(default)]
    pub band: Option<Band>,
    #[serde(default)]
    pub filter_order: Option<usize>,
    #[serde(default)]
    pub resonance: Option<[f64; 2]>,
    /// m/s²
    #[serde(default)]
    pub threshold: Option<f64>,
    /// V per m/s²
    #[serde(default)]
    pub sensitivity: Option<f64>,
    /// s
    #[serde(default)]
    pub pretrigger: Option<f64>,
    /// s
    #[serde(default)]
    pub record_length: Option<f64>,
}

impl SensorChain {
    /// `opts` with this sensor's keys put over it where `opts.from_deck` allows.
    pub fn applied(&self, opts: &AnalyzeOptions) -> AnalyzeOptions {
        let mut o = opts.clone();
        let take = opts.from_deck;
        if take.band {
            match &self.band {
                Some(Band::Hz(b)) => o.band_hz = Some(*b),
                Some(Band::Keyword(k)) if k == "none" => o.band_hz = None,
                _ => {}
            }
        }
        if take.filter_order {
            o.filter_order = self.filter_order.unwrap_or(o.filter_order);
        }
        if take.resonance && self.resonance.is_some() {
            o.resonance = self.resonance;
        }
        if take.threshold && self.threshold.is_some() {
            o.threshold = self.threshold;
        }
        if take.sensitivity && self.sensitivity.is_some() {
            o.sensitivity_v_per_ms2 = self.sensitivity;
        }
        o.pretrigger_s = self.pretrigger.unwrap_or(o.pretrigger_s);
        o.record_length_s = self.record_length.unwrap_or(o.record_length_s);
        o
    }
}

/// The `acquisition` of each sensor of `run_dir/model.json` that has one, by name (none without
/// the file).
pub fn sensor_chains(run_dir: &Path) -> BTreeMap<String, SensorChain> {
    // (a model.json of a newer major format is not read: its keys may mean something else)
    let Ok(m) = ldem_format::json::read_value(&run_dir.join("model.json"), "model.json") else {
        return BTreeMap::new();
    };
    let list = m
        .get("sensors")
        .and_then(|s| s.as_array())
        .cloned()
        .unwrap_or_default();
    list.iter()
        .filter_map(|s| {
            let name = s.get("name")?.as_str()?.to_string();
            let a = s.get("acquisition")?;
            (!a.is_null()).then(|| Some((name, serde_json::from_value(a.clone()).ok()?)))?
        })
        .collect()
}
