//! The built-in grammars: AutoMoDe-Chocolate's (133 parameters) and AutoMoDe-Arlequin's (121),
//! generated for 4 states of 4 transitions as AutoMoDe's `grammar_generator.sh` does
//!.
//!
//! Per state `i` (0..4), in this order: `S{i}` (behaviour, active when `NumStates > i`), the
//! behaviour parameters `RWM{i}` (exploration), `ATT{i}` (attraction), `REP{i}` (repulsion),
//! then `NumConnections{i}` (active when `NumStates > max(1, i)`), then per transition `j`
//! (0..4): `N{i}x{j}` (target index in `0..NumStates-2`), `C{i}x{j}` (condition), `P{i}x{j}`
//! (probability for conditions 0, 1, 2, 5), `B{i}x{j}`/`W{i}x{j}` (neighbour count, condition
//! 3) and `BI{i}x{j}`/`WI{i}x{j}` (inverted neighbour count, condition 4); `P`, `B` and `BI`
//! share the switch `--p{i}x{j}`, `W` and `WI` share `--w{i}x{j}`. Conditions are written as
//! AutoMoDe writes them, with `as.numeric(...)`. Inactive parents make their children inactive,
//! so for example the parameters of state 3 exist only when `NumStates = 4`. This file order is
//! also the key order of [`print_config`](sim_core::controllers::pfsm::print_config), so the
//! command line of a Chocolate configuration is its canonical AutoMoDe string.

use super::{Domain, Expr, Param, ParamSpace, ParamType, parse_expr};

/// Number of states of the generated grammars.
pub const STATES: usize = 4;
/// Number of transitions per state of the generated grammars.
pub const TRANSITIONS: usize = 4;
/// Decimals of real values in AutoMoDe's scenarios.
pub const DIGITS: u32 = 2;

/// The AutoMoDe-Chocolate grammar: 133 parameters, none fixed, digits 2.
pub fn chocolate() -> ParamSpace {
    build(true)
}

/// The AutoMoDe-Arlequin grammar: Chocolate's without the behaviour parameters `RWM`, `ATT` and
/// `REP` (121 parameters); `S{i}` picks one of the six neural-network modules.
pub fn arlequin() -> ParamSpace {
    build(false)
}

fn values(n: usize) -> Domain {
    Domain::Values((0..n).map(|v| v.to_string()).collect())
}

fn range(lower: &str, upper: &str) -> Domain {
    Domain::Range {
        lower: expr(lower),
        upper: expr(upper),
    }
}

fn expr(text: &str) -> Expr {
    match parse_expr(text) {
        Ok(e) => e,
        Err(e) => unreachable!("built-in grammar expression `{text}`: {e}"),
    }
}

fn param(name: String, label: String, ty: ParamType, domain: Domain, condition: &str) -> Param {
    Param {
        name,
        label,
        ty,
        log: false,
        domain,
        condition: (!condition.is_empty()).then(|| expr(condition)),
    }
}

fn build(behaviour_params: bool) -> ParamSpace {
    use ParamType::{Categorical as C, Integer as I, Real as R};
    let mut ps = vec![param(
        "NumStates".into(),
        "--nstates ".into(),
        I,
        range("1", &STATES.to_string()),
        "",
    )];
    for i in 0..STATES {
        ps.push(param(
            format!("S{i}"),
            format!("--s{i} "),
            C,
            values(6),
            &format!("as.numeric(NumStates) > {i}"),
        ));
        if behaviour_params {
            for (name, ty, dom, id) in [
                ("RWM", I, range("1", "100"), 0),
                ("ATT", R, range("1", "5"), 4),
                ("REP", R, range("1", "5"), 5),
            ] {
                ps.push(param(
                    format!("{name}{i}"),
                    format!("--{}{i} ", name.to_lowercase()),
                    ty,
                    dom,
                    &format!("as.numeric(S{i}) == {id}"),
                ));
            }
        }
        ps.push(param(
            format!("NumConnections{i}"),
            format!("--n{i} "),
            I,
            range("1", &TRANSITIONS.to_string()),
            &format!("as.numeric(NumStates) > {}", i.max(1)),
        ));
        for j in 0..TRANSITIONS {
            let t = format!("{i}x{j}");
            let on = format!("as.numeric(NumConnections{i}) > {j}");
            let cond = |test: &str| format!("as.numeric(C{t}) {test}");
            ps.push(param(
                format!("N{t}"),
                format!("--n{t} "),
                I,
                range("0", "NumStates-2"),
                &on,
            ));
            ps.push(param(
                format!("C{t}"),
                format!("--c{t} "),
                C,
                values(6),
                &on,
            ));
            let p_label = format!("--p{t} ");
            let w_label = format!("--w{t} ");
            ps.push(param(
                format!("P{t}"),
                p_label.clone(),
                R,
                range("0", "1"),
                &cond("%in% c(0, 1, 2, 5)"),
            ));
            ps.push(param(
                format!("B{t}"),
                p_label.clone(),
                I,
                range("1", "10"),
                &cond("== 3"),
            ));
            ps.push(param(
                format!("W{t}"),
                w_label.clone(),
                R,
                range("0", "20"),
                &cond("== 3"),
            ));
            ps.push(param(
                format!("BI{t}"),
                p_label,
                I,
                range("1", "10"),
                &cond("== 4"),
            ));
            ps.push(param(
                format!("WI{t}"),
                w_label,
                R,
                range("0", "20"),
                &cond("== 4"),
            ));
        }
    }
    match ParamSpace::new(ps, Vec::new(), DIGITS) {
        Ok(space) => space,
        Err(e) => unreachable!("built-in grammar: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_match_control_software_section_7() {
        assert_eq!(chocolate().params.len(), 133);
        assert_eq!(chocolate().non_fixed_count(), 133);
        assert_eq!(arlequin().params.len(), 121);
        assert_eq!(arlequin().non_fixed_count(), 121);
    }

    #[test]
    fn lines_read_as_automode_writes_them() {
        let s = chocolate();
        let p = |n: &str| &s.params[s.index(n).unwrap()];
        assert_eq!(p("S0").condition, Some(expr("as.numeric(NumStates)>0")));
        assert_eq!(p("RWM2").condition, Some(expr("as.numeric(S2)==0")));
        assert_eq!(
            p("NumConnections0").condition,
            Some(expr("as.numeric(NumStates)>1"))
        );
        assert_eq!(
            p("NumConnections3").condition,
            Some(expr("as.numeric(NumStates)>3"))
        );
        assert_eq!(
            p("P1x2").condition,
            Some(expr("as.numeric(C1x2) %in% c(0,1,2,5)"))
        );
        assert_eq!(p("N1x2").domain, range("0", "NumStates - 2"));
        assert_eq!(p("BI0x0").label, "--p0x0 ");
        assert_eq!(p("WI0x0").label, "--w0x0 ");
        assert_eq!(p("ATT3").ty, ParamType::Real);
        assert_eq!(s.digits, 2);
    }

    #[test]
    fn state_three_exists_only_with_four_states() {
        let s = chocolate();
        let mut c = vec![None; s.params.len()];
        c[0] = Some(super::super::Value::Int(3));
        let s3 = s.index("S3").unwrap();
        let n3 = s.index("NumConnections3").unwrap();
        assert!(!s.is_active(s3, &c));
        assert!(!s.is_active(n3, &c));
        assert!(!s.is_active(s.index("RWM3").unwrap(), &c));
        c[0] = Some(super::super::Value::Int(4));
        assert!(s.is_active(s3, &c) && s.is_active(n3, &c));
    }
}
