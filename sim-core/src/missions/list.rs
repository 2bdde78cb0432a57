//! The registry of built-in missions: name, one-line description and default duration of
//! each, in the order the CLI lists them.

use super::{CHOCOLATE_DURATION_S, DEFAULT_DURATION_S, MissionId, TRAINING_DURATION_S};

/// Registry entry of a mission.
#[derive(Debug, Clone, Copy)]
pub struct MissionInfo {
    /// The mission.
    pub id: MissionId,
    /// Its command-line name.
    pub name: &'static str,
    /// One line on what the robots must do and how it is scored.
    pub description: &'static str,
    /// Default run length, s (what [`MissionSpec::new`] uses).
    pub default_duration_s: u32,
}

/// Every mission, in the order the CLI lists them. (Studies derive seeds from a mission's index
/// here, so new missions go at the end.)
pub const MISSIONS: &[MissionInfo] = &[
    MissionInfo {
        id: MissionId::AggregationXor,
        name: "aggregation-xor",
        description: "aggregate on one of two black disks (r 0.3 m at x = +-0.55 m); score max(N_left, N_right) / N at the end",
        default_duration_s: DEFAULT_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Foraging,
        name: "foraging",
        description: "carry items from two black sources (r 0.15 m at x = +-0.75 m) to the white nest (y < -0.6 m) under the light; score = deliveries",
        default_duration_s: DEFAULT_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Exploration,
        name: "exploration",
        description: "module training, gray floor: score = cells of a 20 x 20 grid over the arena visited by each robot, summed over robots",
        default_duration_s: TRAINING_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Stop,
        name: "stop",
        description: "module training, gray floor: score = -(distance moved, cm, summed over robots and steps)",
        default_duration_s: TRAINING_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Phototaxis,
        name: "phototaxis",
        description: "module training, gray floor, light on at (0, -1.5 m): score = -(distance to the light, m, summed over robots and steps)",
        default_duration_s: TRAINING_DURATION_S,
    },
    MissionInfo {
        id: MissionId::AntiPhototaxis,
        name: "anti-phototaxis",
        description: "module training, gray floor, light on at (0, -1.5 m): score = +(distance to the light, m, summed over robots and steps)",
        default_duration_s: TRAINING_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Attraction,
        name: "attraction",
        description: "module training, gray floor: score = -(distance between robots, m, summed over pairs and steps)",
        default_duration_s: TRAINING_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Repulsion,
        name: "repulsion",
        description: "module training, gray floor: score = +(distance to the nearest robot, m, summed over robots and steps)",
        default_duration_s: TRAINING_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Aac,
        name: "aac",
        description: "aggregate on the black disk (r 0.3 m at (0, 0.6)); white disk at (0, -0.6) and light in the south are cues; score = robots on black summed over steps",
        default_duration_s: CHOCOLATE_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Cfa,
        name: "cfa",
        description: "cover the arena outside three black disks (r 0.3 m), reference score with its quirk: 250 - d/100 for one sampled point, in [249.975, 250]",
        default_duration_s: CHOCOLATE_DURATION_S,
    },
    MissionInfo {
        id: MissionId::CfaFixed,
        name: "cfa-fixed",
        description: "cover the arena outside three black disks (r 0.3 m), the intended objective: 100 (2.5 - E), E the mean distance from 10 000 centre-biased points to the nearest robot off black",
        default_duration_s: CHOCOLATE_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Lcn,
        name: "lcn",
        description: "form the network (links < 0.35 m) whose robots cover the most area (r 0.25 m each, inside r 1.2 m); score = that area, m^2, at the end",
        default_duration_s: CHOCOLATE_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Sca,
        name: "sca",
        description: "aggregate in the white shelter (0.6 x 0.15 m at the centre, open to the north, light north); score = robots in it summed over steps",
        default_duration_s: CHOCOLATE_DURATION_S,
    },
    MissionInfo {
        id: MissionId::Spc,
        name: "spc",
        description: "cover the white square and the black disk's perimeter; score = d_A / 0.08 + d_P / 0.06 (mean distances to the nearest covering robot), lower is better, worst 20.625",
        default_duration_s: CHOCOLATE_DURATION_S,
    },
];
