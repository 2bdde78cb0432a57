//! What a mission's score can be: its direction (every built-in mission is maximised), its range
//! and its granularity, as they follow from the mission's options. A coordinator checks every
//! result a worker sends against the rule of its key: a score the mission cannot produce is the
//! worker's fault, not the control software's.
//!
//! The ranges of the summed training objectives are bounds, not the exact extremes: a per-step
//! sum is at most the number of steps times the largest value one step can add (a distance
//! within the arena, the distance a robot can move in one step, with a wide margin for pushes).

use super::{MissionId, MissionSpec};
use crate::arena::DODECAGON_APOTHEM_M;

/// Whether a higher or a lower score is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Direction {
    /// Higher is better.
    Maximise,
    /// Lower is better.
    Minimise,
}

/// The values a score may take between its bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Granularity {
    /// Any finite real.
    Real,
    /// Whole numbers only.
    Integer,
    /// `k / n` for a whole `k` (exactly as `k as f64 / n as f64` computes it).
    Fraction(u32),
}

/// The scores a mission with given options can produce.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoreRule {
    /// Better is higher or lower.
    pub direction: Direction,
    /// Smallest possible score.
    pub min: f64,
    /// Largest possible score.
    pub max: f64,
    /// Which values between them.
    pub granularity: Granularity,
}

/// A generous bound on what one robot can move in one control step, cm (the top speed is
/// 1.2 cm per step; pushes by others stay far below this).
const STEP_MOVE_BOUND_CM: f64 = 100.0;

impl ScoreRule {
    /// The rule of `spec`'s mission.
    pub fn of(spec: &MissionSpec) -> ScoreRule {
        let n = f64::from(spec.robots);
        let steps = f64::from(spec.ticks) + 1.0;
        // Any two points of the arena, or a point and the light (1.5 m out, scaled), are
        // closer than this, m.
        let reach = spec.arena_scale * (4.0 * DODECAGON_APOTHEM_M + 1.5) + 1.0;
        let rule = |min: f64, max: f64, granularity| ScoreRule {
            direction: Direction::Maximise,
            min,
            max,
            granularity,
        };
        if let Ok(Some(def)) = spec.id.def() {
            return Self::of_def(def, spec);
        }
        match spec.id {
            // Every file mission was handled above; these are their rules should a file be
            // missing (tested not to happen).
            MissionId::AggregationXor => rule(0.0, 1.0, Granularity::Fraction(spec.robots)),
            MissionId::Foraging
            | MissionId::Aac
            | MissionId::Cfa
            | MissionId::CfaFixed
            | MissionId::Lcn
            | MissionId::Sca
            | MissionId::Spc
            | MissionId::File(_) => rule(f64::MIN, f64::MAX, Granularity::Real),
            MissionId::Exploration => rule(0.0, n * 400.0, Granularity::Integer),
            MissionId::Stop => rule(-n * steps * STEP_MOVE_BOUND_CM, 0.0, Granularity::Real),
            MissionId::Phototaxis => rule(-n * steps * reach, 0.0, Granularity::Real),
            MissionId::AntiPhototaxis => rule(0.0, n * steps * reach, Granularity::Real),
            MissionId::Attraction => {
                rule(-n * (n - 1.0) / 2.0 * steps * reach, 0.0, Granularity::Real)
            }
            MissionId::Repulsion => rule(0.0, n * steps * reach, Granularity::Real),
        }
    }

    /// The rule of a mission file run with `spec`: each term's range (and whether it is whole)
    /// follows from its kind, the options and its weight; the score's from their sum. A single
    /// unweighted term keeps its own granularity (AGGREGATION-XOR's k/N, FORAGING's whole
    /// deliveries); sums of whole terms with whole weights are whole; anything else is real,
    /// with a margin for rounding.
    pub fn of_def(def: &super::data::MissionDef, spec: &MissionSpec) -> ScoreRule {
        use super::data::{Estimate, Term};
        let n = f64::from(spec.robots);
        let steps = f64::from(spec.ticks);
        let s = spec.arena_scale;
        let (mut min, mut max) = (def.score.offset, def.score.offset);
        let mut whole = def.score.offset.fract() == 0.0;
        let mut single = None;
        for t in &def.score.terms {
            let (lo, hi, g) = match t {
                Term::RobotsInRegionAtEnd { .. } => (0.0, n, Granularity::Integer),
                Term::RobotsInRegionPerStep { .. } => (0.0, n * steps, Granularity::Integer),
                Term::FullerRegionAtEnd {
                    per_robot: true, ..
                } => (0.0, 1.0, Granularity::Fraction(spec.robots)),
                Term::FullerRegionAtEnd { .. } => (0.0, n, Granularity::Integer),
                Term::Deliveries { .. } => (0.0, f64::MAX, Granularity::Integer),
                Term::DistanceToNearestRobot {
                    cap,
                    samples,
                    estimate,
                    ..
                } => match estimate {
                    Estimate::Mean => (0.0, cap * s, Granularity::Real),
                    Estimate::LastSampleOverCount => {
                        (0.0, cap * s / f64::from(*samples), Granularity::Real)
                    }
                },
                Term::LargestNetworkArea { within_radius, .. } => {
                    let r = within_radius * s;
                    (0.0, std::f64::consts::PI * r * r, Granularity::Real)
                }
            };
            let w = t.weight();
            let (a, b) = (w * lo, w * hi);
            min += a.min(b);
            max += a.max(b);
            whole &= w.fract() == 0.0 && !matches!(g, Granularity::Real);
            single = Some(g);
        }
        let lone = def.score.terms.len() == 1
            && def.score.offset == 0.0
            && def.score.terms[0].weight() == 1.0;
        let granularity = match single {
            Some(g) if lone => g,
            _ if whole => Granularity::Integer,
            _ => Granularity::Real,
        };
        if matches!(granularity, Granularity::Real) {
            let margin = 1e-9 * (min.abs().max(max.abs())) + 1e-12;
            min -= margin;
            max += margin;
        }
        ScoreRule {
            direction: def.direction,
            min,
            max,
            granularity,
        }
    }

