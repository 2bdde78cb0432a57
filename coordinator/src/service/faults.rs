//! Worker faults: what the coordinator refuses in a worker's result, and the quarantine of
//! workers that keep sending such results.
//!
//! A result is checked against what its key implies ([`check_result`]): an evaluation (not an
//! error, not empty) of this build's model version, of exactly the key's number of steps, whose
//! score the mission can produce ([`sim_core::missions::ScoreRule`]). Anything else is the
//! worker's fault, never the control software's: the dispatcher gives the task to another worker,
//! or confirms it by evaluating the key itself, and a worker with repeated faults is quarantined
//! (its stream closed with the reason, its name refused for a while).

use proto::v1;
use sim_core::missions::ScoreRule;
use sim_core::{Evaluation, MODEL_VERSION, MissionSpec};
use std::collections::BTreeMap;
use tokio::time::Instant;

/// The evaluation of a worker's result for a key of `mission`, or why it is refused.
pub fn check_result(
    mission: &MissionSpec,
    outcome: Option<v1::task_result::Outcome>,
) -> Result<Evaluation, String> {
    let e = match outcome {
        Some(v1::task_result::Outcome::Evaluation(e)) => proto::convert::evaluation_from_wire(&e)?,
        Some(v1::task_result::Outcome::Error(e)) => {
            return Err(format!("the worker reported an error: {e}"));
        }
        None => return Err("the result has no outcome".to_owned()),
    };
    if e.model_version != MODEL_VERSION {
        return Err(format!(
            "the evaluation is of model version {}, not {MODEL_VERSION}",
            e.model_version
        ));
    }
    if e.ticks != mission.ticks {
        return Err(format!(
            "the evaluation ran {} steps, the key asks for {}",
            e.ticks, mission.ticks
        ));
    }
    ScoreRule::of(mission).admits(e.score)?;
    Ok(e)
}

/// Worker names refused until a given time, with the reason.
#[derive(Debug, Default)]
pub struct Quarantine {
    until: BTreeMap<String, (Instant, String)>,
}

impl Quarantine {
    /// Refuses `name` until `until` because of `why`.
    pub fn add(&mut self, name: &str, until: Instant, why: String) {
        self.until.insert(name.to_owned(), (until, why));
    }

    /// Why `name` is refused now, if it is; forgets quarantines that are over.
    pub fn refuses(&mut self, name: &str, now: Instant) -> Option<String> {
        self.until.retain(|_, (until, _)| *until > now);
        self.until.get(name).map(|(until, why)| {
            let left = until.saturating_duration_since(now).as_secs();
            format!("worker `{name}` is quarantined for {left} s more: {why}")
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim_core::MissionId;

    fn eval(score: f64, ticks: u32, model_version: u32) -> Option<v1::task_result::Outcome> {
        Some(v1::task_result::Outcome::Evaluation(v1::Evaluation {
            score,
            ticks,
            model_version,
            non_finite_commands: 0,
        }))
    }

    #[test]
    fn results_are_checked_against_their_key() {
        let m = MissionSpec::new(MissionId::AggregationXor);
        let t = m.ticks;
        assert!(check_result(&m, eval(0.35, t, MODEL_VERSION)).is_ok());
        let refused = [
            (eval(7.5, t, MODEL_VERSION), "outside"),
            (eval(0.351, t, MODEL_VERSION), "k/20"),
            (eval(f64::NAN, t, MODEL_VERSION), "finite"),
            (eval(0.35, 1, MODEL_VERSION), "1 steps"),
            (eval(0.35, t, MODEL_VERSION + 1), "model version"),
            (None, "no outcome"),
            (
                Some(v1::task_result::Outcome::Error("boom".into())),
                "reported an error: boom",
            ),
        ];
        for (outcome, needle) in refused {
            let e = check_result(&m, outcome).unwrap_err();
            assert!(e.contains(needle), "{e:?} should say {needle:?}");
        }
    }

    #[test]
    fn quarantines_expire() {
        let mut q = Quarantine::default();
        let now = Instant::now();
        q.add(
            "liar",
            now + std::time::Duration::from_secs(60),
            "3 faults".into(),
        );
        assert!(q.refuses("liar", now).unwrap().contains("3 faults"));
        assert!(q.refuses("honest", now).is_none());
        assert!(
            q.refuses("liar", now + std::time::Duration::from_secs(61))
                .is_none()
        );
        assert!(q.until.is_empty(), "an expired quarantine is forgotten");
    }
}
