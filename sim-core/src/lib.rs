//! sim-core: a deterministic 2D simulator of e-puck swarms running AutoMoDe control software.
//!
//! It reproduces the robot model that AutoMoDe uses in ARGoS3 (argos3-epuck with the RM1.2
//! reference model): differential drive with Chipmunk-like contacts, proximity, light, ground and
//! range-and-bearing sensors with their noise, the dodecagonal arena and the missions. It has no
//! I/O, no clock, no async and no global state: a run is a pure function of its [`EvalKey`].
//!
//! # Layout
//! - [`rng`]: named portable random streams derived from the run seed.
//! - [`robot_api`]: `Percept` and `Actuation`, all a controller sees and writes.
//! - [`controllers`]: the `Controller` trait; Chocolate's PFSM in `controllers::pfsm`, EvoStick's
//!   perceptron in `controllers::neural`.
//! - [`missions`]: the `Mission` trait and registry: AGGREGATION-XOR, FORAGING and the six
//!   module-training missions.
//! - [`simulation`], [`physics`], [`sensors`], [`spatial`], [`arena`], [`world`]: one run.
//! - [`evaluate`]: the pure entry point `evaluate(key)`.
//! - [`pseudo_reality`]: the assessment model's per-robot distortions.
#![warn(missing_docs)]

pub mod arena;
pub mod controllers;
pub mod evaluate;
pub mod geometry;
pub mod missions;
pub mod observe;
pub mod params;
pub mod physics;
pub mod pseudo_reality;
pub mod rng;
pub mod robot_api;
pub mod sensors;
pub mod simulation;
pub mod spatial;
pub mod world;

pub use evaluate::{ControlSoftware, EvalError, EvalKey, Evaluation, evaluate};
pub use missions::{MISSIONS, Mission, MissionId, MissionKind, MissionSpec};
pub use observe::{Observer, RunView, evaluate_observed};
pub use params::{MODEL_VERSION, ModelParams};
pub use simulation::Simulation;
