//! The AE analysis of a laboratory test recorded in Vallen files: the hits of its `.pridb`
//! (each channel a sensor `ch<N>`, each hit with the threshold the acquisition recorded), with
//! their stored features or, given its `.tradb`, features computed from each hit's transient
//! record with the definitions of a simulated test's hits ([`crate::features`]); then the same
//! tables as a run's analysis (`OUT/ae/`: hits, cumulative curves, b-values over time, RA–AF
//! classes, and the location of hit events where the sensors' positions are given). A
//! laboratory test has no bar-event catalogue. Its normalised time is `t / t_end`, `t_end` its
//! last hit unless given.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::magnitudes::{bstats, windows};
use super::sensors::SensorHit;
use super::summary::{catalogue_units, units_for};
use super::write::Out;
use super::{counting_bound_share, AnalyzeOptions, AnalyzeSummary, SensorSummary, OUTPUT_FILES};
use crate::bvalue::{self, WindowB};
use crate::features::{amplitude_db, hit_features, HitFeatures, EU_V2S};
use crate::hitevents::{self, HitTime, Located, LocationSummary};
use crate::rafa;
use crate::vallen::{pridb, tradb};
use crate::AeError;
use ldem_format::LaboratoryTest;

/// The files of a laboratory test and how to read its time.
#[derive(Debug, Clone, Default)]
pub struct LabTest {
    /// Its hits.
    pub pridb: PathBuf,
    /// Its transient records: features from them when given.
    pub tradb: Option<PathBuf>,
    /// A CSV of `channel, x_m, y_m, z_m`: the hit events are located when given.
    pub sensors: Option<PathBuf>,
    /// The time a normalised time divides by, s (default: the last hit's).
    pub end_time_s: Option<f64>,
}

/// Analyses the laboratory test `test` with `opts` and writes `out_dir/ae/` (the files of
/// [`super::analyze_run`]; `catalogue_events.csv` has its header only).
pub fn analyze_lab(
    test: &LabTest,
    out_dir: &Path,
    opts: &AnalyzeOptions,
) -> Result<AnalyzeSummary, AeError> {
    super::options::check_options(opts)?;
    let hits = pridb::read_hits(&test.pridb)?;
    let mut warnings = Vec::new();
    let records = match &test.tradb {
        Some(t) => Some(record_features(t, &hits)?),
        None => None,
    };
    let without = records.as_ref().map_or(0, |r| {
        hits.iter()
            .filter(|h| !r.features.contains_key(&h.trai))
            .count()
    });
    if without > 0 {
        warnings.push(format!(
            "{without} hits have no transient record in the .tradb: their features are the \
             .pridb's"
        ));
    }
    let mut lab = to_sensor_hits(&hits, records.as_ref(), opts);
    lab.sort_by(|a, b| (a.0, a.1.time_s).partial_cmp(&(b.0, b.1.time_s)).unwrap());
    let end_time_s = match test.end_time_s {
        Some(t) => t,
        None => hits.iter().map(|h| h.time_s).fold(f64::NAN, f64::max),
    };
    let (summaries, win) = channel_summaries(&lab, records.as_ref(), end_time_s, opts);
    let sensor_hits: Vec<SensorHit> = lab.into_iter().map(|(_, h)| h).collect();
    let (location, located) = locate(test, &hits, opts, &mut warnings)?;
    let out = Out {
        dir: out_dir.join("ae"),
    };
    std::fs::create_dir_all(&out.dir).map_err(|error| AeError::Io {
        path: out.dir.clone(),
        error,
    })?;
    out.hits(&sensor_hits)?;
    out.bvalue_time(&win)?;
    out.cumulative(&sensor_hits, &[])?;
    out.catalogue(&[])?;
    out.located(&located)?;
    let summary = AnalyzeSummary {
        format_version: ldem_format::FORMAT_VERSION.to_string(),
        run_dir: out_dir.to_path_buf(),
        output_dir: out.dir.clone(),
        signal_unit: "V".to_string(),
        sensitivity_v_per_ms2: None,
        units: units_for(true),
        catalogue_units: catalogue_units(),
        options: opts.clone(),
        sensors: summaries,
        catalogue: None,
        location,
        missing_inputs: Vec::new(),
        warnings,
        files: OUTPUT_FILES.iter().map(|f| format!("ae/{f}")).collect(),
        laboratory: Some(LaboratoryTest {
            pridb: test.pridb.clone(),
            tradb: test.tradb.clone(),
            sensors: test.sensors.clone(),
            features_from: if records.is_some() { "tradb" } else { "pridb" }.to_string(),
            hits_without_record: without,
            end_time_s,
            end_time_from: if test.end_time_s.is_some() {
                "given"
            } else {
                "last hit"
            }
            .to_string(),
        }),
        synthesis: None,
    };
    out.summary(&summary)?;
    Ok(summary)
}

