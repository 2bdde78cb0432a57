//! Chocolate's probabilistic finite-state machine: its description (`spec`), its AutoMoDe
//! configuration string (`config`), the RM1.2 reference model (`rm12`), the six behaviours, the six
//! conditions, the state machine that runs them (`fsm`) and its transition rule (`transitions`), which
//! Arlequin's machine shares.

pub mod behaviours;
pub mod conditions;
pub mod config;
pub mod fsm;
pub mod rm12;
pub mod spec;
pub mod transitions;

pub use config::{
    ConfigError, parse_arlequin_config, parse_config, print_arlequin_config, print_config,
};
pub use fsm::Pfsm;
pub use spec::{BehaviourSpec, ConditionSpec, FsmSpec, StateSpec, TransitionSpec};
