//! RA–AF classification on known points and catalogue clustering on a hand-made catalogue.

use ldem_ae::catalogue::{
    cluster_events, event_magnitude, BarEvent, ClusterParams, EventKind, KindFilter,
};
use ldem_ae::rafa::{classify, count_classes, CrackClass};

#[test]
fn ra_af_known_points() {
    // Line AF = slope·RA with slope 1e6 Hz per s/V (1 kHz per ms/V).
    let s = 1e6;
    assert_eq!(classify(1e-4, 5e5, s), CrackClass::Tensile); // line at 100 Hz, far above
    assert_eq!(classify(1e-2, 5e3, s), CrackClass::Shear); // line at 1e4 Hz, below
    assert_eq!(classify(1e-3, 1e3, s), CrackClass::Tensile); // on the line: tensile
    assert_eq!(classify(1e-3, 999.0, s), CrackClass::Shear); // just below
                                                             // The slope is a parameter: (1e-3 s/V, 5e4 Hz) is tensile for 1e6 (line 1e3 Hz) and shear
                                                             // for 1e8 (line 1e5 Hz).
    assert_eq!(classify(1e-3, 5e4, 1e6), CrackClass::Tensile);
    assert_eq!(classify(1e-3, 5e4, 1e8), CrackClass::Shear);
    let c = count_classes([(1e-4, 5e5), (1e-2, 5e3), (1e-3, 1e3), (1e-3, 999.0)], s);
    assert_eq!((c.tensile, c.shear), (2, 2));
}

fn ev(time_s: f64, x: f64, y: f64, bar: u64, kind: EventKind, energy_j: f64) -> BarEvent {
    BarEvent {
        time_s,
        t_norm: f64::NAN,
        bar,
        kind,
        bar_type: "normal".into(),
        position: [x, y, 0.0],
        critical_strain: 1e-4,
        energy_j,
    }
}

#[test]
fn clustering_of_a_hand_made_catalogue() {
    use EventKind::*;
    // R = 0.01 m, T = 1e-5 s. Given out of time order on purpose.
    let events = vec![
        ev(1.05e-4, 0.018, 0.0, 6, Damage, 1e-6), // 0: D (0.018 from 4: apart, until 5 links)
        ev(0.0, 0.0, 0.0, 1, Damage, 1e-6),       // 1: A
        ev(5e-6, 0.005, 0.0, 1, Rupture, 2e-6),   // 2: A (same bar as 1, 5 mm, 5 µs)
        ev(1.4e-5, 0.012, 0.0, 2, Rupture, 3e-6), // 3: A by chaining (14 µs after 1, 9 µs / 7 mm after 2)
        ev(1.5e-5, 0.5, 0.5, 3, Damage, 4e-6),    // 4: B, far away
        ev(1.0e-4, 0.0, 0.0, 4, Damage, 5e-6),    // 5: C, same place as A but 86 µs later
        ev(1.08e-4, 0.009, 0.0, 5, Rupture, 6e-6), // 6: within 9 mm of 5 and of 0: merges C and D
    ];
    let p = ClusterParams {
        radius_m: 0.01,
        time_s: 1e-5,
    };
    let c = cluster_events(&events, &p, KindFilter::All).unwrap();
    let groups: Vec<Vec<usize>> = c.iter().map(|e| e.members.clone()).collect();
    assert_eq!(groups, vec![vec![1, 2, 3], vec![4], vec![5, 0, 6]]);
    // Cluster A: first member's time, mean position, distinct bars 1 and 2, summed energy.
    assert_eq!(c[0].time_s, 0.0);
    assert_eq!(c[0].bars, 2);
    // Sums of three decimals: 1e-18 J absorbs the rounding.
    assert!((c[0].energy_j - 6e-6).abs() < 1e-18);
    assert!((c[0].position[0] - 0.017 / 3.0).abs() < 1e-15);
    assert!((c[0].magnitude - 0.5 * (6e-6f64).log10()).abs() < 1e-12);
    assert_eq!(c[2].bars, 3);
    // Only ruptures: 2 and 3 still chain (7 mm, 9 µs); 6 is alone.
    let r = cluster_events(&events, &p, KindFilter::Rupture).unwrap();
    let groups: Vec<Vec<usize>> = r.iter().map(|e| e.members.clone()).collect();
    assert_eq!(groups, vec![vec![2, 3], vec![6]]);
    // A zero window leaves every event alone, except exact coincidences (none here).
    let z = cluster_events(
        &events,
        &ClusterParams {
            radius_m: 0.0,
            time_s: 0.0,
        },
        KindFilter::All,
    )
    .unwrap();
    assert_eq!(z.len(), 7);
    // Bad windows are errors.
    assert!(cluster_events(
        &events,
        &ClusterParams {
            radius_m: -1.0,
            time_s: 0.0
        },
        KindFilter::All
    )
    .is_err());
    assert!(cluster_events(&[], &p, KindFilter::All).unwrap().is_empty());
}

/// A kind filter's name is the word docs/files.md gives for `kinds_used`, and the word its
/// options key `catalogue_kinds` is written as.
#[test]
fn kind_filter_names_are_the_words_of_the_file() {
    for (k, word) in [
        (KindFilter::All, "all"),
        (KindFilter::Damage, "damage"),
        (KindFilter::Rupture, "rupture"),
    ] {
        assert_eq!(k.name(), word);
        assert_eq!(serde_json::to_value(k).unwrap(), word);
    }
}

#[test]
fn magnitude_definition() {
    // ½·log10(E/1 J): 1e-6 J → −3; a zero energy has no magnitude.
    assert!((event_magnitude(1e-6) + 3.0).abs() < 1e-12);
    assert!(event_magnitude(0.0).is_nan());
}
