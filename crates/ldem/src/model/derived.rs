//! The derived model as `ldem check` shows it and `model.json` stores it
//! ([`ldem_format::DerivedModel`]): counts, masses, the time step and its stability bound, and
//! the material constants of Eqs. 1–2, 7–8, 12–16 for both bar types (the spirit of the
//! paper's Table 2).

use crate::deck::PlatenMotionDeck;
use crate::geometry::lattice::BarType;
use crate::geometry::lattice::{in_box, GEOMETRY_TOLERANCE};
use crate::loading::platen::Drive;
use crate::model::Model;
use ldem_format::{
    BarTypeInfo, BoundaryInfo, DerivedModel, MaterialInfo, NodeSetInfo, PlatenInfo,
    RandomFieldInfo, Realised, RegionField, RequestedField, SensorInfo, FORMAT_VERSION,
};

/// What `model.json` says of all the bars of a model: the normal bars' count and the random
/// fields as realised over the bars. Computed while the model holds every bar (a process of a
/// run over several keeps it before it frees the others' bars: [`Model::all_bars`]).
#[derive(Clone, Debug, PartialEq)]
pub struct AllBars {
    /// Normal bars.
    pub bars_normal: usize,
    /// `G_f` per bar as the field drew it (a region's factor taken out), N/m.
    pub fracture_energy: Realised,
    /// `ε_p` per bar as the field gives it (a region's factor taken out).
    pub critical_strain: Realised,
    /// `E` per bar, Pa.
    pub young_modulus: Realised,
    /// The bars of each region with a critical-strain factor, with it.
    pub regions: Vec<RegionField>,
}

/// [`AllBars`] of a model that holds every bar.
pub fn all_bars(model: &Model) -> AllBars {
    assert_eq!(
        model.held_bars(),
        0..model.bars(),
        "a model that holds every bar"
    );
    let bars = 0..model.bars();
    let regions = &model.deck.material.region;
    let tol = GEOMETRY_TOLERANCE * model.deck.lattice.module_length;
    // whether bar b's midpoint (ideal positions, as the build tested it) lies in region r
    let inside = |b: usize, r: &crate::deck::RegionDeck| {
        let [na, nb] = model.bar_nodes[b].map(|n| model.lattice.positions[n as usize]);
        in_box(
            std::array::from_fn(|c| 0.5 * (na[c] + nb[c])),
            &r.bounds,
            tol,
        )
    };
    // the factors the build multiplied into each bar's ε_p (Model::build's bar constants)
    let factor = |b: usize| -> f64 {
        (regions.iter())
            .filter(|r| inside(b, r))
            .map(|r| r.critical_strain_factor)
            .product()
    };
    let scaled: Vec<RegionField> = (regions.iter().enumerate())
        .filter(|(_, r)| r.critical_strain_factor != 1.0)
        .map(|(i, r)| {
            let of = || bars.clone().filter(|&b| inside(b, r));
            RegionField {
                region: i,
                critical_strain_factor: r.critical_strain_factor,
                bars: of().count(),
                fracture_energy_n_per_m: realised(of().map(|b| model.bar_fracture_energy(b))),
                critical_strain: realised(of().map(|b| model.critical_strain[b])),
            }
        })
        .collect();
    AllBars {
        bars_normal: (bars.clone())
            .filter(|&b| model.bar_type(b) == BarType::Normal)
            .count(),
        fracture_energy: Realised::of(bars.clone().map(|b| {
            let f = factor(b);
            model.bar_fracture_energy(b) / (f * f)
        })),
        critical_strain: Realised::of(bars.clone().map(|b| model.critical_strain[b] / factor(b))),
        young_modulus: Realised::of(bars.map(|b| model.bar_young_modulus(b))),
        regions: scaled,
    }
}

/// [`Realised`] of values that are not counted beforehand.
fn realised(v: impl Iterator<Item = f64>) -> Realised {
    let v: Vec<f64> = v.collect();
    Realised::of(v.into_iter())
}

