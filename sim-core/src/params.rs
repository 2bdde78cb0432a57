//! Physical constants of the simulated e-puck and the noise parameters of a simulation model.

use serde::{Deserialize, Serialize};

/// Version of the simulation model. Bump it whenever a change to sim-core can change any score,
/// so that stored evaluations made by an older model are never reused.
///
/// History: 1, the first release; 2, the neural controllers' gray ground inputs are real e-puck
/// readings drawn from the reference's tables (`controllers::neural::gray`) instead of a uniform
/// band around GRAY50 (neural scores change; Chocolate's do not).
pub const MODEL_VERSION: u32 = 2;

/// Control steps per simulated second (every AutoMoDe scenario uses 10).
pub const TICKS_PER_SECOND: u32 = 10;
/// Length of one control step, seconds.
pub const TICK_S: f64 = 0.1;
/// Physics sub-steps per control step (ARGoS `CPhysicsEngine` default).
pub const SUBSTEPS: usize = 10;
/// Length of one physics sub-step, seconds.
pub const SUBSTEP_S: f64 = TICK_S / SUBSTEPS as f64;
/// Velocity iterations of the contact solver per sub-step (dynamics2d sets Chipmunk's to 10).
pub const SOLVER_ITERATIONS: usize = 10;

/// Body radius (collision circle and ray target), m.
pub const BODY_RADIUS_M: f64 = 0.035;
/// Body height used by 3-D ray queries (argos3-epuck), m.
pub const BODY_HEIGHT_M: f64 = 0.076;
/// Distance between the wheels, m.
pub const WHEEL_DISTANCE_M: f64 = 0.053;
/// Mass, kg.
pub const MASS_KG: f64 = 0.4;
/// Moment of inertia, kg m^2: Chipmunk's disc formula `m (r1^2 + r2^2) / 2` called by the e-puck
/// model with r1 = 0 and r2 = 2 * 0.035 (four times a solid disc; a quirk of the reference).
pub const INERTIA_KG_M2: f64 = MASS_KG * (2.0 * BODY_RADIUS_M) * (2.0 * BODY_RADIUS_M) / 2.0;
/// Maximum force of the linear drive motor (pivot joint), N.
pub const MAX_DRIVE_FORCE_N: f64 = 1.5;
/// Maximum torque of the angular drive motor (gear joint), N m.
pub const MAX_DRIVE_TORQUE_N_M: f64 = 1.5;
/// Contact friction between two robots (0.7 x 0.7).
pub const FRICTION_ROBOT_ROBOT: f64 = 0.49;
/// Contact friction between a robot and a wall (0.7 x 0.1: walls are slippery on purpose).
pub const FRICTION_ROBOT_WALL: f64 = 0.07;

/// Radius of the proximity ring where the rays start (1 mm outside the body), m.
pub const PROXIMITY_RING_RADIUS_M: f64 = 0.036;
/// Proximity ray length, m.
pub const PROXIMITY_RANGE_M: f64 = 0.05;
/// Height of the proximity rays, m.
pub const PROXIMITY_HEIGHT_M: f64 = 0.032;
/// Ground sensor positions in the robot frame (x forward, y left), m, in reading order
/// (left, centre, right).
pub const GROUND_SENSOR_OFFSETS_M: [(f64, f64); 3] = [(0.03, 0.009), (0.03, 0.0), (0.03, -0.009)];
/// Height of the range-and-bearing emitter/receiver, m.
pub const RAB_HEIGHT_M: f64 = 0.052;

/// Noise and communication parameters of one simulation model (the design model by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelParams {
    /// Standard deviation of the multiplicative wheel noise: v <- v (1 + N(0, sd^2)).
    pub wheel_noise_sd: f64,
    /// Half-width of the uniform noise added to each proximity reading.
    pub proximity_noise: f64,
    /// Half-width of the uniform noise added to each light reading.
    pub light_noise: f64,
    /// Half-width of the uniform noise added to each ground reading.
    pub ground_noise: f64,
    /// Probability that a range-and-bearing packet is lost.
    pub rab_loss_probability: f64,
    /// Range-and-bearing range, centre to centre, m.
    pub rab_range_m: f64,
    /// Per-robot distortions of pseudo-reality (none in the design model).
    #[serde(default)]
    pub distortion: crate::pseudo_reality::Distortion,
}

impl ModelParams {
    /// The model of every AutoMoDe scenario file (the design model).
    pub const DESIGN: ModelParams = ModelParams {
        wheel_noise_sd: 0.05,
        proximity_noise: 0.05,
        light_noise: 0.05,
        ground_noise: 0.05,
        rab_loss_probability: 0.85,
        rab_range_m: 0.7,
        distortion: crate::pseudo_reality::Distortion::NONE,
    };

    /// Pseudo-reality: the noise the IRIDIA code uses for it (wheels 0.15, message loss 0.90,
    /// light 0.9) and the project's per-robot distortions ([`crate::pseudo_reality`]).
    pub const PSEUDO_REALITY: ModelParams = ModelParams {
        wheel_noise_sd: 0.15,
        light_noise: 0.9,
        rab_loss_probability: 0.90,
        distortion: crate::pseudo_reality::Distortion::PSEUDO_REALITY,
        ..ModelParams::DESIGN
    };

    /// Checks that every parameter is finite and in its meaningful range.
    pub fn validate(&self) -> Result<(), String> {
        let checks = [
            ("wheel_noise_sd", self.wheel_noise_sd, 0.0, 10.0),
            ("proximity_noise", self.proximity_noise, 0.0, 1.0),
            ("light_noise", self.light_noise, 0.0, 1.0),
            ("ground_noise", self.ground_noise, 0.0, 1.0),
            ("rab_loss_probability", self.rab_loss_probability, 0.0, 1.0),
            ("rab_range_m", self.rab_range_m, 0.0, 10.0),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(format!("{name} = {v} is outside [{lo}, {hi}]"));
            }
        }
        self.distortion.validate()
    }
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams::DESIGN
    }
}
