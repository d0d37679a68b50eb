//! A synthetic run folder with physically plausible curves, written with the same file formats
//! as `ldem run` (docs/files.md): a notched beam in three-point bending that softens after a peak,
//! a crack that grows from the notch, AE bursts at the bar events, and an `ae/` folder.
#![allow(dead_code)]

#[path = "../../../ldem-vtk/tests/support/mod.rs"]
mod support;

use ldem_format::{AeSummary, ChannelPeak, EnergySummary, Records, Summary, FORMAT_VERSION};
use ldem_vtk::PvdWriter;
use std::collections::BTreeMap;
use std::path::Path;
pub use support::temp_dir;
use support::write_snapshot;

pub struct Spec {
    pub title: String,
    /// modules along x, y, z (module length 10 mm)
    pub modules: [usize; 3],
    pub damage_events: usize,
    pub rupture_events: usize,
    pub sensor_rows: usize,
    pub history_rows: usize,
    pub snapshots: usize,
    /// scales the peak load
    pub strength: f64,
    pub with_ae: bool,
}

impl Spec {
    pub fn tiny(title: &str) -> Self {
        Spec {
            title: title.into(),
            modules: [24, 6, 3],
            damage_events: 600,
            rupture_events: 150,
            sensor_rows: 3000,
            history_rows: 200,
            snapshots: 5,
            strength: 1.0,
            with_ae: true,
        }
    }
}

/// A small deterministic random generator (xorshift).
pub struct Rng(u64);
impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E3779B97F4A7C15) | 1)
    }
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let u = self.next().max(1e-12);
        let v = self.next();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

pub const L: f64 = 0.01;
pub const DURATION: f64 = 0.02;

/// Load–displacement law: linear, then softening after the peak.
fn force_of(u: f64, strength: f64) -> f64 {
    let up = 0.4e-3;
    let fp = 10_000.0 * strength;
    if u <= up {
        fp * (u / up) * (1.5 - 0.5 * (u / up) * (u / up))
    } else {
        fp * (-(u - up) / 0.25e-3).exp()
    }
}

/// A number as Rust's shortest exponent form (`1.5e-3`), a field of the fixture's CSV rows.
fn e(v: f64) -> String {
    format!("{v:e}")
}

/// Records that begin with the header of the columns `names` (apart by white space).
fn with_header(names: &str) -> Records {
    let mut r = Records::new();
    r.text(names.split_whitespace());
    r
}

/// Writes the records `r` gathered to `path`.
fn write_records(path: &Path, mut r: Records) {
    std::fs::write(path, r.take()).unwrap();
}

/// Writes `value` to `path` as the run folder's JSON files are: pretty-printed.
fn write_json(path: &Path, value: &impl serde::Serialize) {
    std::fs::write(path, serde_json::to_string_pretty(value).unwrap()).unwrap();
}

