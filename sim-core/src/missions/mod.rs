//! Missions: the `Mission` trait (arena set-up, per-step hooks, final score, as ARGoS loop
//! functions), the mission options, and the registry. A new mission is one new file plus one line
//! in [`MISSIONS`] and one arm in [`MissionKind`].

mod aggregation_xor;
mod foraging;

pub use aggregation_xor::AggregationXor;
pub use foraging::Foraging;

use crate::arena::Arena;
use crate::params::TICKS_PER_SECOND;
use crate::world::World;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// A mission's loop functions.
pub trait Mission {
    /// The walls and the light of this mission.
    fn arena(&self) -> Arena;
    /// Grey level of the floor at `p`, in [0, 1].
    fn floor(&self, p: DVec2) -> f64;
    /// Called after physics and before sensing, every step.
    fn pre_step(&mut self, _world: &World) {}
    /// Called after every robot's control step, every step.
    fn post_step(&mut self, _world: &World) {}
    /// The objective (to maximise) once the run is over.
    fn score(&self, world: &World) -> f64;
}

/// Identifies a mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MissionId {
    /// Aggregate on either of two black spots.
    AggregationXor,
    /// Carry items from two sources to a nest.
    Foraging,
}

/// Registry entry of a mission.
#[derive(Debug, Clone, Copy)]
pub struct MissionInfo {
    /// The mission.
    pub id: MissionId,
    /// Its command-line name.
    pub name: &'static str,
    /// One line on what the robots must do and how it is scored.
    pub description: &'static str,
}

/// Every mission, in the order the CLI lists them.
pub const MISSIONS: &[MissionInfo] = &[
    MissionInfo {
        id: MissionId::AggregationXor,
        name: "aggregation-xor",
        description: "aggregate on one of two black disks (r 0.3 m at x = +-0.55 m); score max(N_left, N_right) / N at the end",
    },
    MissionInfo {
        id: MissionId::Foraging,
        name: "foraging",
        description: "carry items from two black sources (r 0.15 m at x = +-0.75 m) to the white nest (y < -0.6 m) under the light; score = deliveries",
    },
];

impl MissionId {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        MISSIONS
            .iter()
            .find(|m| m.id == self)
            .map_or("?", |m| m.name)
    }

    /// Looks a mission up by name; the error lists the valid names.
    pub fn from_name(name: &str) -> Result<MissionId, String> {
        MISSIONS
            .iter()
            .find(|m| m.name == name)
            .map(|m| m.id)
            .ok_or_else(|| {
                let names: Vec<&str> = MISSIONS.iter().map(|m| m.name).collect();
                format!("unknown mission `{name}`; allowed: {}", names.join(", "))
            })
    }
}

/// Default number of robots.
pub const DEFAULT_ROBOTS: u32 = 20;
/// Default run length, s.
pub const DEFAULT_DURATION_S: u32 = 180;
/// Most robots a run may have.
pub const MAX_ROBOTS: u32 = 10_000;
/// Longest run, s.
pub const MAX_DURATION_S: u32 = 100_000;

/// A mission with its options: everything about a run except the control software, the model
/// and the seed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MissionSpec {
    /// Which mission.
    pub id: MissionId,
    /// Number of robots.
    pub robots: u32,
    /// Run length in control steps (10 per second).
    pub ticks: u32,
    /// Scale of the arena and of the mission's floor patches and light position (1 = reference).
    pub arena_scale: f64,
}

impl MissionSpec {
    /// The reference set-up: 20 robots, 180 s, reference arena.
    pub fn new(id: MissionId) -> MissionSpec {
        MissionSpec {
            id,
            robots: DEFAULT_ROBOTS,
            ticks: DEFAULT_DURATION_S * TICKS_PER_SECOND,
            arena_scale: 1.0,
        }
    }

    /// The same mission with the arena scaled so that `robots` robots have the reference density.
    pub fn with_density_of_reference(mut self, robots: u32) -> MissionSpec {
        self.robots = robots;
        self.arena_scale = (f64::from(robots) / f64::from(DEFAULT_ROBOTS))
            .sqrt()
            .max(1.0);
        self
    }

    /// Checks the options; the error names the field and the allowed values.
    pub fn validate(&self) -> Result<(), String> {
        if self.robots == 0 || self.robots > MAX_ROBOTS {
            return Err(format!(
                "robots = {} is outside 1..={MAX_ROBOTS}",
                self.robots
            ));
        }
        if self.ticks == 0 || self.ticks > MAX_DURATION_S * TICKS_PER_SECOND {
            return Err(format!(
                "duration = {} s is outside 0.1..={MAX_DURATION_S} s",
                f64::from(self.ticks) / f64::from(TICKS_PER_SECOND)
            ));
        }
        if !(self.arena_scale.is_finite() && (0.5..=100.0).contains(&self.arena_scale)) {
            return Err(format!(
                "arena_scale = {} is outside [0.5, 100]",
                self.arena_scale
            ));
        }
        Ok(())
    }
}

/// A running mission of any kind (closed set, dispatched by `match`).
#[derive(Debug, Clone)]
pub enum MissionKind {
    /// AGGREGATION-XOR.
    AggregationXor(AggregationXor),
    /// FORAGING.
    Foraging(Foraging),
}

impl MissionKind {
    /// Builds the loop functions of `spec`.
    pub fn new(spec: &MissionSpec) -> MissionKind {
        match spec.id {
            MissionId::AggregationXor => MissionKind::AggregationXor(AggregationXor::new(spec)),
            MissionId::Foraging => MissionKind::Foraging(Foraging::new(spec)),
        }
    }
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            MissionKind::AggregationXor($m) => $e,
            MissionKind::Foraging($m) => $e,
        }
    };
}

impl Mission for MissionKind {
    fn arena(&self) -> Arena {
        dispatch!(self, m => m.arena())
    }
    #[inline]
    fn floor(&self, p: DVec2) -> f64 {
        dispatch!(self, m => m.floor(p))
    }
    fn pre_step(&mut self, world: &World) {
        dispatch!(self, m => m.pre_step(world))
    }
    fn post_step(&mut self, world: &World) {
        dispatch!(self, m => m.post_step(world))
    }
    fn score(&self, world: &World) -> f64 {
        dispatch!(self, m => m.score(world))
    }
}
