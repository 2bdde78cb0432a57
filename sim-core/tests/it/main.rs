//! Integration tests of sim-core through its public API.

mod common;
mod config;
mod contacts;
mod determinism;
mod missions;
mod pseudo_reality;
mod sensors;
mod training;
