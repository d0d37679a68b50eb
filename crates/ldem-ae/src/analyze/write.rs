//! The files of `RUN_DIR/ae/`: each written to `NAME.tmp` and renamed over `NAME` when whole,
//! so that an analysis cut short leaves the previous file, not a truncated one; and the number
//! format of their columns.

use std::collections::BTreeMap;
use std::fs;
use std::path::PathBuf;

use super::sensors::SensorHit;
use super::AnalyzeSummary;
use crate::bvalue::WindowB;
use crate::catalogue::AeEvent;
use crate::hitevents::Located;
use crate::AeError;

/// Formats a float for CSV: plain decimals in a readable range, exponent form outside it.
pub fn fmt_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// The output folder `RUN_DIR/ae`.
pub(super) struct Out {
    pub(super) dir: PathBuf,
}

impl Out {
    /// `name` while it is written: [`Out::finish`] renames it over `name`, so that an
    /// analysis cut short leaves the previous file whole, not a truncated one.
    fn partial(&self, name: &str) -> PathBuf {
        self.dir.join(format!("{name}.tmp"))
    }
    fn writer(&self, name: &str, header: &[&str]) -> Result<csv::Writer<fs::File>, AeError> {
        let path = self.partial(name);
        let f = fs::File::create(&path).map_err(|error| AeError::Io {
            path: path.clone(),
            error,
        })?;
        let mut w = csv::Writer::from_writer(f);
        w.write_record(header).map_err(|e| self.err(name, e))?;
        Ok(w)
    }
    fn err(&self, name: &str, e: csv::Error) -> AeError {
        AeError::Io {
            path: self.dir.join(name),
            error: std::io::Error::other(e.to_string()),
        }
    }
    fn io(&self, name: &str, error: std::io::Error) -> AeError {
        AeError::Io {
            path: self.dir.join(name),
            error,
        }
    }
    /// Renames the finished `name.tmp` over `name`.
    fn commit(&self, name: &str) -> Result<(), AeError> {
        fs::rename(self.partial(name), self.dir.join(name)).map_err(|e| self.io(name, e))
    }
    fn finish(&self, name: &str, mut w: csv::Writer<fs::File>) -> Result<(), AeError> {
        w.flush().map_err(|e| self.io(name, e))?;
        self.commit(name)
    }
    fn write_whole(&self, name: &str, text: &str) -> Result<(), AeError> {
        fs::write(self.partial(name), text).map_err(|e| self.io(name, e))?;
        self.commit(name)
    }

    /// Writes the CSV file `name` of `header` and `rows`.
    fn table<R>(&self, name: &str, header: &[&str], rows: R) -> Result<(), AeError>
    where
        R: IntoIterator<Item = Vec<String>>,
    {
        let mut w = self.writer(name, header)?;
        for row in rows {
            w.write_record(row).map_err(|e| self.err(name, e))?;
        }
        self.finish(name, w)
    }

    /// `hits.csv`: the hits sensor by sensor, numbered within each.
    pub(super) fn hits(&self, hits: &[SensorHit]) -> Result<(), AeError> {
        let header = [
            "sensor",
            "hit",
            "time_s",
            "amplitude",
            "amplitude_db",
            "rise_time_s",
            "duration_s",
            "counts",
            "energy",
            "signal_strength",
            "rms",
            "ra",
            "af_hz",
            "class",
            "threshold",
        ];
        let mut per_sensor: BTreeMap<&str, usize> = BTreeMap::new();
        let rows = hits.iter().map(|h| {
            let k = per_sensor.entry(h.sensor.as_str()).or_insert(0);
            *k += 1;
            let f = &h.f;
            vec![
                h.sensor.clone(),
                k.to_string(),
                fmt_f64(h.time_s),
                fmt_f64(f.amplitude),
                fmt_f64(f.amplitude_db),
                fmt_f64(f.rise_time_s),
                fmt_f64(f.duration_s),
                f.counts.to_string(),
                fmt_f64(f.energy),
                fmt_f64(f.signal_strength),
                fmt_f64(f.rms),
                fmt_f64(f.ra),
                fmt_f64(f.af_hz),
                h.class.name().to_string(),
                fmt_f64(h.threshold),
            ]
        });
        self.table("hits.csv", &header, rows)
    }

