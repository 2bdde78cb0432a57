//! Integration tests of sim-core through its public API.

mod config;
