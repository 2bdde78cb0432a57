//! Checking an [`FsmSpec`] built in code against the rules the parser enforces.

use super::{ConfigError, ErrorSite};
use crate::controllers::pfsm::spec::{
    ALPHA_RANGE, BehaviourSpec, ConditionSpec, ETA_RANGE, FsmSpec, MAX_STATES, MAX_TRANSITIONS,
    PROBABILITY_RANGE, RWM_RANGE, XI_RANGE,
};

/// Checks a PFSM built in code: 1 to [`MAX_STATES`] states, at most [`MAX_TRANSITIONS`]
/// transitions per state, every target an existing state other than the origin, every parameter
/// finite and in its range. A spec that passes prints (with
/// [`print_config`](super::print_config)) to a string that parses back to it; every spec that
/// [`parse_config`](super::parse_config) returns passes.
pub fn validate(spec: &FsmSpec) -> Result<(), ConfigError> {
    let n = spec.states.len();
    if n == 0 || n > MAX_STATES {
        return Err(error(
            None,
            None,
            format!("has {n} states; allowed 1..={MAX_STATES}"),
        ));
    }
    for (i, state) in spec.states.iter().enumerate() {
        let at_state = |message: String| error(Some(i), None, message);
        match state.behaviour {
            BehaviourSpec::Exploration { rwm } => {
                check_int(rwm, RWM_RANGE, "exploration's rwm (tau)").map_err(at_state)?
            }
            BehaviourSpec::Attraction { att } => {
                check_real(att, ALPHA_RANGE, "attraction's att (alpha)").map_err(at_state)?
            }
            BehaviourSpec::Repulsion { rep } => {
                check_real(rep, ALPHA_RANGE, "repulsion's rep (alpha)").map_err(at_state)?
            }
            BehaviourSpec::Stop | BehaviourSpec::Phototaxis | BehaviourSpec::AntiPhototaxis => {}
        }
        let m = state.transitions.len();
        if m > MAX_TRANSITIONS {
            return Err(at_state(format!(
                "has {m} transitions; allowed 0..={MAX_TRANSITIONS}"
            )));
        }
        for (j, t) in state.transitions.iter().enumerate() {
            let at = |message: String| error(Some(i), Some(j), message);
            if t.target >= n {
                return Err(at(format!(
                    "target state {} does not exist; the states are 0..={}",
                    t.target,
                    n - 1
                )));
            }
            if t.target == i {
                return Err(at(format!(
                    "target state {i} is the origin state; a transition must lead to another state"
                )));
            }
            let name = t.condition.name();
            match t.condition {
                ConditionSpec::BlackFloor { p }
                | ConditionSpec::GrayFloor { p }
                | ConditionSpec::WhiteFloor { p }
                | ConditionSpec::FixedProbability { p } => {
                    check_real(p, PROBABILITY_RANGE, &format!("{name}'s p (beta)")).map_err(at)?
                }
                ConditionSpec::NeighbourCount { xi, eta }
                | ConditionSpec::InvertedNeighbourCount { xi, eta } => {
                    check_int(xi, XI_RANGE, &format!("{name}'s p (xi)")).map_err(at)?;
                    check_real(eta, ETA_RANGE, &format!("{name}'s w (eta)")).map_err(at)?
                }
            }
        }
    }
    Ok(())
}

fn error(state: Option<usize>, transition: Option<usize>, message: String) -> ConfigError {
    ConfigError {
        site: ErrorSite::Spec { state, transition },
        message,
    }
}

fn check_int(v: u32, (lo, hi): (u32, u32), what: &str) -> Result<(), String> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!("{what} {v} out of range; allowed {lo}..={hi}"))
    }
}

/// Also rejects NaN (outside every range) and infinities.
fn check_real(v: f64, (lo, hi): (f64, f64), what: &str) -> Result<(), String> {
    if (lo..=hi).contains(&v) {
        Ok(())
    } else {
        Err(format!(
            "{what} {v} out of range; allowed [{lo}, {hi}] (a finite real)"
        ))
    }
}
