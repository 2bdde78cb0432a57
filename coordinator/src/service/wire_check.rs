//! What the service's errors say about a submitted spec: echoed input cut to a readable length,
//! numbers in their short form, and the one rule for fields a method does not take (refused,
//! naming the field and the methods that take it).

use crate::methods::Method;
use proto::v1;
use tonic::Status;

/// Echoed input longer than this is cut (gRPC drops error messages of about 16 KB and more).
pub const ECHO_LIMIT: usize = 200;

/// `text`, cut to [`ECHO_LIMIT`] characters with its length said when longer.
pub fn brief(text: &str) -> String {
    let n = text.chars().count();
    if n <= ECHO_LIMIT {
        return text.to_owned();
    }
    let head: String = text.chars().take(ECHO_LIMIT).collect();
    format!("{head}... ({n} characters in all)")
}

/// `x` in its short form: the exponent notation for very small and very large magnitudes (Rust's
/// `{}` would print 5e-324 as 324 digits).
pub fn num(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// An InvalidArgument naming `spec.{field}`, its explanation cut if it echoes long input.
pub fn bad(field: &str, why: &str) -> Status {
    Status::invalid_argument(format!("spec.{field}: {}", brief_message(why)))
}

/// A message whose parts may echo input: each over-long run between spaces is cut.
fn brief_message(why: &str) -> String {
    if why.chars().count() <= 4 * ECHO_LIMIT {
        return why.to_owned();
    }
    why.split(' ').map(brief).collect::<Vec<_>>().join(" ")
}

/// Refuses every field of `spec` that `method` does not take, naming it.
pub fn refuse_unused(method: Method, spec: &v1::JobSpec) -> Result<(), Status> {
    let racing = "racing methods only: chocolate, arlequin";
    let checks: [(&str, bool, bool, &str); 7] = [
        (
            "mission",
            !spec.mission.is_empty(),
            method != Method::Modules,
            "method modules trains each behaviour on its own mission; leave it empty",
        ),
        (
            "mission_file",
            !spec.mission_file.is_empty(),
            method != Method::Modules,
            "method modules trains each behaviour on its own mission; leave it empty",
        ),
        ("non_elitist", spec.non_elitist, method.is_racing(), racing),
        ("test", !spec.test.is_empty(), method.is_racing(), racing),
        (
            "modules",
            !spec.modules.is_empty(),
            method == Method::Arlequin,
            "method arlequin only",
        ),
        (
            "designs",
            spec.designs != 0,
            method == Method::Modules,
            "method modules only",
        ),
        (
            "reevaluations",
            spec.reevaluations != 0,
            method == Method::Modules,
            "method modules only",
        ),
    ];
    for (field, given, taken, which) in checks {
        if given && !taken {
            let why = format!("method {method} takes no {field} ({which})");
            return Err(Status::invalid_argument(format!("spec.{field}: {why}")));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_echoes_are_cut_and_numbers_are_short() {
        let long = "x".repeat(20_000);
        let b = brief(&long);
        assert!(b.len() < 300 && b.contains("20000 characters"), "{b}");
        assert_eq!(brief("short"), "short");
        let status = bad(
            "mission",
            &format!("unknown mission `{long}`; allowed: a, b"),
        );
        assert!(status.message().len() < 400, "{}", status.message().len());
        assert!(status.message().contains("allowed: a, b"));
        assert_eq!(num(5e-324), "5e-324");
        assert_eq!(num(0.1), "0.1");
        assert_eq!(num(3600.0), "3600");
        assert_eq!(num(1e300), "1e300");
    }

    #[test]
    fn every_method_refuses_what_it_does_not_take() {
        let spec = |f: fn(&mut v1::JobSpec)| {
            let mut s = v1::JobSpec::default();
            f(&mut s);
            s
        };
        let e = refuse_unused(Method::Evostick, &spec(|s| s.non_elitist = true)).unwrap_err();
        assert!(
            e.message().starts_with("spec.non_elitist: method evostick"),
            "{}",
            e.message()
        );
        let e = refuse_unused(Method::Chocolate, &spec(|s| s.reevaluations = 3)).unwrap_err();
        assert!(
            e.message().starts_with("spec.reevaluations:"),
            "{}",
            e.message()
        );
        let e = refuse_unused(Method::Modules, &spec(|s| s.test = "t-test".into())).unwrap_err();
        assert!(e.message().starts_with("spec.test:"), "{}", e.message());
        assert!(refuse_unused(Method::Arlequin, &spec(|s| s.test = "t-test".into())).is_ok());
    }
}
