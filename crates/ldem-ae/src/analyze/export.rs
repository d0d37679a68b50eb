//! A run's hits and their transient records exported as Vallen files, `RUN_DIR/ae/hits.pridb`
//! and `RUN_DIR/ae/hits.tradb` ([`crate::vallen::write`]): the sensors numbered as channels
//! 1, 2, … in the order of `sensors.csv` (a label marker says which is which), each hit with
//! its features in V, s, eu and nV·s (through the sensor's sensitivity, or 1 V per m/s² when it
//! has none, so that the numbers are then the acceleration's), numbered in time order, its record
//! the filtered signal from the pretrigger before its first crossing for the record length.

use super::sensors::Sensors;
use super::write::Out;
use crate::features::EU_V2S;
use crate::vallen::write::{self, ExportHit, ExportInfo, ExportRecord};
use crate::AeError;

/// The files of the export, in `RUN_DIR/ae/`.
pub const VALLEN_FILES: [&str; 2] = ["hits.pridb", "hits.tradb"];

/// Writes the hits of `sensors` (of the channels `names`, in order) as Vallen files into the
/// output folder; `run` names the run in a label.
pub(super) fn export(
    out: &Out,
    run: &str,
    names: &[String],
    sensors: &Sensors,
) -> Result<(), AeError> {
    let channel = |name: &str| names.iter().position(|n| n == name).map_or(0, |i| i + 1) as i64;
    let mut order: Vec<usize> = (0..sensors.hits.len()).collect();
    order.sort_by(|&a, &b| {
        let (ha, hb) = (&sensors.hits[a], &sensors.hits[b]);
        (ha.time_s.total_cmp(&hb.time_s)).then(channel(&ha.sensor).cmp(&channel(&hb.sensor)))
    });
    // a feature in its unit to eu and nV·s: the volts' own, or of 1 V per m/s²
    let (to_eu, to_nvs) = if sensors.volts {
        (1.0, 1.0)
    } else {
        (1.0 / EU_V2S, 1e9)
    };
    let mut hits = Vec::with_capacity(order.len());
    let mut records = Vec::with_capacity(order.len());
    for (k, &i) in order.iter().enumerate() {
        let h = &sensors.hits[i];
        let (c, trai) = (channel(&h.sensor), k as i64 + 1);
        hits.push(ExportHit {
            channel: c,
            time_s: h.time_s,
            threshold_v: h.threshold,
            amplitude_v: h.f.amplitude,
            rise_time_s: h.f.rise_time_s,
            duration_s: h.f.duration_s,
            energy_eu: h.f.energy * to_eu,
            signal_strength_nvs: h.f.signal_strength * to_nvs,
            rms_v: h.f.rms,
            counts: h.f.counts,
            trai: if h.record.is_some() { trai } else { 0 },
        });
        if let Some(r) = &h.record {
            records.push(ExportRecord {
                trai,
                channel: c,
                time_s: h.time_s,
                samplerate_hz: r.sample_rate_hz,
                pretrigger: r.pretrigger,
                threshold_v: h.threshold,
                samples_v: r.samples.clone(),
            });
        }
    }
    let rate = (sensors.summaries.iter())
        .map(|s| s.sample_rate_hz)
        .fold(0.0, f64::max);
    let mut labels = vec![format!("ldem run {run}")];
    labels
        .extend((names.iter().enumerate()).map(|(i, n)| format!("channel {} = sensor {n}", i + 1)));
    let info = ExportInfo {
        writer: format!("ldem {}", env!("CARGO_PKG_VERSION")),
        labels,
        time_base: write::time_base(rate),
        channels: (1..=names.len() as i64).collect(),
    };
    let [pridb, tradb] = VALLEN_FILES.map(|f| out.dir.join(f));
    write::write(&pridb, &tradb, &info, &hits, &records)
}
