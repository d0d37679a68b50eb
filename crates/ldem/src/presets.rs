//! The ready decks of `ldem preset`: the paper's three applications at the paper's resolution
//! (`examples/*.toml`, embedded in the library) and the quick `demo`, as deck text for
//! [`crate::deck::Deck::parse`]. Above the deck only in that its texts are decks; it imports no
//! module.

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
const NOTCHED_BEAM: &str = include_str!("../../../examples/notched-beam.toml");
const BRAZILIAN_DISK: &str = include_str!("../../../examples/brazilian-disk.toml");

/// The notched beam under crack-mouth-opening control, as Carpinteri's experiment was run: the
/// load roller's velocity is set by a servo so that the clip gauge opens at 5 mm/s, which
/// takes the notch mouth to 0.4 mm in the 0.08 s of the run (the load-point preset reaches
/// about that opening), 2 µm of opening per P-wave transit of the beam: quasi-static for the
/// global response, as the load-point preset is.
fn notched_beam_cmod() -> String {
    replace_block(
        NOTCHED_BEAM,
        "# 10 mm/s, reached in steps",
        "\n\n",
        "# crack-mouth-opening control: the servo follows the gauge cmod at 5 mm/s\nmotion = { servo = { gauge = \"cmod\", rate = 5e-3 } }",
    )
    .replace(
        "title = \"Notched beam, three-point bending\"",
        "title = \"Notched beam, three-point bending, CMOD control\"",
    )
    .replace(
        "[output]\n",
        "[output]\n# the report plots the load against the controlled opening\nload_against = \"cmod\"\n",
    )
}

/// `text` with the part from the line starting `start` up to (not including) the next `end`
/// replaced by `with`; the presets' own text holds both markers.
fn replace_block(text: &str, start: &str, end: &str, with: &str) -> String {
    let a = text.find(start).expect("the preset holds the start marker");
    let b = a + text[a..]
        .find(end)
        .expect("the preset holds the end marker");
    format!("{}{with}{}", &text[..a], &text[b..])
}

/// The Brazilian disk loaded as the paper loads it: the rim's surface nodes under each strip
/// (two modules deep) move as one, radially, the bottom ones fixed, instead of the capped
/// strips in contact of `brazilian-disk`.
fn brazilian_disk_nodes() -> String {
    replace_block(
        BRAZILIAN_DISK,
        "# Two rigid bearing strips",
        "# The AE sensor",
        r#"# Prescribed displacements on the rim nodes under the strips (width 0.225 D = 33.75 mm), as
# in the paper: the surface nodes in a box two modules deep move as one, the top ones down at
# 1 mm/s reached from rest over 2 ms, the bottom ones fixed; each free to slide sideways.
[[boundary]]
name = "top"
nodes = { surface = [[0.058125, 0.1425, 0.0], [0.091875, 0.151, 0.01875]] }
uy = { velocity = -1e-3, ramp = 2e-3 }

[[boundary]]
name = "bottom"
nodes = { surface = [[0.058125, -0.001, 0.0], [0.091875, 0.0075, 0.01875]] }
uy = "fixed"

"#,
    )
    .replace(
        "title = \"Brazilian disk, mesh at 0 degrees\"",
        "title = \"Brazilian disk, mesh at 0 degrees, loaded nodes\"",
    )
}

/// The regions that cap the pre-compressed plate's edges: their nodes keep the ideal lattice.
const CAPPED_EDGES: &str = r#"# The edges under the platens are capped, as a laboratory grinds or caps a loaded face: the
# nodes within one module of each edge keep their ideal positions, so that a flat platen bears
# on the whole edge and not on the few nodes the perturbation pushes out of it.
[[material.region]]
box = [[-0.001, -0.001, -0.001], [0.0041, 0.501, 0.041]]
critical_strain_factor = 1.0
unperturbed = true

[[material.region]]
box = [[0.4959, -0.001, -0.001], [0.501, 0.501, 0.041]]
critical_strain_factor = 1.0
unperturbed = true

