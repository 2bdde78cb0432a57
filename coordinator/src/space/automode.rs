//! Configurations of the AutoMoDe grammars to and from PFSMs ([`FsmSpec`]) and AutoMoDe
//! configuration strings.
//!
//! The parameter names of [`grammar`](super::grammar) carry the meaning: `NumStates`, `S{i}`,
//! `RWM{i}`, `ATT{i}`, `REP{i}`, `NumConnections{i}`, and per transition `N`, `C`, `P`, `B`,
//! `W`, `BI`, `WI` followed by `{i}x{j}`. Any space that uses these names and AutoMoDe's
//! switches works, for example one read from AutoMoDe's own `grammar.txt`.

use std::collections::BTreeMap;

use sim_core::controllers::pfsm::config::validate as validate_fsm;
use sim_core::controllers::pfsm::{
    BehaviourSpec, ConditionSpec, FsmSpec, parse_config, print_config,
};

use super::{Configuration, ParamSpace, ParamType, SpaceError, Value};

/// The PFSM of a Chocolate configuration: the configuration's command line
/// ([`ParamSpace::command_line`], which is the AutoMoDe configuration string, reals with at most
/// `digits` decimals) parsed with [`parse_config`], whose error is returned as
/// [`SpaceError::Automode`].
///
/// The configuration is not checked against the grammar first (call [`ParamSpace::validate`]
/// for that); `parse_config` rejects anything that is not a valid PFSM, such as a value for a
/// parameter that does not apply or a missing one. This lets the configurations of
/// [`from_fsm`] with terminal states convert back.
///
/// For the Arlequin grammar use [`to_automode_string`]: its states carry no behaviour
/// parameters, which [`BehaviourSpec`] requires, so `parse_config` rejects its strings.
pub fn to_fsm(space: &ParamSpace, config: &Configuration) -> Result<FsmSpec, SpaceError> {
    let line = space.command_line(config);
    parse_config(&line).map_err(|source| SpaceError::Automode {
        config: line,
        source,
    })
}

/// The AutoMoDe configuration string of a configuration of any AutoMoDe grammar, for the
/// Arlequin grammar in particular (`--nstates 2 --s0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03
/// --s1 1`, where `--s{i}` names a neural-network module). This is
/// [`ParamSpace::command_line`]; the configuration is not checked (call
/// [`ParamSpace::validate`] first). Arlequin strings have no behaviour parameters, so
/// [`parse_config`] (which is Chocolate's parser) does not read them.
pub fn to_automode_string(space: &ParamSpace, config: &Configuration) -> String {
    space.command_line(config)
}

/// What a parameter should hold, by name.
enum Want {
    Text(String),
    Num(f64),
}

