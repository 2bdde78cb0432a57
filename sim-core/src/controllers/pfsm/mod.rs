//! Chocolate's probabilistic finite-state machine: its description (`spec`), its AutoMoDe
//! configuration string (`config`), the RM1.2 reference model (`rm12`), the six behaviours, the six
//! conditions and the state machine that runs them (`fsm`).

pub mod behaviours;
pub mod conditions;
pub mod config;
pub mod fsm;
pub mod rm12;
pub mod spec;

pub use config::{
    ConfigError, parse_arlequin_config, parse_config, print_arlequin_config, print_config,
};
pub use fsm::Pfsm;
pub use spec::{BehaviourSpec, ConditionSpec, FsmSpec, StateSpec, TransitionSpec};
