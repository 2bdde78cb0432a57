//! coordinator: design loops, store, service, studies and module sets; the `arlequin` command
//! line (`src/main.rs` and `src/cli/`, not part of the library) is a thin layer over this API.
//!
//! # Layout
//! - [`irace`]: the numerical core of iterated racing (budget formulas, statistical tests,
//!   truncated normal sampling).
//! - [`optimizer`]: the ask/tell interface of every design method.
//! - [`space`]: irace parameter spaces (the Chocolate and Arlequin grammars).
//! - [`store`]: the sled store of jobs, candidates and evaluations.
//! - [`evaluator`]: running batches of evaluations (in process).
//! - [`evo`]: EvoStick's evolutionary algorithm (ask/tell).
//! - [`engine`]: the job engine: optimizer + store + evaluator, with resumption by replay.
//! - [`equivalence`]: the model-equivalence check (samples of random control software made by
//!   two builds, and the statistical test that they are the same model).
//! - [`design_report`]: what a finished design reports (embedded or as a job).
//! - [`methods`]: method names to optimizers (Chocolate = iterated racing over its grammar).
//! - [`modules`]: Arlequin's module sets: the set file, parts, the generation pipeline, the
//!   shipped set and the evidence.
//! - [`failure`]: a failure as a command reports it (message and exit code).
//! - [`local`]: running in this process: checked mission options, thread pools, the embedded
//!   engine's parts.
//! - [`seeds`]: every seed and stream the coordinator derives, by purpose.
//! - [`stats`]: means, medians, quantiles, summaries and boxplot statistics of score samples.
//! - [`study`]: a study of every method on every mission (configuration, runner, results).
//! - [`service`]: the gRPC design service (`arlequin serve`): jobs, workers, dispatch.

pub mod design_range;
pub mod design_report;
pub mod engine;
pub mod equivalence;
pub mod evaluator;
pub mod evo;
pub mod failure;
pub mod irace;
pub mod local;
pub mod methods;
pub mod modules;
pub mod optimizer;
pub mod seeds;
pub mod service;
pub mod space;
pub mod stats;
pub mod store;
pub mod study;
