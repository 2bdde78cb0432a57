//! Missions: the `Mission` trait (arena set-up, per-step hooks, final score, as ARGoS loop
//! functions), the mission options, and the registry.
//!
//! Three kinds: the benchmark missions AGGREGATION-XOR and FORAGING (180 s by default), the five
//! AutoMoDe-Chocolate missions AAC, CFA, LCN, SCA, SPC (120 s; plus `cfa-fixed`, CFA's intended
//! objective), all of them mission files ([`data`], `sim-core/missions/`, embedded); and the six
//! module-training missions of AutoMoDe-Arlequin (EXPLORATION, STOP, PHOTOTAXIS,
//! ANTI-PHOTOTAXIS, ATTRACTION, REPULSION; 120 s), written in Rust because their objectives are
//! sums over robot pairs and visited cells that the file format's primitives do not cover, all
//! in [`training_arena`].

mod anti_phototaxis;
mod attraction;
pub mod data;
mod exploration;
mod list;
mod phototaxis;
mod repulsion;
pub mod score_rule;
mod stop;

pub use anti_phototaxis::AntiPhototaxis;
pub use attraction::{Attraction, summed_pair_distances};
pub use data::DataMission;
pub use exploration::{Exploration, GRID_CELLS};
pub use list::{MISSIONS, MissionInfo};
pub use phototaxis::Phototaxis;
pub use repulsion::{Repulsion, summed_nearest_distances};
pub use score_rule::{Direction, Granularity, ScoreRule};
pub use stop::Stop;

use crate::arena::{Arena, Light};
use crate::params::TICKS_PER_SECOND;
use crate::world::World;
use glam::{DVec2, DVec3};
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
    /// The score once the run is over (better in the mission's [`Direction`]).
    fn score(&self, world: &World) -> f64;
}

/// Identifies a mission: a built-in one, or a mission file this process was given. Serialised
/// as the built-in mission's name, or as `{"file": <canonical text>}` (reading one registers
/// the file).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MissionId {
    /// Aggregate on either of two black spots.
    AggregationXor,
    /// Carry items from two sources to a nest.
    Foraging,
    /// Module training: visit many cells of a grid.
    Exploration,
    /// Module training: stand still.
    Stop,
    /// Module training: stay close to the light.
    Phototaxis,
    /// Module training: stay far from the light.
    AntiPhototaxis,
    /// Module training: stay close to each other.
    Attraction,
    /// Module training: keep away from the nearest neighbour.
    Repulsion,
    /// AutoMoDe-Chocolate: aggregation with ambient cues.
    Aac,
    /// AutoMoDe-Chocolate: coverage with forbidden areas, scored as the reference computes it.
    Cfa,
    /// CFA's intended objective (not a reference mission).
    CfaFixed,
    /// AutoMoDe-Chocolate: largest covering network.
    Lcn,
    /// AutoMoDe-Chocolate: shelter with constrained access.
    Sca,
    /// AutoMoDe-Chocolate: surface and perimeter coverage (minimised).
    Spc,
    /// A user's mission file (see [`data::registry`]).
    File(data::FileMission),
}

/// How [`MissionId`] reads and writes itself.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum MissionRepr<'a> {
    Name(std::borrow::Cow<'a, str>),
    File { file: std::borrow::Cow<'a, str> },
}

impl Serialize for MissionId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            MissionId::File(f) => MissionRepr::File {
                file: f.entry().text.as_str().into(),
            },
            other => MissionRepr::Name(other.name().into()),
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for MissionId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match MissionRepr::deserialize(d)? {
            MissionRepr::Name(n) => MissionId::from_name(&n).map_err(serde::de::Error::custom),
            MissionRepr::File { file } => data::register(&file)
                .map(MissionId::File)
                .map_err(serde::de::Error::custom),
        }
    }
}

