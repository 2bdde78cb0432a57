//! Chocolate's six conditions (placeholder).
