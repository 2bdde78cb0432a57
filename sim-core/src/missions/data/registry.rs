//! The mission files a process was given (`--mission-file`, a job spec, a task from a
//! coordinator): each is parsed, checked and kept once under its canonical text, and named by a
//! [`FileMission`] handle, so that a [`crate::MissionSpec`] stays a small `Copy` value. The
//! handle is local to the process; what identifies a file mission across processes, stores and
//! the wire is its canonical text, and in evaluation keys its SHA-256 ([`file_digest`]).
//!
//! Entries are never removed (a run may hold a handle at any time), so the registry is capped
//! at [`MAX_FILE_MISSIONS`] distinct definitions per process.

use super::MissionDef;
use sha2::{Digest, Sha256};
use std::sync::RwLock;

/// Most distinct mission files one process keeps.
pub const MAX_FILE_MISSIONS: usize = 4096;

/// A registered mission file (a handle; see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FileMission(u32);

/// What the registry keeps of a file.
#[derive(Debug)]
pub struct Entry {
    /// The checked definition.
    pub def: MissionDef,
    /// Its canonical text.
    pub text: String,
    /// The SHA-256 of the canonical text, hex.
    pub digest: String,
}

static REGISTRY: RwLock<Vec<&'static Entry>> = RwLock::new(Vec::new());

/// The SHA-256 of `text`, lower-case hex.
pub fn file_digest(text: &str) -> String {
    Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Parses, checks and registers a mission file; the same canonical text always gives the same
/// handle. The geometry is checked with the file's own robots (a run with other options is
/// checked again by whoever builds it). The error names the line, the key and what is
/// allowed, what is wrong with the geometry, or says the registry is full.
pub fn register(text: &str) -> Result<FileMission, String> {
    let def = MissionDef::parse(text)?;
    let canonical = def.to_text();
    super::check_geometry(&def, def.robots, 1.0)?;
    let mut reg = REGISTRY.write().unwrap_or_else(|e| e.into_inner());
    if let Some(k) = reg.iter().position(|e| e.text == canonical) {
        return Ok(FileMission(k as u32));
    }
    if reg.len() >= MAX_FILE_MISSIONS {
        return Err(format!(
            "this process already holds {MAX_FILE_MISSIONS} distinct mission files; restart it to load others"
        ));
    }
    let digest = file_digest(&canonical);
    // Leaked on purpose: entries live as long as the process (bounded above).
    let entry: &'static Entry = Box::leak(Box::new(Entry {
        def,
        text: canonical,
        digest,
    }));
    reg.push(entry);
    Ok(FileMission(reg.len() as u32 - 1))
}

impl FileMission {
    /// The registered file.
    pub fn entry(self) -> &'static Entry {
        let reg = REGISTRY.read().unwrap_or_else(|e| e.into_inner());
        // A handle exists only once its entry does, and entries are never removed.
        reg[self.0 as usize]
    }
}