/// The features computed from the transient records of a `.tradb`, by TRAI, and each channel's
/// sample rate and record count.
struct Records {
    features: BTreeMap<i64, HitFeatures>,
    channels: BTreeMap<i64, (f64, usize)>,
}

/// Reads the records of `path` one at a time and keeps the features of those a hit of `hits`
/// names, each with that hit's threshold (in eu and nV·s).
fn record_features(path: &Path, hits: &[pridb::PriHit]) -> Result<Records, AeError> {
    let thresholds: BTreeMap<i64, f64> = (hits.iter())
        .filter(|h| h.trai > 0)
        .map(|h| (h.trai, h.threshold_v))
        .collect();
    let mut out = Records {
        features: BTreeMap::new(),
        channels: BTreeMap::new(),
    };
    tradb::for_each_record(path, true, |r, x| {
        let c = out
            .channels
            .entry(r.channel)
            .or_insert((r.samplerate_hz, 0));
        c.1 += 1;
        if let Some(&thr) = thresholds.get(&r.trai) {
            let mut f = hit_features(&x, r.samplerate_hz, thr)?;
            f.energy /= EU_V2S;
            f.signal_strength *= 1e9;
            out.features.insert(r.trai, f);
        }
        Ok(())
    })?;
    Ok(out)
}

/// The features of a `.pridb` hit as the acquisition stored them, in ldem's hit features.
fn stored_features(h: &pridb::PriHit) -> HitFeatures {
    HitFeatures {
        amplitude: h.amplitude_v,
        amplitude_db: amplitude_db(h.amplitude_v),
        rise_time_s: h.rise_time_s,
        duration_s: h.duration_s,
        counts: h.counts.max(0) as u64,
        energy: h.energy_eu,
        signal_strength: h.signal_strength_nvs,
        rms: h.rms_v,
        ra: h.rise_time_s / h.amplitude_v,
        af_hz: if h.duration_s > 0.0 {
            h.counts as f64 / h.duration_s
        } else {
            0.0
        },
        ..HitFeatures::default()
    }
}

/// Each hit as a sensor's hit (`ch<channel>`), with its channel.
fn to_sensor_hits(
    hits: &[pridb::PriHit],
    records: Option<&Records>,
    opts: &AnalyzeOptions,
) -> Vec<(i64, SensorHit)> {
    (hits.iter())
        .map(|h| {
            let f = (records.and_then(|r| r.features.get(&h.trai)).copied())
                .unwrap_or_else(|| stored_features(h));
            let hit = SensorHit {
                sensor: channel_name(h.channel),
                time_s: h.time_s,
                threshold: h.threshold_v,
                class: rafa::classify(f.ra, f.af_hz, opts.ra_af_slope),
                f,
                record: None,
            };
            (h.channel, hit)
        })
        .collect()
}

/// The sensor name of channel `c`.
fn channel_name(c: i64) -> String {
    format!("ch{c}")
}

