//! Arlequin's module sets, in one place: the set file and its NEAT export ([`set`], whose items
//! are re-exported here), the parts files and their merge ([`parts`]), the generation pipeline on
//! the engine ([`pipeline`]), the shipped set Arlequin uses without `--modules` ([`shipped`]) and
//! the evidence that the modules learnt their objectives ([`evidence`]).

pub mod evidence;
pub mod parts;
pub mod pipeline;
pub mod set;
pub mod shipped;

pub use set::*;