/// The configuration of `space` that describes `fsm`: the inverse of [`to_fsm`], so that
/// `from_fsm(space, &to_fsm(space, c)?)? == c` for every valid configuration `c` of the
/// Chocolate grammar.
///
/// Transition targets are encoded as AutoMoDe indices into the other states; reals are rounded
/// to the space's digits (a PFSM written by hand may have more decimals). Behaviour parameters
/// that the space does not have are dropped (the Arlequin grammar has none).
///
/// **Terminal states.** Hand-written AutoMoDe machines often have a state without outgoing
/// transitions in a machine of two or more states (`--nstates 2 --s0 4 --att0 5 --n0 1 ... --s1
/// 1`). The grammar cannot sample those (`NumConnections{i}` is in 1..=4 whenever it is active),
/// but irace's configurations can still carry them: `from_fsm` leaves `NumConnections{i}` NA for
/// such a state, and the result then passes every check of [`ParamSpace::validate`] except that
/// one (so `validate` tells whether a machine is in the grammar proper), and [`to_fsm`] converts
/// it back.
///
/// Errors: an invalid `fsm`; a transition parameter or state the space lacks; and any other
/// failure of [`ParamSpace::validate`] on the result (for example more states than allowed).
pub fn from_fsm(space: &ParamSpace, fsm: &FsmSpec) -> Result<Configuration, SpaceError> {
    validate_fsm(fsm).map_err(|source| SpaceError::Automode {
        config: print_config(fsm),
        source,
    })?;
    let n = fsm.states.len();
    let mut terminal = Vec::new();
    let mut want: BTreeMap<String, (Want, bool)> = BTreeMap::new();
    let mut put = |name: String, w: Want, required: bool| {
        want.insert(name, (w, required));
    };
    put("NumStates".into(), Want::Num(n as f64), true);
    for (i, state) in fsm.states.iter().enumerate() {
        put(
            format!("S{i}"),
            Want::Text(state.behaviour.id().to_string()),
            true,
        );
        match state.behaviour {
            BehaviourSpec::Exploration { rwm } => {
                put(format!("RWM{i}"), Want::Num(rwm.into()), false)
            }
            BehaviourSpec::Attraction { att } => put(format!("ATT{i}"), Want::Num(att), false),
            BehaviourSpec::Repulsion { rep } => put(format!("REP{i}"), Want::Num(rep), false),
            BehaviourSpec::Stop | BehaviourSpec::Phototaxis | BehaviourSpec::AntiPhototaxis => {}
        }
        if state.transitions.is_empty() {
            terminal.push(format!("NumConnections{i}"));
            continue;
        }
        put(
            format!("NumConnections{i}"),
            Want::Num(state.transitions.len() as f64),
            true,
        );
        for (j, t) in state.transitions.iter().enumerate() {
            let k = if t.target < i { t.target } else { t.target - 1 };
            put(format!("N{i}x{j}"), Want::Num(k as f64), true);
            put(
                format!("C{i}x{j}"),
                Want::Text(t.condition.id().to_string()),
                true,
            );
            match t.condition {
                ConditionSpec::BlackFloor { p }
                | ConditionSpec::GrayFloor { p }
                | ConditionSpec::WhiteFloor { p }
                | ConditionSpec::FixedProbability { p } => {
                    put(format!("P{i}x{j}"), Want::Num(p), true)
                }
                ConditionSpec::NeighbourCount { xi, eta } => {
                    put(format!("B{i}x{j}"), Want::Num(xi.into()), true);
                    put(format!("W{i}x{j}"), Want::Num(eta), true);
                }
                ConditionSpec::InvertedNeighbourCount { xi, eta } => {
                    put(format!("BI{i}x{j}"), Want::Num(xi.into()), true);
                    put(format!("WI{i}x{j}"), Want::Num(eta), true);
                }
            }
        }
    }
    let mut config: Configuration = Vec::with_capacity(space.params.len());
    for p in &space.params {
        let value = match want.remove(&p.name) {
            None => None,
            Some((Want::Text(s), _)) if p.ty.is_discrete() => Some(Value::Text(s)),
            Some((Want::Num(x), _)) if p.ty.is_discrete() => {
                Some(Value::Text(space.format_number(x)))
            }
            Some((Want::Num(x), _)) if p.ty == ParamType::Integer => Some(Value::Int(x as i64)),
            Some((Want::Num(x), _)) => Some(Value::Real(space.round_real(x))),
            Some((Want::Text(s), _)) => {
                return Err(SpaceError::param(
                    &p.name,
                    format!(
                        "the machine gives it the id `{s}`, but it is a `{}` parameter; AutoMoDe \
                         grammars make behaviours and conditions categorical",
                        p.type_code()
                    ),
                ));
            }
        };
        config.push(value);
    }
    if let Some((name, _)) = want.iter().find(|(_, (_, required))| *required) {
        return Err(SpaceError::space(format!(
            "the machine needs the parameter `{name}`, which the space does not have"
        )));
    }
    space.validate_with(&config, |k| terminal.contains(&space.params[k].name))?;
    Ok(config)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::{arlequin, chocolate};

    const EXAMPLE: &str = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";

    #[test]
    fn the_real_example_converts_both_ways() {
        let s = chocolate();
        let fsm = parse_config(EXAMPLE).unwrap();
        let c = from_fsm(&s, &fsm).unwrap();
        assert_eq!(s.command_line(&c), EXAMPLE);
        assert_eq!(to_fsm(&s, &c).unwrap(), fsm);
    }

    #[test]
    fn arlequin_drops_behaviour_parameters() {
        let s = arlequin();
        let c = from_fsm(&s, &parse_config(EXAMPLE).unwrap()).unwrap();
        assert_eq!(
            to_automode_string(&s, &c),
            "--nstates 2 --s0 4 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1"
        );
        assert!(matches!(to_fsm(&s, &c), Err(SpaceError::Automode { .. })));
    }

    #[test]
    fn terminal_states_are_outside_the_grammar_but_convert_back() {
        let s = chocolate();
        let fsm = parse_config(EXAMPLE).unwrap();
        let c = from_fsm(&s, &fsm).unwrap();
        let e = s.validate(&c).unwrap_err().to_string();
        assert!(
            e.contains("NumConnections1") && e.contains("no value"),
            "{e}"
        );
        let one = parse_config("--nstates 1 --s0 1").unwrap();
        let c = from_fsm(&s, &one).unwrap();
        s.validate(&c).unwrap();
        assert_eq!(to_fsm(&s, &c).unwrap(), one);
    }

    #[test]
    fn machines_beyond_the_space_are_errors() {
        let mut space = chocolate();
        space.params.truncate(40); // no parameters for states 2 and 3
        let small = ParamSpace::new(space.params, Vec::new(), 2).unwrap();
        let fsm =
            parse_config("--nstates 3 --s0 1 --n0 1 --n0x0 1 --c0x0 5 --p0x0 0.5 --s1 1 --s2 1")
                .unwrap();
        assert!(from_fsm(&small, &fsm).is_err());
    }

    #[test]
    fn reals_are_rounded_to_the_digits() {
        let s = chocolate();
        let fsm = parse_config("--nstates 1 --s0 4 --att0 2.456").unwrap();
        let c = from_fsm(&s, &fsm).unwrap();
        assert_eq!(s.command_line(&c), "--nstates 1 --s0 4 --att0 2.46");
    }
}
