//! The description of a Chocolate PFSM: states, behaviours, transitions and conditions, with the
//! parameter ranges of the AutoMoDe grammar. Pure data; `config` reads and writes it as an AutoMoDe
//! configuration string and `fsm` runs it.

use serde::{Deserialize, Serialize};

/// Most states a PFSM may have.
pub const MAX_STATES: usize = 4;
/// Most outgoing transitions a state may have.
pub const MAX_TRANSITIONS: usize = 4;

/// Allowed range of exploration's `rwm` (tau), inclusive.
pub const RWM_RANGE: (u32, u32) = (1, 100);
/// Allowed range of attraction's `att` and repulsion's `rep` (alpha), inclusive.
pub const ALPHA_RANGE: (f64, f64) = (1.0, 5.0);
/// Allowed range of a probability `p` (beta), inclusive.
pub const PROBABILITY_RANGE: (f64, f64) = (0.0, 1.0);
/// Allowed range of the neighbour-count threshold `p` (xi), inclusive.
pub const XI_RANGE: (u32, u32) = (1, 10);
/// Allowed range of the neighbour-count steepness `w` (eta), inclusive.
pub const ETA_RANGE: (f64, f64) = (0.0, 20.0);

/// A whole PFSM: state 0 is the initial state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FsmSpec {
    /// One to [`MAX_STATES`] states.
    pub states: Vec<StateSpec>,
}

/// One state: its behaviour and its outgoing transitions (checked in a random order).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpec {
    /// What the robot does while in this state.
    pub behaviour: BehaviourSpec,
    /// Zero to [`MAX_TRANSITIONS`] transitions, in the order of the configuration string.
    pub transitions: Vec<TransitionSpec>,
}

/// One outgoing transition.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransitionSpec {
    /// The state this transition leads to, as a state index (never the origin state). The
    /// configuration string encodes it as an index into the *other* states (see `config`).
    pub target: usize,
    /// When it fires.
    pub condition: ConditionSpec,
}

/// The six Chocolate behaviours, with their AutoMoDe ids 0..5 and parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum BehaviourSpec {
    /// Id 0: random walk with turn-in-place obstacle avoidance; `rwm` = tau in [`RWM_RANGE`].
    Exploration {
        /// tau, the maximum number of turn steps.
        rwm: u32,
    },
    /// Id 1: both wheels stopped.
    Stop,
    /// Id 2: towards the light, avoiding obstacles.
    Phototaxis,
    /// Id 3: away from the light, avoiding obstacles.
    AntiPhototaxis,
    /// Id 4: towards neighbours; `att` = alpha in [`ALPHA_RANGE`] (truncated to an integer when run).
    Attraction {
        /// alpha, the attraction strength.
        att: f64,
    },
    /// Id 5: away from neighbours; `rep` = alpha in [`ALPHA_RANGE`] (truncated when run).
    Repulsion {
        /// alpha, the repulsion strength.
        rep: f64,
    },
}

impl BehaviourSpec {
    /// The AutoMoDe id (`--s{i}` value).
    pub fn id(&self) -> u8 {
        match self {
            BehaviourSpec::Exploration { .. } => 0,
            BehaviourSpec::Stop => 1,
            BehaviourSpec::Phototaxis => 2,
            BehaviourSpec::AntiPhototaxis => 3,
            BehaviourSpec::Attraction { .. } => 4,
            BehaviourSpec::Repulsion { .. } => 5,
        }
    }

    /// Human-readable name.
    pub fn name(&self) -> &'static str {
        BEHAVIOUR_NAMES[self.id() as usize]
    }
}

/// Behaviour names indexed by AutoMoDe id.
pub const BEHAVIOUR_NAMES: [&str; 6] = [
    "exploration",
    "stop",
    "phototaxis",
    "anti-phototaxis",
    "attraction",
    "repulsion",
];

/// The six Chocolate conditions, with their AutoMoDe ids 0..5 and parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ConditionSpec {
    /// Id 0: on black floor, with probability `p` per step.
    BlackFloor {
        /// beta, the probability per step.
        p: f64,
    },
    /// Id 1: on gray floor, with probability `p` per step.
    GrayFloor {
        /// beta, the probability per step.
        p: f64,
    },
    /// Id 2: on white floor, with probability `p` per step.
    WhiteFloor {
        /// beta, the probability per step.
        p: f64,
    },
    /// Id 3: probability 1/(1 + exp(eta (xi - n))) with n the neighbour count.
    NeighbourCount {
        /// xi, the neighbour threshold.
        xi: u32,
        /// eta, the steepness.
        eta: f64,
    },
    /// Id 4: probability 1 - 1/(1 + exp(eta (xi - n))).
    InvertedNeighbourCount {
        /// xi, the neighbour threshold.
        xi: u32,
        /// eta, the steepness.
        eta: f64,
    },
    /// Id 5: with probability `p` per step.
    FixedProbability {
        /// beta, the probability per step.
        p: f64,
    },
}

impl ConditionSpec {
    /// The AutoMoDe id (`--c{i}x{j}` value).
    pub fn id(&self) -> u8 {
        match self {
            ConditionSpec::BlackFloor { .. } => 0,
            ConditionSpec::GrayFloor { .. } => 1,
            ConditionSpec::WhiteFloor { .. } => 2,
            ConditionSpec::NeighbourCount { .. } => 3,
            ConditionSpec::InvertedNeighbourCount { .. } => 4,
            ConditionSpec::FixedProbability { .. } => 5,
        }
    }

    /// Human-readable name.
    pub fn name(&self) -> &'static str {
        CONDITION_NAMES[self.id() as usize]
    }
}

/// Condition names indexed by AutoMoDe id.
pub const CONDITION_NAMES: [&str; 6] = [
    "black-floor",
    "gray-floor",
    "white-floor",
    "neighbour-count",
    "inverted-neighbour-count",
    "fixed-probability",
];