/// The summary and windowed b-values of each channel of `hits` (sorted by channel and time).
fn channel_summaries(
    hits: &[(i64, SensorHit)],
    records: Option<&Records>,
    end_time_s: f64,
    opts: &AnalyzeOptions,
) -> (Vec<SensorSummary>, Vec<(String, WindowB)>) {
    let mut summaries = Vec::new();
    let mut all_windows = Vec::new();
    let channels: Vec<i64> = {
        let mut c: Vec<i64> = hits.iter().map(|h| h.0).collect();
        c.dedup();
        c
    };
    for c in channels {
        let own: Vec<&SensorHit> = hits.iter().filter(|h| h.0 == c).map(|h| &h.1).collect();
        let times: Vec<f64> = own.iter().map(|h| h.time_s).collect();
        let mags: Vec<f64> = (own.iter())
            .map(|h| bvalue::magnitude_from_db(h.f.amplitude_db))
            .collect();
        let stats = bstats(&mags, opts, "amplitude_db / 20 (dB_AE re 1 uV)");
        let win = windows(&times, &mags, stats.mc, opts);
        let mut thresholds: Vec<f64> = own.iter().map(|h| h.threshold).collect();
        thresholds.sort_by(f64::total_cmp);
        let (rate, samples) = records
            .and_then(|r| r.channels.get(&c).copied())
            .unwrap_or((f64::NAN, 0));
        let name = channel_name(c);
        summaries.push(SensorSummary {
            name: name.clone(),
            sample_rate_hz: rate,
            filter: "the laboratory's acquisition".to_string(),
            samples,
            threshold: thresholds
                .get(thresholds.len() / 2)
                .copied()
                .unwrap_or(f64::NAN),
            threshold_ms2: f64::NAN,
            threshold_unit: "V".to_string(),
            threshold_source: "recorded".to_string(),
            threshold_how: "each hit's own, as the .pridb records it (its median here)".to_string(),
            noise_end_time_s: None,
            hits: own.len(),
            hits_at_max_duration: 0,
            counting_bound_share: counting_bound_share(&times, end_time_s, opts.hdt_s + opts.hlt_s),
            total_energy: own.iter().map(|h| h.f.energy).sum(),
            bvalue: stats,
            ra_af: rafa::count_classes(own.iter().map(|h| (h.f.ra, h.f.af_hz)), opts.ra_af_slope),
            bvalue_windows: win.len(),
        });
        all_windows.extend(win.into_iter().map(|w| (name.clone(), w)));
    }
    (summaries, all_windows)
}

/// The hit events located from the sensors' positions of `test.sensors` at the options' wave
/// speed; none, with the reason, without either.
fn locate(
    test: &LabTest,
    hits: &[pridb::PriHit],
    opts: &AnalyzeOptions,
    warnings: &mut Vec<String>,
) -> Result<(Option<LocationSummary>, Vec<Located>), AeError> {
    let Some(path) = &test.sensors else {
        let (s, l) = hitevents::unlocated("no sensor positions (give --sensors)");
        return Ok((Some(s), l));
    };
    let positions = read_sensor_positions(path)?;
    let Some(speed) = opts.location_speed_m_per_s else {
        return Err(AeError::InvalidParameter {
            name: "--speed".to_string(),
            value: "none".to_string(),
            reason: "locating a laboratory test's hit events needs its wave speed, m/s".to_string(),
        });
    };
    let channels: Vec<i64> = positions.keys().copied().collect();
    let unplaced: Vec<i64> = {
        let mut c: Vec<i64> = (hits.iter())
            .map(|h| h.channel)
            .filter(|c| !positions.contains_key(c))
            .collect();
        c.dedup();
        c
    };
    if !unplaced.is_empty() {
        warnings.push(format!(
            "channels {unplaced:?} have no position in {}: their hits are not located",
            path.display()
        ));
    }
    let mut times: Vec<HitTime> = (hits.iter())
        .filter_map(|h| {
            let sensor = channels.iter().position(|c| *c == h.channel)?;
            Some(HitTime {
                sensor,
                time_s: h.time_s,
            })
        })
        .collect();
    times.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    let pos: Vec<[f64; 3]> = positions.values().copied().collect();
    let (s, l) = hitevents::locate_at(&pos, speed, &times, &[]);
    Ok((Some(s), l))
}

/// The CSV `channel, x_m, y_m, z_m` (`z_m` optional): each channel's position, m.
fn read_sensor_positions(path: &Path) -> Result<BTreeMap<i64, [f64; 3]>, AeError> {
    let column = |name: &str| crate::io::read_numeric_column(path, name);
    let channel = column("channel")?;
    let (x, y) = (column("x_m")?, column("y_m")?);
    let z = column("z_m").unwrap_or_else(|_| vec![0.0; channel.len()]);
    let mut out = BTreeMap::new();
    for (i, c) in channel.iter().enumerate() {
        if c.fract() != 0.0 || out.insert(*c as i64, [x[i], y[i], z[i]]).is_some() {
            return Err(crate::vallen::bad(
                path,
                format!(
                    "line {}: channel {c} is not a whole number, or comes twice",
                    i + 2
                ),
            ));
        }
    }
    Ok(out)
}
