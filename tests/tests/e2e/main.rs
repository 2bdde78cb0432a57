//! End-to-end tests: repository checks and the real binaries.

mod resume;
mod tidy;
