//! The options of the AE analysis of a run folder ([`super::analyze_run`]): the acquisition's
//! defaults for a simulated run (band, hit definition and lockout times, floating threshold),
//! the b-value and clustering settings, and their check.

use serde::{Deserialize, Serialize};

use crate::bvalue::BMethod;
use crate::catalogue::KindFilter;
use crate::hits::{self, NoiseRule};
use crate::rafa;
use crate::AeError;

/// The default acquisition band, Hz.
pub const DEFAULT_BAND_HZ: [f64; 2] = [20e3, 1e6];

/// Periods of the band's low corner left out of the noise window at the start of the record, in
/// which the band-pass settles from rest (its impulse response has decayed by then to 1e-4).
pub const SETTLE_PERIODS: f64 = 10.0;

/// Highest low-pass corner, as a fraction of the sample rate (the Nyquist frequency is 0.5).
pub const MAX_CORNER_FRACTION: f64 = 0.4;

/// The default hit definition time, s: one period of the default band's low corner (20 kHz),
/// the shortest that does not cut one burst at the lowest frequency it passes into several hits.
/// A laboratory's 200 µs for concrete suits a test that takes minutes; a simulation runs the
/// same cracking 10³–10⁴ times faster, and at 200 µs its bursts merge (docs/notes/ae-hits-in-a-continuous-emission.md).
pub const DEFAULT_HDT_S: f64 = 50e-6;

/// The default hit lockout time, s: twice the hit definition time.
pub const DEFAULT_HLT_S: f64 = 100e-6;

/// The default floating threshold: 3 × the mean |x| over the last millisecond. A simulated
/// test's sensor records a continuous emission (hundreds of bar events per millisecond), in
/// which a fixed threshold sees one hit per sensor or a train of maximum-duration hits; three
/// times its mean level is twice a sinusoid's peak (π/2 of its mean), so the emission's own
/// oscillation is not a hit and a burst that doubles it is.
pub const DEFAULT_FLOATING: hits::Floating = hits::Floating {
    factor: 3.0,
    window_s: 1e-3,
};

/// The default pretrigger of an exported transient record, s: one hit definition time, so that
/// the record shows the signal's rise from the noise before the first crossing.
pub const DEFAULT_PRETRIGGER_S: f64 = DEFAULT_HDT_S;

/// The default length of an exported transient record, s: 1 ms, twenty times the hit
/// definition time, which holds a simulated hit's burst (the median durations of the presets'
/// hits are a few hundred µs) at a size a run of thousands of hits can keep.
pub const DEFAULT_RECORD_LENGTH_S: f64 = 1e-3;

/// Options of [`analyze_run`](super::analyze_run). The defaults suit a simulated run sampled at about 2 MHz.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AnalyzeOptions {
    /// Threshold, m/s² (of the acceleration, also when a sensitivity is given). `None`: chosen
    /// per sensor from the noise before the first bar event (before 5 % of the record when there
    /// are no events) with `noise_rule`. Default `None`.
    pub threshold: Option<f64>,
    /// Rule of the automatic threshold. Default `2 × peak |noise|`.
    pub noise_rule: NoiseRule,
    /// Fallback of the automatic threshold when the noise is zero: this fraction of the
    /// sensor's peak |a|. Default 1e-3 (60 dB below the peak).
    pub noise_floor_fraction: f64,
    /// Hit definition time, s. Default [`DEFAULT_HDT_S`].
    pub hdt_s: f64,
    /// Hit lockout time, s. Default [`DEFAULT_HLT_S`].
    pub hlt_s: f64,
    /// Maximum hit duration, s. Default 10 ms.
    pub max_duration_s: f64,
    /// Peak definition time, s ([`crate::hits::HitParams::pdt_s`]). Default `None`: a hit's
    /// amplitude and rise time are those of its largest peak.
    pub pdt_s: Option<f64>,
    /// A floating threshold over the fixed or automatic one ([`crate::hits`]). Default
    /// [`DEFAULT_FLOATING`].
    pub floating: Option<hits::Floating>,
    /// Which keys of each sensor's deck `acquisition` (band, filter order, resonance,
    /// threshold; `model.json`) replace the values above for that sensor ([`crate::chain`]).
    /// Default all.
    pub from_deck: crate::chain::FromDeck,
    /// Sensor sensitivity, V per m/s². `None` (default): features in m/s².
    pub sensitivity_v_per_ms2: Option<f64>,
    /// The acquisition band-pass, Hz (a Butterworth high-pass and low-pass of `filter_order`,
    /// [`crate::filter`]); a high corner above 0.4 × the sample rate is lowered to it. `None`:
    /// the raw signal. Default 20 kHz – 1 MHz, the band of AE systems for concrete.
    pub band_hz: Option<[f64; 2]>,
    /// Order of each of the two Butterworth filters of the band. Default 4.
    pub filter_order: usize,
    /// A resonant sensor's frequency, Hz, and quality factor, after the band. Default none.
    pub resonance: Option<[f64; 2]>,
    /// Slope of the RA–AF dividing line, Hz per (s per feature unit). Default 1e6
    /// (1 kHz per ms/V).
    pub ra_af_slope: f64,
    /// Hits (or catalogue events) per b-value window. Default 100.
    pub bvalue_window: usize,
    /// Hits between the starts of consecutive windows. Default 10.
    pub bvalue_step: usize,
    /// Method of the windowed b-value. Default Tinti–Mulargia.
    pub bvalue_method: BMethod,
    /// Magnitude bin Δm. Default 0.05 (1 dB of amplitude).
    pub delta_m: f64,
    /// Added to the maximum-curvature m_c. Default 0.
    pub mc_correction: f64,
    /// Ib factors α1, α2. Default 1, 1.
    pub ib_alpha1: f64,
    /// See `ib_alpha1`.
    pub ib_alpha2: f64,
    /// Clustering radius R, m. Default 0.01 m.
    pub cluster_radius_m: f64,
    /// Clustering time window T, s. Default 1e-5 s.
    pub cluster_time_s: f64,
    /// Bar events that enter the catalogue. Default the ruptures: the energy a broken bar
    /// releases, the AE source of the LDEM literature (docs/theory.md §7; with the damage
    /// events too the catalogue b-value measures the spread of single bars' energies).
    pub catalogue_kinds: KindFilter,
    /// Wave speed of the location, m/s. `None` (default): model.json's `p_wave_speed_m_per_s`.
    pub location_speed_m_per_s: Option<f64>,
    /// The time each exported transient record starts before its hit's first crossing, s.
    /// Default [`DEFAULT_PRETRIGGER_S`].
    pub pretrigger_s: f64,
    /// The length of each exported transient record, s. Default [`DEFAULT_RECORD_LENGTH_S`].
    pub record_length_s: f64,
}

