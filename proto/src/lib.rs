//! proto: the gRPC API of the arlequin design service.
//!
//! This crate will hold the `.proto` definitions of the two services (Jobs, for clients; Work,
//! for workers), their generated code (tonic + prost, compiled with protox, so no system
//! `protoc` is needed) and the one module that converts between wire types and sim-core types.
//! Until the distributed service exists it only fixes the API version that both sides check.
#![warn(missing_docs)]

/// Version of the wire API; a worker and a coordinator with different versions refuse each other.
pub const API_VERSION: u32 = 1;