impl MissionId {
    /// The registry entry (every mission has one).
    fn info(self) -> Option<&'static MissionInfo> {
        MISSIONS.iter().find(|m| m.id == self)
    }

    /// The command-line name (a mission file's own `name`).
    pub fn name(self) -> &'static str {
        match self {
            MissionId::File(f) => f.entry().def.name.as_str(),
            _ => self.info().map_or("?", |m| m.name),
        }
    }

    /// The default run length, s: 180 for AGGREGATION-XOR and FORAGING, 120 for the Chocolate
    /// and module-training missions, a file's `duration_s`.
    pub fn default_duration_s(self) -> u32 {
        match self {
            MissionId::File(f) => f.entry().def.duration_s,
            _ => self
                .info()
                .map_or(DEFAULT_DURATION_S, |m| m.default_duration_s),
        }
    }

    /// The default number of robots: 20, or a file's `robots`.
    pub fn default_robots(self) -> u32 {
        match self {
            MissionId::File(f) => f.entry().def.robots,
            _ => DEFAULT_ROBOTS,
        }
    }

    /// The mission's definition when it is a mission file (built in or given), `Ok(None)` for
    /// the missions written in Rust; the error names a built-in file that does not parse.
    pub fn def(self) -> Result<Option<&'static data::MissionDef>, String> {
        match self {
            MissionId::File(f) => Ok(Some(&f.entry().def)),
            _ => data::builtin_def(self),
        }
    }

    /// The mission's file as text: a built-in file as shipped (with its comments), a given
    /// file's canonical text; `None` for the missions written in Rust.
    pub fn file_text(self) -> Option<&'static str> {
        match self {
            MissionId::File(f) => Some(f.entry().text.as_str()),
            _ => data::builtin_text(self),
        }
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
/// Default run length of the benchmark missions (AGGREGATION-XOR, FORAGING), s.
pub const DEFAULT_DURATION_S: u32 = 180;
/// Default run length of the six module-training missions, s. (The reference's module test
/// scenarios run 60 s; the training scenarios were not found.)
pub const TRAINING_DURATION_S: u32 = 120;
/// Run length of the five AutoMoDe-Chocolate missions, s.
pub const CHOCOLATE_DURATION_S: u32 = 120;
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
    /// The reference set-up: the mission's robots ([`MissionId::default_robots`]) and duration
    /// ([`MissionId::default_duration_s`]), reference arena.
    pub fn new(id: MissionId) -> MissionSpec {
        MissionSpec {
            id,
            robots: id.default_robots(),
            ticks: id.default_duration_s() * TICKS_PER_SECOND,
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

    /// For a mission file, whether its geometry works with these options (room to place the
    /// robots; checked at registration for the file's own robots and scale, so only other
    /// options cost the check, a few milliseconds). Missions written in Rust always pass.
    pub fn check_geometry(&self) -> Result<(), String> {
        match self.id.def()? {
            Some(def) if self.robots != def.robots || self.arena_scale != 1.0 => {
                data::check_geometry(def, self.robots, self.arena_scale)
                    .map_err(|e| format!("mission `{}`: {e}", self.id.name()))
            }
            _ => Ok(()),
        }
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
    /// A mission file (AGGREGATION-XOR, FORAGING, the Chocolate missions).
    Data(DataMission),
    /// EXPLORATION (module training).
    Exploration(Exploration),
    /// STOP (module training).
    Stop(Stop),
    /// PHOTOTAXIS (module training).
    Phototaxis(Phototaxis),
    /// ANTI-PHOTOTAXIS (module training).
    AntiPhototaxis(AntiPhototaxis),
    /// ATTRACTION (module training).
    Attraction(Attraction),
    /// REPULSION (module training).
    Repulsion(Repulsion),
}

impl MissionKind {
    /// Builds the loop functions of `spec` for the run of seed `seed` (the seed gives the
    /// stream of scores that sample points; the other missions ignore it). The error names a
    /// built-in mission file that does not parse (a defect the tests rule out).
    pub fn new(spec: &MissionSpec, seed: u64) -> Result<MissionKind, String> {
        if let Some(def) = spec.id.def()? {
            return Ok(MissionKind::Data(DataMission::shared(def, spec, seed)));
        }
        Ok(match spec.id {
            MissionId::Exploration => MissionKind::Exploration(Exploration::new(spec)),
            MissionId::Stop => MissionKind::Stop(Stop::new(spec)),
            MissionId::Phototaxis => MissionKind::Phototaxis(Phototaxis::new(spec)),
            MissionId::AntiPhototaxis => MissionKind::AntiPhototaxis(AntiPhototaxis::new(spec)),
            MissionId::Attraction => MissionKind::Attraction(Attraction::new(spec)),
            MissionId::Repulsion => MissionKind::Repulsion(Repulsion::new(spec)),
            other => {
                return Err(format!(
                    "mission `{}` has neither a file nor loop functions",
                    other.name()
                ));
            }
        })
    }
}

macro_rules! dispatch {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            MissionKind::Data($m) => $e,
            MissionKind::Exploration($m) => $e,
            MissionKind::Stop($m) => $e,
            MissionKind::Phototaxis($m) => $e,
            MissionKind::AntiPhototaxis($m) => $e,
            MissionKind::Attraction($m) => $e,
            MissionKind::Repulsion($m) => $e,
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

/// Position of the light of the module-training arena, m (x, y scale with the arena, z does not).
pub const TRAINING_LIGHT_POSITION_M: DVec3 = DVec3::new(0.0, -1.5, 0.4);
/// Intensity of that light when it is on (PHOTOTAXIS and ANTI-PHOTOTAXIS).
pub const TRAINING_LIGHT_INTENSITY: f64 = 5.0;

/// The arena of the six module-training missions (the reference's module test scenarios): the
/// dodecagon scaled by `scale`, and the light at (0, -1.5, 0.4) with intensity 5 if `light_on`,
/// else 0 (present but off). The floor is all gray (GRAY50) in every training mission: the
/// reference's loop functions returned white until 2020-10, then gray; the project uses gray.
pub fn training_arena(scale: f64, light_on: bool) -> Arena {
    let mut a = Arena::dodecagon(scale);
    let p = TRAINING_LIGHT_POSITION_M;
    a.light = Light {
        position: DVec3::new(p.x * scale, p.y * scale, p.z),
        intensity: if light_on {
            TRAINING_LIGHT_INTENSITY
        } else {
            0.0
        },
    };
    a
}