    /// `bvalue_time.csv`: the windowed b-values of each source.
    pub(super) fn bvalue_time(&self, windows: &[(String, WindowB)]) -> Result<(), AeError> {
        let rows = windows.iter().map(|(src, v)| {
            vec![
                src.clone(),
                fmt_f64(v.window_end_time_s),
                fmt_f64(v.value.b),
                fmt_f64(v.value.sigma),
                v.value.n.to_string(),
            ]
        });
        let header = ["source", "window_end_time_s", "b", "sigma", "n"];
        self.table("bvalue_time.csv", &header, rows)
    }

    /// `cumulative.csv`: per sensor (its hits are in time order), then the catalogue.
    pub(super) fn cumulative(
        &self,
        hits: &[SensorHit],
        clusters: &[AeEvent],
    ) -> Result<(), AeError> {
        let mut acc: BTreeMap<&str, (usize, f64)> = BTreeMap::new();
        let of_hits = hits.iter().map(|h| {
            let a = acc.entry(h.sensor.as_str()).or_insert((0, 0.0));
            a.0 += 1;
            a.1 += h.f.energy;
            vec![
                fmt_f64(h.time_s),
                h.sensor.clone(),
                a.0.to_string(),
                fmt_f64(a.1),
            ]
        });
        let mut e_acc = 0.0;
        let of_clusters = clusters.iter().enumerate().map(|(i, c)| {
            e_acc += c.energy_j;
            vec![
                fmt_f64(c.time_s),
                "catalogue".to_string(),
                (i + 1).to_string(),
                fmt_f64(e_acc),
            ]
        });
        let header = ["time_s", "source", "cumulative_hits", "cumulative_energy"];
        self.table("cumulative.csv", &header, of_hits.chain(of_clusters))
    }

    /// `catalogue_events.csv`: the clustered bar events.
    pub(super) fn catalogue(&self, clusters: &[AeEvent]) -> Result<(), AeError> {
        let rows = clusters.iter().enumerate().map(|(i, c)| {
            vec![
                (i + 1).to_string(),
                fmt_f64(c.time_s),
                fmt_f64(c.position[0]),
                fmt_f64(c.position[1]),
                fmt_f64(c.position[2]),
                c.bars.to_string(),
                fmt_f64(c.energy_j),
                fmt_f64(c.magnitude),
            ]
        });
        let header = [
            "event",
            "time_s",
            "x_m",
            "y_m",
            "z_m",
            "bars",
            "energy_j",
            "magnitude",
        ];
        self.table("catalogue_events.csv", &header, rows)
    }

    /// `located_events.csv`: the located hit events and the catalogue events they match.
    pub(super) fn located(&self, located: &[Located]) -> Result<(), AeError> {
        let rows = located.iter().enumerate().map(|(i, l)| {
            vec![
                (i + 1).to_string(),
                fmt_f64(l.origin_time_s),
                fmt_f64(l.position[0]),
                fmt_f64(l.position[1]),
                fmt_f64(l.position[2]),
                l.sensors.to_string(),
                fmt_f64(l.residual_s),
                l.matched.map_or(String::new(), |m| (m.0 + 1).to_string()),
                l.matched.map_or(String::new(), |m| fmt_f64(m.1)),
            ]
        });
        let header = [
            "event",
            "origin_time_s",
            "x_m",
            "y_m",
            "z_m",
            "sensors",
            "residual_s",
            "catalogue_event",
            "error_m",
        ];
        self.table("located_events.csv", &header, rows)
    }

    /// `ae_summary.json`.
    pub(super) fn summary(&self, summary: &AnalyzeSummary) -> Result<(), AeError> {
        let path = self.dir.join("ae_summary.json");
        let text = serde_json::to_string_pretty(summary).map_err(|e| AeError::Io {
            path,
            error: std::io::Error::other(e.to_string()),
        })?;
        self.write_whole("ae_summary.json", &(text + "\n"))
    }
}