    /// Whether `score` is one this mission can produce; the error says why not.
    pub fn admits(&self, score: f64) -> Result<(), String> {
        if !score.is_finite() {
            return Err(format!("the score {score} is not finite"));
        }
        if score < self.min || score > self.max {
            return Err(format!(
                "the score {score} is outside the mission's range [{}, {}]",
                self.min, self.max
            ));
        }
        match self.granularity {
            Granularity::Real => Ok(()),
            Granularity::Integer if score.fract() == 0.0 => Ok(()),
            Granularity::Integer => Err(format!("the score {score} is not a whole number")),
            Granularity::Fraction(n) => {
                let k = (score * f64::from(n)).round();
                if k / f64::from(n) == score {
                    Ok(())
                } else {
                    Err(format!("the score {score} is not k/{n} for a whole k"))
                }
            }
        }
    }

    /// A score this rule admits, chosen by `u` in [0, 1): what a trivial evaluator (benchmarks of
    /// the design loop without simulation) answers, so that its results pass the checks a real
    /// one's do.
    pub fn pseudo_score(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0 - f64::EPSILON);
        match self.granularity {
            Granularity::Fraction(n) => (u * f64::from(n + 1)).floor() / f64::from(n.max(1)),
            Granularity::Integer => self.min + (u * (self.max - self.min).min(1000.0)).floor(),
            Granularity::Real => self.min + u * (self.max - self.min),
        }
    }

    /// Whether `a` is a better score than `b` under this rule.
    pub fn better(&self, a: f64, b: f64) -> bool {
        match self.direction {
            Direction::Maximise => a > b,
            Direction::Minimise => a < b,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aggregation_scores_are_fractions_of_the_swarm() {
        let r = ScoreRule::of(&MissionSpec::new(MissionId::AggregationXor));
        for k in 0..=20 {
            assert!(r.admits(k as f64 / 20.0).is_ok(), "{k}/20");
        }
        assert!(r.admits(7.5).unwrap_err().contains("outside"));
        assert!(r.admits(0.33).unwrap_err().contains("k/20"));
        assert!(r.admits(f64::NAN).unwrap_err().contains("not finite"));
        assert!(r.admits(-0.0).is_ok());
    }

    #[test]
    fn foraging_and_exploration_count_whole_things() {
        let f = ScoreRule::of(&MissionSpec::new(MissionId::Foraging));
        assert!(f.admits(37.0).is_ok());
        assert!(f.admits(2.5).unwrap_err().contains("whole"));
        assert!(f.admits(-1.0).is_err());
        let e = ScoreRule::of(&MissionSpec::new(MissionId::Exploration));
        assert!(e.admits(2391.0).is_ok() && e.admits(8001.0).is_err());
    }

    #[test]
    fn training_objectives_have_signs_and_bounds() {
        let spec = |id| MissionSpec::new(id);
        assert!(ScoreRule::of(&spec(MissionId::Stop)).admits(-736.6).is_ok());
        assert!(ScoreRule::of(&spec(MissionId::Stop)).admits(1.0).is_err());
        assert!(
            ScoreRule::of(&spec(MissionId::Phototaxis))
                .admits(-11_636.0)
                .is_ok()
        );
        assert!(
            ScoreRule::of(&spec(MissionId::AntiPhototaxis))
                .admits(62_054.0)
                .is_ok()
        );
        assert!(
            ScoreRule::of(&spec(MissionId::Attraction))
                .admits(-135_812.0)
                .is_ok()
        );
        assert!(
            ScoreRule::of(&spec(MissionId::Attraction))
                .admits(-1e12)
                .is_err()
        );
        assert!(
            ScoreRule::of(&spec(MissionId::Repulsion))
                .admits(10_709.0)
                .is_ok()
        );
        let r = ScoreRule::of(&spec(MissionId::Repulsion));
        assert!(r.better(2.0, 1.0) && !r.better(1.0, 2.0));
        for id in [
            MissionId::AggregationXor,
            MissionId::Foraging,
            MissionId::Stop,
        ] {
            let rule = ScoreRule::of(&spec(id));
            for u in [0.0, 0.3, 0.999_999] {
                assert!(rule.admits(rule.pseudo_score(u)).is_ok(), "{id:?} {u}");
            }
        }
    }
}
