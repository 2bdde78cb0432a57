//! End-to-end tests: repository checks and the real binaries.

mod bench;
mod cluster;
mod experiment_remote;
mod file_missions;
mod liar_worker;
mod liars;
mod malformed;
mod provenance;
mod resume;
mod service;
mod service_guard;
mod tidy;
