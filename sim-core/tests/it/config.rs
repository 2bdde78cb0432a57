//! Configuration-string tests (placeholder).
