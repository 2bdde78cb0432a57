//! The RM1.2 reference model (placeholder).
