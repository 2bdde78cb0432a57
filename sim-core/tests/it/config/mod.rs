//! Tests of the AutoMoDe configuration string (`controllers::pfsm::config`): the documented
//! examples, one rejection per error class, the parsing quirks, `validate`, and property tests.

mod examples;
mod props;
mod rejections;

use sim_core::controllers::pfsm::config::{ConfigError, ErrorSite};

/// Asserts that `err` points at token `pos`, names `token` (or the end of the input when
/// `None`) and says `fragment`.
#[track_caller]
fn assert_names(err: &ConfigError, pos: usize, token: Option<&str>, fragment: &str) {
    let shown = err.to_string();
    assert_eq!(err.position(), Some(pos), "wrong position in: {shown}");
    assert!(
        shown.starts_with(&format!("token {pos} ")),
        "no `token {pos}` in: {shown}"
    );
    match token {
        Some(t) => {
            assert_eq!(err.token(), Some(t), "wrong token in: {shown}");
            assert!(
                shown.contains(&format!("`{t}`")),
                "token `{t}` not named in: {shown}"
            );
        }
        None => {
            assert!(
                matches!(err.site, ErrorSite::EndOfInput { .. }),
                "not at end: {shown}"
            );
            assert!(
                shown.contains("end of input"),
                "no `end of input` in: {shown}"
            );
        }
    }
    assert!(shown.contains(fragment), "`{fragment}` not in: {shown}");
}

/// Whether a parse error's text is well-formed: it names its token or the end of the input.
fn is_well_formed(err: &ConfigError) -> bool {
    let shown = err.to_string();
    let Some(pos) = err.position() else {
        return false;
    };
    shown.starts_with(&format!("token {pos} "))
        && match err.token() {
            Some(t) => shown.contains(&format!("`{t}`")),
            None => shown.contains("end of input"),
        }
}