impl Default for AnalyzeOptions {
    fn default() -> Self {
        AnalyzeOptions {
            threshold: None,
            noise_rule: NoiseRule::PeakTimes(2.0),
            noise_floor_fraction: 1e-3,
            hdt_s: DEFAULT_HDT_S,
            hlt_s: DEFAULT_HLT_S,
            max_duration_s: 10e-3,
            pdt_s: None,
            floating: Some(DEFAULT_FLOATING),
            from_deck: crate::chain::FromDeck::default(),
            sensitivity_v_per_ms2: None,
            band_hz: Some(DEFAULT_BAND_HZ),
            filter_order: 4,
            resonance: None,
            ra_af_slope: rafa::DEFAULT_SLOPE,
            bvalue_window: 100,
            bvalue_step: 10,
            bvalue_method: BMethod::TintiMulargia,
            delta_m: 0.05,
            mc_correction: 0.0,
            ib_alpha1: 1.0,
            ib_alpha2: 1.0,
            cluster_radius_m: 0.01,
            cluster_time_s: 1e-5,
            catalogue_kinds: KindFilter::Rupture,
            location_speed_m_per_s: None,
            pretrigger_s: DEFAULT_PRETRIGGER_S,
            record_length_s: DEFAULT_RECORD_LENGTH_S,
        }
    }
}

/// Refuses options no analysis can use, naming the option and what is valid.
pub(super) fn check_options(o: &AnalyzeOptions) -> Result<(), AeError> {
    if let Some(t) = o.threshold {
        if !(t.is_finite() && t > 0.0) {
            return Err(AeError::param(
                "threshold",
                t,
                "must be a finite acceleration > 0 m/s^2",
            ));
        }
    }
    if let Some(s) = o.sensitivity_v_per_ms2 {
        if !(s.is_finite() && s > 0.0) {
            return Err(AeError::param(
                "sensitivity",
                s,
                "must be a finite number > 0 V per m/s^2",
            ));
        }
    }
    if !(o.pretrigger_s.is_finite() && o.pretrigger_s >= 0.0 && o.pretrigger_s < o.record_length_s)
    {
        return Err(AeError::param(
            "pretrigger_s",
            o.pretrigger_s,
            "must be >= 0 s and shorter than record_length_s",
        ));
    }
    if !(o.record_length_s.is_finite() && o.record_length_s > 0.0) {
        return Err(AeError::param(
            "record_length_s",
            o.record_length_s,
            "must be > 0 s",
        ));
    }
    if !(o.ra_af_slope.is_finite() && o.ra_af_slope >= 0.0) {
        return Err(AeError::param(
            "ra_af_slope",
            o.ra_af_slope,
            "must be a finite number >= 0",
        ));
    }
    if !(o.delta_m.is_finite() && o.delta_m > 0.0) {
        return Err(AeError::param("delta_m", o.delta_m, "must be > 0"));
    }
    if !o.mc_correction.is_finite() {
        return Err(AeError::param(
            "mc_correction",
            o.mc_correction,
            "must be finite",
        ));
    }
    if o.bvalue_window < 2 {
        return Err(AeError::param(
            "bvalue_window",
            o.bvalue_window,
            "must be >= 2",
        ));
    }
    if o.bvalue_step < 1 {
        return Err(AeError::param("bvalue_step", o.bvalue_step, "must be >= 1"));
    }
    for (n, v) in [("ib_alpha1", o.ib_alpha1), ("ib_alpha2", o.ib_alpha2)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(AeError::param(n, v, "must be > 0"));
        }
    }
    Ok(())
}