/// Writes the run folder; returns the lattice size (nodes, bars).
pub fn write_run(dir: &Path, s: &Spec) -> (usize, usize) {
    std::fs::create_dir_all(dir.join("snapshots")).unwrap();
    let [nx, ny, nz] = s.modules;
    let size = [nx as f64 * L, ny as f64 * L, nz as f64 * L];
    let v = 1.0e-3 / DURATION; // 1 mm over the run

    // ---- lattice: corner grid + module centres, normal and diagonal bars
    let corner = |i: usize, j: usize, k: usize| (i + (nx + 1) * (j + (ny + 1) * k)) as u32;
    let ncorner = (nx + 1) * (ny + 1) * (nz + 1);
    let centre = |i: usize, j: usize, k: usize| (ncorner + i + nx * (j + ny * k)) as u32;
    let mut pts = Vec::with_capacity(ncorner + nx * ny * nz);
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                pts.push([i as f64 * L, j as f64 * L, k as f64 * L]);
            }
        }
    }
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                pts.push([
                    (i as f64 + 0.5) * L,
                    (j as f64 + 0.5) * L,
                    (k as f64 + 0.5) * L,
                ]);
            }
        }
    }
    let mut lines: Vec<[u32; 2]> = Vec::new();
    let mut diagonal: Vec<bool> = Vec::new();
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                let a = corner(i, j, k);
                if i < nx {
                    lines.push([a, corner(i + 1, j, k)]);
                    diagonal.push(false);
                }
                if j < ny {
                    lines.push([a, corner(i, j + 1, k)]);
                    diagonal.push(false);
                }
                if k < nz {
                    lines.push([a, corner(i, j, k + 1)]);
                    diagonal.push(false);
                }
            }
        }
    }
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let c = centre(i, j, k);
                for dk in 0..2 {
                    for dj in 0..2 {
                        for di in 0..2 {
                            lines.push([c, corner(i + di, j + dj, k + dk)]);
                            diagonal.push(true);
                        }
                    }
                }
                if i + 1 < nx {
                    lines.push([c, centre(i + 1, j, k)]);
                    diagonal.push(false);
                }
                if j + 1 < ny {
                    lines.push([c, centre(i, j + 1, k)]);
                    diagonal.push(false);
                }
                if k + 1 < nz {
                    lines.push([c, centre(i, j, k + 1)]);
                    diagonal.push(false);
                }
            }
        }
    }
    let mid = |l: &[u32; 2]| {
        let a = pts[l[0] as usize];
        let b = pts[l[1] as usize];
        [
            (a[0] + b[0]) / 2.0,
            (a[1] + b[1]) / 2.0,
            (a[2] + b[2]) / 2.0,
        ]
    };
    let xc = size[0] / 2.0;

    // ---- deck, model, summary
    std::fs::write(
        dir.join("deck.toml"),
        format!(
            "title = \"{}\"\n\n[lattice]\nmodule_length = {}\nmodules = [{}, {}, {}]\n\n[solver]\nduration = {}\n",
            s.title, L, nx, ny, nz, DURATION
        ),
    )
    .unwrap();
    let steps = 20_000;
    let model = serde_json::json!({
        "nodes": pts.len(), "bars": lines.len(),
        "bars_normal": diagonal.iter().filter(|d| !**d).count(),
        "bars_diagonal": diagonal.iter().filter(|d| **d).count(),
        "modules": [nx, ny, nz], "total_mass_kg": size[0] * size[1] * size[2] * 2400.0,
        "time_step_s": DURATION / steps as f64, "stable_time_step_s": 1.7e-6, "steps": steps,
        "material": {"phi": 0.4, "delta": 1.125, "d_eq_m": 0.0708, "critical_strain_mean": 1.69706e-4,
            "normal": {"length_m": L, "area_m2": 4.0e-5, "ea_n": 1.2e6, "fracture_area_m2": 3.2e-5, "kr": 18.9, "l_cr_m": 0.0708},
            "diagonal": {"length_m": L * 0.866, "area_m2": 4.5e-5, "ea_n": 1.35e6, "fracture_area_m2": 2.8e-5, "kr": 21.8, "l_cr_m": 0.0613}}
    });
    write_json(&dir.join("model.json"), &model);

    // ---- history
    let mut header = vec!["time_s".to_string()];
    for b in ["top", "bottom"] {
        for c in ["ux", "uy", "uz", "fx", "fy", "fz"] {
            header.push(format!("{b}_{c}"));
        }
    }
    let energies =
        "kinetic_j elastic_j damping_j damage_j external_work_j bars_damaged bars_broken";
    header.extend(energies.split_whitespace().map(String::from));
    let mut h = Records::new();
    h.text(&header);
    let mut rng = Rng::new(7 + (s.strength * 1000.0) as u64);
    let mut work = 0.0;
    let mut u_prev = 0.0;
    let mut f_prev = 0.0;
    let (mut peak_f, mut peak_t, mut peak_u) = (0.0f64, 0.0, 0.0);
    let mut last = (0.0, 0.0, 0.0, 0.0, 0.0);
    for r in 0..s.history_rows {
        let t = DURATION * r as f64 / (s.history_rows - 1) as f64;
        let u = v * t;
        let f = force_of(u, s.strength) * (1.0 + 0.01 * rng.normal());
        work += 0.5 * (f + f_prev) * (u - u_prev);
        u_prev = u;
        f_prev = f;
        if f > peak_f {
            peak_f = f;
            peak_t = t;
            peak_u = u;
        }
        let k_stiff = 10_000.0 * s.strength / 0.4e-3;
        let elastic = 0.5 * f * f / k_stiff;
        let kinetic = 0.002 * work * (1.0 + (t * 900.0).sin()).abs();
        let damping = 0.06 * work;
        let damage = (work - elastic - kinetic - damping).max(0.0);
        let frac = (t / DURATION).powi(2);
        h.numbers(&[
            t,
            0.0,
            -u,
            0.0,
            0.0,
            -f,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.96 * f,
            0.0,
            kinetic,
            elastic,
            damping,
            damage,
            work,
            (s.damage_events as f64 * frac).floor(),
            (s.rupture_events as f64 * frac).floor(),
        ]);
        last = (kinetic, elastic, damping, damage, work);
    }
    write_records(&dir.join("history.csv"), h);
    let channel = |peak_force_n, displacement_at_peak_m| ChannelPeak {
        peak_force_n,
        peak_time_s: peak_t,
        displacement_at_peak_m,
    };
    let summary = Summary {
        format_version: FORMAT_VERSION.to_string(),
        steps,
        time_step_s: DURATION / steps as f64,
        simulated_time_s: DURATION,
        wall_seconds: 12.5,
        threads: 2,
        nodes: pts.len(),
        bars: lines.len(),
        bar_updates_per_second: 2.5e7,
        bars_damaged: s.damage_events,
        bars_broken: s.rupture_events,
        energy: EnergySummary {
            external_work_j: last.4,
            kinetic_j: last.0,
            elastic_j: last.1,
            damping_j: last.2,
            damage_j: last.3,
            balance_error: 0.0123,
        },
        channels: BTreeMap::from([
            ("top".to_string(), channel(peak_f, peak_u)),
            ("bottom".to_string(), channel(0.96 * peak_f, 0.0)),
        ]),
        completed: true,
        ..Summary::default()
    };
    write_json(&dir.join("summary.json"), &summary);

    // ---- events: damage from the notch (bottom, midspan) upward, ruptures after the peak
    let mut ev = with_header("time_s t_norm bar kind type x_m y_m z_m critical_strain energy_j");
    let mut times = Vec::new();
    let crack_y = |t: f64| (t / DURATION).powf(1.5) * size[1];
    for n in 0..s.damage_events {
        // more events near the peak, avalanche bursts
        let mut t = DURATION * (0.15 + 0.8 * rng.next().powf(0.7));
        if n % 37 == 0 {
            t = DURATION * 0.45;
        }
        let y = (crack_y(t) + 0.004 * rng.normal()).clamp(0.0, size[1]);
        let x = xc + 0.006 * rng.normal() * (1.0 + y / size[1]);
        let z = rng.next() * size[2];
        let diag = rng.next() < 0.6;
        let eps = 1.69706e-4 * (1.0 + 0.35 * rng.normal()).max(0.2) * if diag { 0.9 } else { 1.0 };
        let energy = 0.5 * 1.2e6 * eps * eps * L;
        times.push(t);
        ev.text([
            e(t),
            format!("{:.6}", t / DURATION),
            n.to_string(),
            "damage".into(),
            (if diag { "diagonal" } else { "normal" }).into(),
            e(x),
            e(y),
            e(z),
            e(eps),
            e(energy),
        ]);
    }
    for n in 0..s.rupture_events {
        let t = peak_t + (DURATION - peak_t) * rng.next();
        let y = (crack_y(t) * 0.8 + 0.002 * rng.normal()).clamp(0.0, size[1]);
        let x = xc + 0.002 * rng.normal();
        let z = rng.next() * size[2];
        let eps = 1.69706e-4 * (1.0 + 0.3 * rng.normal()).max(0.2);
        times.push(t);
        ev.text([
            e(t),
            format!("{:.6}", t / DURATION),
            n.to_string(),
            "rupture".into(),
            "normal".into(),
            e(x),
            e(y),
            e(z),
            e(eps),
            e(70.0 * 3.2e-5),
        ]);
    }
    write_records(&dir.join("events.csv"), ev);

    // ---- sensors: noise and decaying bursts at the events
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let dt = DURATION / s.sensor_rows as f64;
    let mut sig = vec![[0.0f64; 2]; s.sensor_rows];
    for (n, &t0) in times.iter().enumerate() {
        let i0 = (t0 / dt) as usize;
        let amp = 2.0e3 * (1.0 + 3.0 * rng.next()) * if n % 50 == 0 { 5.0 } else { 1.0 };
        let tau = 4.0e-5;
        let f0 = 60_000.0;
        let len = ((8.0 * tau) / dt).ceil() as usize + 1;
        for k in 0..len.min(s.sensor_rows.saturating_sub(i0)) {
            let tt = k as f64 * dt;
            let a = amp * (-tt / tau).exp() * (2.0 * std::f64::consts::PI * f0 * tt).sin();
            sig[i0 + k][0] += a;
            sig[i0 + k][1] += 0.6 * a;
        }
    }
    let mut sc = with_header("time_s S1 S2");
    for (i, row) in sig.iter().enumerate() {
        sc.numbers(&[
            i as f64 * dt,
            row[0] + 20.0 * rng.normal(),
            row[1] + 20.0 * rng.normal(),
        ]);
    }
    write_records(&dir.join("sensors.csv"), sc);

    // ---- snapshots
    let mut pvd = PvdWriter::create(&dir.join("snapshots.pvd")).unwrap();
    let bar_mid: Vec<[f64; 3]> = lines.iter().map(mid).collect();
    for sidx in 0..s.snapshots {
        let t = DURATION * sidx as f64 / (s.snapshots - 1).max(1) as f64;
        let u = v * t;
        let cy = crack_y(t);
        let disp: Vec<[f64; 3]> = pts
            .iter()
            .map(|p| {
                let xi = (p[0] - xc) / xc;
                let bend = -u * (1.0 - xi * xi);
                let open = if p[1] < cy {
                    0.3 * u * xi.signum() * (1.0 - p[1] / size[1].max(1e-9))
                } else {
                    0.0
                };
                [open, bend, 0.0]
            })
            .collect();
        let mut state = vec![0u8; lines.len()];
        let mut damage = vec![0.0f64; lines.len()];
        for (b, m) in bar_mid.iter().enumerate() {
            let dx = (m[0] - xc).abs();
            if m[1] < cy && dx < 1.2 * L {
                state[b] = if dx < 0.5 * L && m[1] < 0.8 * cy {
                    2
                } else {
                    1
                };
                damage[b] = if state[b] == 2 { 1.0 } else { 0.5 };
            }
        }
        let strain: Vec<f64> = damage.iter().map(|d| 1.0e-4 + 3.0e-4 * d).collect();
        let force: Vec<f64> = damage.iter().map(|d| 120.0 * (1.0 - d)).collect();
        let name = format!("snapshots/snap_{:04}.vtu", sidx);
        write_snapshot(
            &dir.join(&name),
            &pts,
            &lines,
            &disp,
            &state,
            [&damage, &strain, &force],
        )
        .unwrap();
        pvd.add(t, &name).unwrap();
    }

    // ---- ae/
    if s.with_ae {
        let ae = dir.join("ae");
        std::fs::create_dir_all(&ae).unwrap();
        let k = 2.0e10; // AF [Hz] = k * RA [s per m/s²]
        let mut hits = with_header(
            "sensor hit time_s amplitude amplitude_db rise_time_s duration_s counts energy \
             signal_strength rms ra af_hz class",
        );
        let mut cum = with_header("time_s source cumulative_hits cumulative_energy");
        let nh = 300;
        let mut ce = 0.0;
        for hh in 0..nh {
            let t = DURATION * (0.1 + 0.9 * (hh as f64 / nh as f64).powf(0.6));
            let amp = 1.0e3 * (1.0 + 9.0 * rng.next());
            let tensile = t < 0.55 * DURATION || rng.next() < 0.3;
            let rise = if tensile {
                5e-6 * (1.0 + rng.next())
            } else {
                4e-5 * (1.0 + rng.next())
            };
            let ra = rise / amp;
            let af = if tensile {
                k * ra * (2.0 + 3.0 * rng.next())
            } else {
                k * ra * (0.1 + 0.6 * rng.next())
            };
            let dur = 2e-4 * (1.0 + rng.next());
            let counts = (af * dur).round().max(1.0);
            let energy = amp * amp * dur * 1e-3;
            ce += energy;
            let sensor = if hh % 2 == 0 { "S1" } else { "S2" };
            hits.text([
                sensor.to_string(),
                hh.to_string(),
                e(t),
                e(amp),
                format!("{:.2}", 20.0 * (amp / 1e-6).log10()),
                e(rise),
                e(dur),
                counts.to_string(),
                e(energy),
                e(amp * dur),
                e(amp * 0.3),
                e(ra),
                e(af),
                (if tensile { "tensile" } else { "shear" }).into(),
            ]);
            let nh_s = if sensor == "S1" {
                hh / 2 + 1
            } else {
                hh / 3 + 1
            };
            cum.text([e(t), sensor.into(), nh_s.to_string(), e(ce / 2.0)]);
            cum.text([e(t), "catalogue".into(), (2 * hh + 1).to_string(), e(ce)]);
        }
        write_records(&ae.join("hits.csv"), hits);
        write_records(&ae.join("cumulative.csv"), cum);
        let mut bv = with_header("source window_end_time_s b sigma n");
        for src in ["S1", "catalogue"] {
            for w in 0..12 {
                let t = DURATION * (0.2 + 0.8 * w as f64 / 11.0);
                let b = 1.6 - 0.7 * (w as f64 / 11.0)
                    + 0.05 * rng.normal()
                    + if src == "S1" { 0.1 } else { 0.0 };
                bv.text([
                    src.to_string(),
                    e(t),
                    format!("{b:.4}"),
                    format!("{:.4}", 0.08 + 0.04 * rng.next()),
                    50.to_string(),
                ]);
            }
        }
        write_records(&ae.join("bvalue_time.csv"), bv);
        // catalogue events along a line across the specimen, and AE events located near them
        let mut cat = with_header("event time_s x_m y_m z_m bars energy_j magnitude");
        let mut loc = with_header(
            "event origin_time_s x_m y_m z_m sensors residual_s catalogue_event error_m",
        );
        for n in 0..40 {
            let (t, x, y) = (
                DURATION * (0.5 + 0.0125 * n as f64),
                0.02 + 0.001 * n as f64,
                0.03,
            );
            let event = (n + 1).to_string();
            cat.text([
                event.as_str(),
                &e(t),
                &e(x),
                &e(y),
                "0.005",
                "1",
                "1e-6",
                "-3",
            ]);
            if n % 8 == 0 {
                let located = (n / 8 + 1).to_string();
                loc.text([
                    located.as_str(),
                    &e(t),
                    &e(x + 0.002),
                    &e(y),
                    "0.005",
                    "4",
                    "1e-7",
                    &event,
                    "0.002",
                ]);
            }
        }
        write_records(&ae.join("catalogue_events.csv"), cat);
        write_records(&ae.join("located_events.csv"), loc);
        // the slope the analysis classified the hits with
        let ae_summary = AeSummary {
            format_version: FORMAT_VERSION.to_string(),
            options: serde_json::json!({ "ra_af_slope": k }),
            ..AeSummary::default()
        };
        write_json(&ae.join("ae_summary.json"), &ae_summary);
    }
    (pts.len(), lines.len())
}
