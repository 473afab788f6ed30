//! Topic names and the JSON schemas stored with each channel. The gelcrawl schemas are written
//! here; the Foxglove ones are the official schemas of `@foxglove/schemas` (vendored under
//! `tests/data/foxglove-schemas/`, where their version and licence are noted).

use serde_json::{Value, json};

/// Kinematic state of the crawler (gelcrawl.State).
pub const TOPIC_STATE: &str = "/crawler/state";
/// Fields along the particle, as arrays over nodes and elements (gelcrawl.Profile).
pub const TOPIC_PROFILE: &str = "/crawler/profile";
/// The 3D scene (foxglove.SceneUpdate).
pub const TOPIC_SCENE: &str = "/crawler/scene";
/// Phase switches and cycle ends (foxglove.Log).
pub const TOPIC_LOG: &str = "/crawler/log";

/// Every topic a gelcrawl recording has, in the order the channels are created.
pub const TOPICS: [&str; 4] = [TOPIC_STATE, TOPIC_PROFILE, TOPIC_SCENE, TOPIC_LOG];

pub const STATE_SCHEMA_NAME: &str = "gelcrawl.State";
pub const PROFILE_SCHEMA_NAME: &str = "gelcrawl.Profile";
pub const SCENE_SCHEMA_NAME: &str = "foxglove.SceneUpdate";
pub const LOG_SCHEMA_NAME: &str = "foxglove.Log";

/// Name of the metadata record holding the scenario, version and command line.
pub const METADATA_NAME: &str = "gelcrawl";

/// Official Foxglove schema of foxglove.SceneUpdate.
pub const FOXGLOVE_SCENE_UPDATE: &str =
    include_str!("../../tests/data/foxglove-schemas/foxglove.SceneUpdate.json");
/// Official Foxglove schema of foxglove.Log.
pub const FOXGLOVE_LOG: &str = include_str!("../../tests/data/foxglove-schemas/foxglove.Log.json");

fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

fn numbers(description: &str) -> Value {
    json!({ "type": "array", "items": { "type": "number" }, "description": description })
}

/// JSON schema of gelcrawl.State.
pub fn state_schema() -> Value {
    json!({
        "title": STATE_SCHEMA_NAME,
        "description": "State of the hydrogel crawler at one instant (SI units unless named otherwise)",
        "type": "object",
        "properties": {
            "t_s": number("Simulated time [s] (the log time is this divided by the time scale)"),
            "t_min": number("Simulated time [min]"),
            "record": {
                "type": "string",
                "enum": ["sample", "cycle_end"],
                "description": "sample: fixed-interval sample; cycle_end: the exact state at the end of a cycle"
            },
            "bath_temperature_k": number("Bath temperature [K]"),
            "gel_temperature_k": number("Gel temperature [K]"),
            "bath_temperature_c": number("Bath temperature [degC]"),
            "gel_temperature_c": number("Gel temperature [degC]"),
            "chi": number("Flory-Huggins chi at the gel temperature and the mean polymer fraction"),
            "mean_phi": number("Mean polymer fraction over the elements"),
            "phase": { "type": "string", "enum": ["swell", "deswell"], "description": "Temperature phase" },
            "cycle": { "type": "integer", "minimum": 1, "description": "Cycle (1-based) this instant belongs to" },
            "cycles_finished": { "type": "integer", "minimum": 0, "description": "Cycles finished so far" },
            "centre_m": number("Geometric centre (x_0 + x_N)/2 [m]"),
            "back_m": number("Back end x_0 [m]"),
            "front_m": number("Front end x_N [m]"),
            "length_m": number("Current length [m]"),
            "anchor_points": {
                "type": "array",
                "description": "Anchor points: zero crossings of the sliding velocity",
                "items": {
                    "type": "object",
                    "properties": {
                        "reference_m": number("Reference position X_AP [m]"),
                        "position_m": number("Current position x_AP [m]"),
                        "alpha": number("alpha = 1 - 2 X_AP / L0: +1 at the back, -1 at the front"),
                        "extending": { "type": "boolean", "description": "true for the anchor point of an extension" }
                    },
                    "required": ["reference_m", "position_m", "alpha", "extending"],
                    "additionalProperties": false
                }
            },
            "last_step_m": {
                "type": ["number", "null"],
                "description": "Step (centre displacement) of the last finished cycle [m]; null before the first cycle ends"
            },
            "finished_cycle": {
                "type": ["integer", "null"],
                "minimum": 1,
                "description": "On cycle_end records: the cycle (1-based) that ends here"
            }
        },
        "required": [
            "t_s", "t_min", "record", "bath_temperature_k", "gel_temperature_k",
            "bath_temperature_c", "gel_temperature_c", "chi", "mean_phi", "phase", "cycle",
            "cycles_finished", "centre_m", "back_m", "front_m", "length_m", "anchor_points",
            "last_step_m", "finished_cycle"
        ],
        "additionalProperties": false
    })
}

/// JSON schema of gelcrawl.Profile.
pub fn profile_schema() -> Value {
    json!({
        "title": PROFILE_SCHEMA_NAME,
        "description": "Fields along the particle: node arrays have N + 1 entries (back to front), element arrays N",
        "type": "object",
        "properties": {
            "t_s": number("Simulated time [s]"),
            "nodes": { "type": "integer", "minimum": 2, "description": "Number of nodes N + 1" },
            "elements": { "type": "integer", "minimum": 1, "description": "Number of elements N" },
            "X_m": numbers("Node reference positions X [m]"),
            "x_m": numbers("Node current positions x [m]"),
            "velocity_m_s": numbers("Node sliding velocities v [m/s]"),
            "wall_shear_pa": numbers("Wall shear stress on the gel at each node, along +x [Pa]"),
            "stuck": {
                "type": "array",
                "items": { "type": "integer", "enum": [0, 1] },
                "description": "1 where the node sticks (|v| < STICK_FACTOR v_eps), 0 where it slides"
            },
            "element_X_m": numbers("Element centre reference positions [m]"),
            "phi": numbers("Polymer fraction per element"),
            "strain": numbers("Axial strain lambda - 1 per element"),
            "axial_stress_pa": numbers("Axial stress F / A per element [Pa] (tension positive)"),
            "normal_pressure_pa": numbers("Normal pressure on the wall per element [Pa]")
        },
        "required": [
            "t_s", "nodes", "elements", "X_m", "x_m", "velocity_m_s", "wall_shear_pa", "stuck",
            "element_X_m", "phi", "strain", "axial_stress_pa", "normal_pressure_pa"
        ],
        "additionalProperties": false
    })
}
