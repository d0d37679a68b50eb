//! The magnitude statistics of one source of the analysis (a sensor's hits or the catalogue):
//! magnitude of completeness, the b-value estimators and Ib ([`crate::bvalue`]), and the
//! windowed b-value of `bvalue_time.csv`.

use super::{AnalyzeOptions, BEntry, BStats};
use crate::bvalue::{self, BMethod, BValue};
use crate::AeError;

/// Magnitude statistics of `raw` magnitudes with the options' Δm, m_c correction and Ib factors.
pub(super) fn bstats(raw: &[f64], o: &AnalyzeOptions, definition: &str) -> BStats {
    let mut notes = Vec::new();
    let dm = o.delta_m;
    let binned = bvalue::bin_magnitudes(raw, dm).unwrap_or_default();
    let mc = match bvalue::mc_max_curvature(&binned, dm, o.mc_correction) {
        Ok(v) => Some(v),
        Err(e) => {
            notes.push(format!("mc: {e}"));
            None
        }
    };
    let mut run = |name: &str, r: Result<BValue, AeError>| match r {
        Ok(v) => Some(BEntry::from(v)),
        Err(e) => {
            notes.push(format!("{name}: {e}"));
            None
        }
    };
    let (aki, utsu, tinti, lsq) = match mc {
        Some(mc) => (
            run("aki", bvalue::b_aki(raw, mc - dm / 2.0)),
            run("utsu", bvalue::b_utsu(&binned, mc, dm)),
            run("tinti_mulargia", bvalue::b_tinti_mulargia(&binned, mc, dm)),
            run("least_squares", bvalue::b_least_squares(&binned, mc, dm)),
        ),
        None => (None, None, None, None),
    };
    let ib = match bvalue::ib_value(raw, o.ib_alpha1, o.ib_alpha2) {
        Ok(v) => Some(v),
        Err(e) => {
            notes.push(format!("ib: {e}"));
            None
        }
    };
    BStats {
        magnitude_definition: definition.to_string(),
        magnitudes: raw.len(),
        delta_m: dm,
        mc,
        aki,
        utsu,
        tinti_mulargia: tinti,
        least_squares: lsq,
        ib,
        ib_alpha1: o.ib_alpha1,
        ib_alpha2: o.ib_alpha2,
        notes,
    }
}

/// Windowed b-values of one source, as rows of `bvalue_time.csv`.
pub(super) fn windows(
    times: &[f64],
    raw: &[f64],
    mc: Option<f64>,
    o: &AnalyzeOptions,
) -> Vec<bvalue::WindowB> {
    let Some(mc) = mc else { return Vec::new() };
    let dm = o.delta_m;
    let result = if o.bvalue_method == BMethod::Aki {
        bvalue::b_value_windows(
            times,
            raw,
            o.bvalue_window,
            o.bvalue_step,
            Some(mc - dm / 2.0),
            0.0,
            BMethod::Aki,
        )
    } else {
        let binned = bvalue::bin_magnitudes(raw, dm).unwrap_or_default();
        bvalue::b_value_windows(
            times,
            &binned,
            o.bvalue_window,
            o.bvalue_step,
            Some(mc),
            dm,
            o.bvalue_method,
        )
    };
    result.unwrap_or_default()
}
