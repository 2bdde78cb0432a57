//! The integration tests of the coordinator, in one test binary: the library through its public
//! API, and the `arlequin` binary as a person runs it.

mod bench_floor;
mod cli;
mod client;
mod common;
mod default_modules;
mod design;
mod dispatch;
mod engine;
mod evo;
mod experiment;
mod experiment_compare;
mod experiment_ensemble;
mod experiment_parts;
mod experiment_parts_modules;
mod irace;
mod model_check;
mod module_parts;
mod modules;
mod modules_cli;
mod racing;
mod render;
mod shipped_parts;
mod space;
mod space_expr;
mod verify;
