//! The ready decks of `ldem preset`: the paper's three applications at the paper's resolution
//! (`examples/*.toml`, embedded in the binary) and the quick `demo`.

/// A preset: name, one-line description, deck text.
pub struct Preset {
    /// Name for `ldem preset NAME`.
    pub name: &'static str,
    /// What it is.
    pub about: &'static str,
    /// The deck.
    pub text: String,
}

const SHEAR_PLATE: &str = include_str!("../../../examples/shear-plate.toml");

/// The shear plate with `mpa` MPa of equal biaxial pre-compression.
fn shear_plate(mpa: f64) -> String {
    if mpa == 0.0 {
        return SHEAR_PLATE.to_string();
    }
    SHEAR_PLATE
        .replace("pressure = 0.0", &format!("pressure = {:.1}e6", mpa))
        .replace(
            "title = \"Shear plate, 0 MPa pre-compression\"",
            &format!("title = \"Shear plate, {mpa} MPa pre-compression\""),
        )
}

/// Every preset.
pub fn all() -> Vec<Preset> {
    vec![
        Preset {
            name: "demo",
            about: "a coarse Brazilian disk (24x24x3 modules) that splits in seconds",
            text: include_str!("../../../examples/demo.toml").to_string(),
        },
        Preset {
            name: "brazilian-disk",
            about: "Brazilian test of the paper, 40x40x5 modules; mesh orientation: --set lattice.rotation_deg=15",
            text: include_str!("../../../examples/brazilian-disk.toml").to_string(),
        },
        Preset {
            name: "notched-beam",
            about: "notched concrete beam in three-point bending, 168x20x20 modules",
            text: include_str!("../../../examples/notched-beam.toml").to_string(),
        },
        Preset {
            name: "shear-plate",
            about: "plate in pure shear, 125x125x10 modules, no pre-compression",
            text: shear_plate(0.0),
        },
        Preset {
            name: "shear-plate-1mpa",
            about: "the shear plate with 1 MPa of biaxial pre-compression",
            text: shear_plate(1.0),
        },
        Preset {
            name: "shear-plate-3mpa",
            about: "the shear plate with 3 MPa of biaxial pre-compression",
            text: shear_plate(3.0),
        },
    ]
}

/// The preset called `name`.
pub fn find(name: &str) -> Option<Preset> {
    all().into_iter().find(|p| p.name == name)
}