[[material.region]]
box = [[-0.001, -0.001, -0.001], [0.501, 0.0041, 0.041]]
critical_strain_factor = 1.0
unperturbed = true

[[material.region]]
box = [[-0.001, 0.4959, -0.001], [0.501, 0.501, 0.041]]
critical_strain_factor = 1.0
unperturbed = true

"#;

/// The shear plate with `mpa` MPa of equal biaxial pre-compression, applied as a laboratory
/// applies it: four rigid strips (flat jacks) 480 mm long on the edges under a prescribed total
/// force, the pressure times the strip's area (0.48 m × 0.04 m: 19.2 kN per MPa), ramped over
/// the first 1 ms and then held; failure is looked for once the shear has begun (1 ms).
fn shear_plate(mpa: f64) -> String {
    if mpa == 0.0 {
        return SHEAR_PLATE.to_string();
    }
    // strips 480 mm long, 10 mm short of each corner, where two platens would meet
    let force = 19.2 * mpa;
    let mut platens = format!(
        "# Equal biaxial pre-compression of {mpa} MPa on the four edges (Fig. 8, right), as a \
         laboratory applies it:\n# four rigid platens (flat jacks) under a prescribed total force \
         ({force:.1} kN: {mpa} MPa x 0.48 m x 0.04 m),\n# ramped over the first 1 ms and then held. Each \
         is a strip 480 mm long centred on its edge, 10 mm short of the corners, where two \
         platens would\n# meet and crush the corner between them. A platen follows its edge and \
         leaves a fragment that breaks off.\n"
    );
    for (name, point, normal, along) in [
        ("pre_xm", "[0.0, 0.25, 0.02]", "[1.0, 0.0, 0.0]", "y"),
        ("pre_xp", "[0.5, 0.25, 0.02]", "[-1.0, 0.0, 0.0]", "y"),
        ("pre_ym", "[0.25, 0.0, 0.02]", "[0.0, 1.0, 0.0]", "x"),
        ("pre_yp", "[0.25, 0.5, 0.02]", "[0.0, -1.0, 0.0]", "x"),
    ] {
        platens += &format!(
            "[[platen]]\nname = \"{name}\"\nshape = {{ plane = {{ point = {point}, normal = {normal}, half_width = 0.24, width_axis = \"{along}\" }} }}\n\
             motion = {{ force = [[0.0, 0.0], [1e-3, {force:.1}e3], [1.0, {force:.1}e3]] }}\n\n"
        );
    }
    // The edges under the platens are capped, one module deep (see CAPPED_EDGES).
    let text = SHEAR_PLATE.replacen("[solver]", &format!("{CAPPED_EDGES}[solver]"), 1);
    let sensors = text
        .find("# Virtual AE sensors")
        .expect("the shear plate has sensors");
    // The run ends once the plate has failed (its shear resistance down to 30 % of the peak):
    // past that, a platen still pressing its force drives through the fragments.
    let failure =
        "seed = 1\nfailure_load_fraction = 0.3\nfailure_boundary = \"edges_x\"\nfailure_after = 1e-3";
    format!("{}{platens}{}", &text[..sensors], &text[sensors..])
        .replace(
            "title = \"Shear plate, 0 MPa pre-compression\"",
            &format!("title = \"Shear plate, {mpa} MPa pre-compression\""),
        )
        .replacen("seed = 1", failure, 1)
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
            text: BRAZILIAN_DISK.to_string(),
        },
        Preset {
            name: "brazilian-disk-nodes",
            about: "the Brazilian disk loaded as the paper does, through its rim nodes under the strips",
            text: brazilian_disk_nodes(),
        },
        Preset {
            name: "notched-beam",
            about: "notched concrete beam in three-point bending, 168x20x20 modules",
            text: NOTCHED_BEAM.to_string(),
        },
        Preset {
            name: "notched-beam-cmod",
            about: "the notched beam under crack-mouth-opening (CMOD) control, as the experiment",
            text: notched_beam_cmod(),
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
