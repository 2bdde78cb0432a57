//! The integration tests of the worker, in one test binary: its command line, its session with a
//! coordinator (fake and real) and TLS.

mod cli;
mod common;
mod session;
mod tls;
