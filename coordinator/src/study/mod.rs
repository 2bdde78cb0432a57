//! A study: every design method on every mission, several independent designs each, every best
//! design assessed on fresh seeds in the design model and in pseudo-reality (the protocol of the
//! AutoMoDe papers). [`config`] reads and checks the TOML configuration, [`run`] runs or resumes
//! the study into a directory (its store, `results.json`), [`results`] is that file;
//! [`ensemble`] is the optional family of pseudo-realities each design is also assessed in. A
//! study can also run in parts: [`select`] chooses some designs of some cells, [`parts`] is the
//! parts file a part writes and the merge of parts into the `results.json` of the whole study.
//! The designs
//! can run as jobs of a coordinator ([`RemoteDesigns`], which `arlequin experiment
//! --coordinator` provides); the assessments always run in this process.

pub mod config;
pub mod ensemble;
pub mod parts;
pub mod results;
pub mod run;
pub mod select;

use crate::failure::Failure;
use crate::store::Store;
use std::path::Path;
use std::sync::atomic::AtomicBool;

/// Where a study shows how far it is (`arlequin` draws a progress bar).
pub trait StudyProgress: Sync {
    /// The study's runs in all.
    fn set_length(&self, runs: u64);
    /// Runs done so far.
    fn set_position(&self, runs: u64);
    /// One more run done.
    fn inc(&self, runs: u64);
    /// What is running now.
    fn set_message(&self, text: &str);
    /// The study is over.
    fn finish(&self);
}

/// A study that shows nothing.
pub struct NoProgress;

impl StudyProgress for NoProgress {
    fn set_length(&self, _: u64) {}
    fn set_position(&self, _: u64) {}
    fn inc(&self, _: u64) {}
    fn set_message(&self, _: &str) {}
    fn finish(&self) {}
}

/// Runs a study's designs elsewhere (as jobs of a coordinator) before the study assesses them.
pub trait RemoteDesigns {
    /// Runs every design of `selection` that `store` does not hold finished, and records each
    /// result in `store` as a finished job of the design's spec. Returns the number of designs
    /// run.
    #[allow(clippy::too_many_arguments)]
    fn run_designs(
        &self,
        plan: &config::Plan,
        selection: &select::Selection,
        dir: &Path,
        store: &Store,
        runtime: &tokio::runtime::Runtime,
        progress: &dyn StudyProgress,
        cancel: &AtomicBool,
    ) -> Result<usize, Failure>;
}
