//! Integration tests of sim-core through its public API.

mod benchmark_missions;
mod chocolate_unchanged;
mod common;
mod config;
mod contacts;
mod determinism;
mod missions;
mod neural_golden;
mod pseudo_reality;
mod sensors;
mod training;
