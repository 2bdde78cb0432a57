//! Which simulation model a store's jobs were designed with (meta key `model-version`).
//!
//! Evaluation keys carry the model version, so evaluations of two models never mix; a job does not
//! (its spec has no model version), so a finished job of an older model would be found by its spec
//! and its design returned as if made by this build, and a running one would be resumed on another
//! model. A store therefore holds the jobs of one model version: the first open by a build writes
//! its [`sim_core::MODEL_VERSION`]; a store whose jobs were made by another model is refused. A
//! store written before this key existed and holding jobs was written by model version 1.

use std::path::Path;

use sim_core::MODEL_VERSION;

use super::error::StoreError;

/// Key of the model-version record in tree `meta` (the decimal text of the version).
pub const META_MODEL_KEY: &[u8] = b"model-version";

/// The model version of the stores that predate [`META_MODEL_KEY`].
const MODEL_VERSION_BEFORE_THE_KEY: u32 = 1;

/// Checks (and on first use writes) the store's model version.
pub(super) fn check_model_version(
    path: &Path,
    meta: &sled::Tree,
    jobs: &sled::Tree,
) -> Result<(), StoreError> {
    let found = match meta.get(META_MODEL_KEY)? {
        Some(bytes) => std::str::from_utf8(&bytes)
            .ok()
            .and_then(|t| t.parse::<u32>().ok())
            .ok_or_else(|| StoreError::BadFormat {
                path: path.to_path_buf(),
                detail: format!(
                    "model-version record `{}` is not an integer",
                    String::from_utf8_lossy(&bytes)
                ),
            })?,
        None if jobs.is_empty() => {
            meta.insert(META_MODEL_KEY, MODEL_VERSION.to_string().as_bytes())?;
            return Ok(());
        }
        None => MODEL_VERSION_BEFORE_THE_KEY,
    };
    if found == MODEL_VERSION {
        return Ok(());
    }
    Err(StoreError::ModelVersion {
        path: path.to_path_buf(),
        found,
        expected: MODEL_VERSION,
    })
}
