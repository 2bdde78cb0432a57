//! Printing an [`FsmSpec`] as its canonical configuration string.

use crate::controllers::pfsm::spec::{BehaviourSpec, ConditionSpec, FsmSpec};

/// Prints a PFSM as its canonical configuration string.
///
/// The canonical form is `--nstates N`, then for each state `i` in order: `--s{i} id`, the
/// behaviour parameter if it has one (`--rwm{i}`, `--att{i}` or `--rep{i}`), and, if the state
/// has transitions, `--n{i} m` followed for each transition `j` by `--n{i}x{j} k --c{i}x{j} c
/// --p{i}x{j} v`, plus `--w{i}x{j} v` for the neighbour-count conditions. `k` is the target
/// encoded as an index into the other states. Reals print in Rust's shortest round-trip form
/// (`5.0` as `5`, `0.03` as `0.03`), integers as integers, all separated by single spaces:
///
/// `--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1`
///
/// The spec is assumed to be valid (see [`validate`](super::validate)); for a valid spec,
/// [`parse_config`](super::parse_config) gives it back exactly.
pub fn print_config(spec: &FsmSpec) -> String {
    print_in(spec, true)
}

/// The canonical string of an Arlequin PFSM: as [`print_config`], without behaviour parameters
/// (its states run modules).
pub fn print_arlequin_config(spec: &FsmSpec) -> String {
    print_in(spec, false)
}

fn print_in(spec: &FsmSpec, parameters: bool) -> String {
    let mut out = Vec::new();
    let mut pair = |key: String, value: String| {
        out.push(key);
        out.push(value);
    };
    pair("--nstates".to_owned(), spec.states.len().to_string());
    for (i, state) in spec.states.iter().enumerate() {
        pair(format!("--s{i}"), state.behaviour.id().to_string());
        match state.behaviour {
            _ if !parameters => {}
            BehaviourSpec::Exploration { rwm } => pair(format!("--rwm{i}"), rwm.to_string()),
            BehaviourSpec::Attraction { att } => pair(format!("--att{i}"), att.to_string()),
            BehaviourSpec::Repulsion { rep } => pair(format!("--rep{i}"), rep.to_string()),
            BehaviourSpec::Stop | BehaviourSpec::Phototaxis | BehaviourSpec::AntiPhototaxis => {}
        }
        if state.transitions.is_empty() {
            continue;
        }
        pair(format!("--n{i}"), state.transitions.len().to_string());
        for (j, t) in state.transitions.iter().enumerate() {
            // The other states in increasing order: those below i keep their index.
            let k = if t.target < i {
                t.target
            } else {
                t.target.saturating_sub(1)
            };
            pair(format!("--n{i}x{j}"), k.to_string());
            pair(format!("--c{i}x{j}"), t.condition.id().to_string());
            match t.condition {
                ConditionSpec::BlackFloor { p }
                | ConditionSpec::GrayFloor { p }
                | ConditionSpec::WhiteFloor { p }
                | ConditionSpec::FixedProbability { p } => {
                    pair(format!("--p{i}x{j}"), p.to_string())
                }
                ConditionSpec::NeighbourCount { xi, eta }
                | ConditionSpec::InvertedNeighbourCount { xi, eta } => {
                    pair(format!("--p{i}x{j}"), xi.to_string());
                    pair(format!("--w{i}x{j}"), eta.to_string());
                }
            }
        }
    }
    out.join(" ")
}