/// The derived model (`model.json`, keys of docs/files.md).
pub fn derived_model(model: &Model) -> DerivedModel {
    let all = model.all_bars.clone().unwrap_or_else(|| all_bars(model));
    let deck = &model.deck;
    let (e, rho) = (deck.material.young_modulus, deck.material.density);
    let m = &model.material;
    let l = deck.lattice.module_length;
    DerivedModel {
        format_version: FORMAT_VERSION.into(),
        title: deck.title.clone(),
        nodes: model.nodes(),
        bars: model.bars(),
        bars_normal: all.bars_normal,
        bars_diagonal: model.bars() - all.bars_normal,
        modules: model.lattice.modules,
        module_length_m: l,
        total_mass_kg: model.mass.iter().sum::<f64>(),
        time_step_s: model.time_step,
        stable_time_step_s: model.stable_time_step,
        gershgorin_time_step_s: model.gershgorin_time_step,
        power_iterations: model.power_iterations,
        // Δt in units of L/c_p with c_p = sqrt(E/ρ), the scale of theory.md §3
        time_step_over_l_by_cp: model.time_step * (e / rho).sqrt() / l,
        // uniaxial-strain wave speed sqrt(C11/ρ), C11 = 2ΦE + 8δΦE/9 (theory.md §2)
        p_wave_speed_m_per_s: ((2.0 * m.phi + 8.0 * m.delta * m.phi / 9.0) * e / rho).sqrt(),
        steps: model.steps,
        duration_s: deck.solver.duration,
        damping_per_s: model.damping,
        stiffness_damping_s: model.stiffness_damping,
        load_against: deck.output.load_against.clone(),
        sampling_rate_hz: 1.0 / (model.time_step * deck.output.sensors_every as f64),
        memory_estimate_bytes: model.memory_estimate_bytes(),
        boundaries: (model.boundaries.iter())
            .map(|b| BoundaryInfo {
                name: b.name.clone(),
                nodes: b.nodes.len(),
                motion_direction: b.motion_direction,
            })
            .collect(),
        loads: (model.loads.iter())
            .map(|l| node_set(&l.name, l.nodes.len()))
            .collect(),
        contact_scan_every_steps: (!model.platens.is_empty())
            .then(|| crate::model::scan::scan_interval(model)),
        platens: platens(model),
        gauges: (model.gauges.iter())
            .map(|g| node_set(&g.name, g.nodes().len()))
            .collect(),
        sensors: sensors(model),
        material: material(model),
        random_field: random_field(model, &all),
        warnings: model.warnings.clone(),
    }
}

fn node_set(name: &str, nodes: usize) -> NodeSetInfo {
    NodeSetInfo {
        name: name.to_string(),
        nodes,
    }
}

/// The platens as the model built them.
fn platens(model: &Model) -> Vec<PlatenInfo> {
    let finite = |i: f64| i.is_finite().then_some(i);
    (model.platens.iter().zip(&model.deck.platen))
        .map(|(p, d)| PlatenInfo {
            name: p.name.clone(),
            drive: p.drive_name().to_string(),
            normal: p.normal,
            candidate_nodes: p.candidates.len(),
            capped_nodes: p.capped(),
            initial_gap_m: p.initial_gap,
            seating_m: p.seating,
            reach_m: p.reach,
            mass_kg: match p.drive {
                Drive::Force { mass, .. } => Some(mass),
                _ => None,
            },
            servo_gain_per_s: match p.drive {
                Drive::Servo { gain, .. } => Some(gain),
                _ => None,
            },
            servo_integral_time_s: match &d.motion {
                PlatenMotionDeck::Servo { servo } => servo.integral_time,
                _ => None,
            },
            rotation: if p.seat.is_some() { "free" } else { "fixed" }.to_string(),
            seat_axes: p.seat.map(|s| s.axes),
            seat_inertia_kg_m2: p.seat.map(|s| s.inertia.map(finite)),
        })
        .collect()
}

/// The sensors with their nodes' initial positions and the deck's acquisition chains.
fn sensors(model: &Model) -> Vec<SensorInfo> {
    (model.sensors.iter().zip(&model.deck.sensor))
        .map(|(s, d)| SensorInfo {
            name: s.name.clone(),
            node: s.node,
            position_m: model.x0[s.node as usize],
            direction: s.direction,
            acquisition: d
                .acquisition
                .as_ref()
                .and_then(|a| serde_json::to_value(a).ok()),
        })
        .collect()
}

/// The material of the deck and the constants of both bar types.
fn material(model: &Model) -> MaterialInfo {
    let (m, d) = (&model.material, &model.deck.material);
    let bar = |t: BarType| {
        let p = m.of(t);
        BarTypeInfo {
            length_m: p.length_m,
            area_m2: p.area_m2,
            ea_n: p.ea_n,
            fracture_area_m2: p.fracture_area_m2,
            kr: p.kr,
            l_cr_m: p.l_cr_m,
            limit_strain_mean: p.kr * m.critical_strain_mean,
            fracture_energy_per_bar_j: d.fracture_energy * p.fracture_area_m2,
        }
    };
    MaterialInfo {
        young_modulus_pa: d.young_modulus,
        poisson_ratio: d.poisson_ratio,
        density_kg_m3: d.density,
        fracture_energy_n_per_m: d.fracture_energy,
        phi: m.phi,
        delta: m.delta,
        d_eq_m: m.d_eq_m,
        critical_strain_mean: m.critical_strain_mean,
        tensile_strength_bar_pa: d.young_modulus * m.critical_strain_mean,
        normal: bar(BarType::Normal),
        diagonal: bar(BarType::Diagonal),
    }
}

/// The random fields as asked for and as realised over the model's bars, a region's
/// critical-strain factor taken out (it scales `ε_p` and, squared, `G_f` of its bars); the
/// regions' bars apart, with it.
fn random_field(model: &Model, all: &AllBars) -> RandomFieldInfo {
    let m = &model.deck.material;
    RandomFieldInfo {
        correlation: serde_json::to_value(m.correlation)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        correlation_length_m: m.correlation_length,
        requested: RequestedField {
            fracture_energy_mean_n_per_m: m.fracture_energy,
            fracture_energy_cv: m.fracture_energy_cv,
            young_modulus_cv: m.young_modulus_cv,
        },
        fracture_energy_n_per_m: all.fracture_energy,
        critical_strain: all.critical_strain,
        young_modulus_pa: all.young_modulus,
        regions: all.regions.clone(),
    }
}
