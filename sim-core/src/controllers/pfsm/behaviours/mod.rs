//! Chocolate's six behaviours (placeholder).
