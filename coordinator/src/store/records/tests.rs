//! Unit tests of the record layer: versions, strictness and exact round trips of reals.

use super::*;
use crate::engine::JobSpec;
use crate::irace::iterated::RacingOptions;
use crate::methods::{MethodOptions, RacingJobOptions};
use proptest::prelude::*;
use sim_core::{MissionId, MissionSpec, ModelParams};

fn evaluation(score: f64) -> Evaluation {
    Evaluation {
        score,
        ticks: 50,
        model_version: 1,
        diagnostics: Diagnostics {
            non_finite_commands: 3,
        },
    }
}

#[test]
fn another_record_version_is_refused_naming_both() {
    let mut r = EvaluationRecord::from_evaluation(7, &evaluation(0.5)).unwrap();
    r.version = 9;
    let err = decode::<EvaluationRecord>(&encode(&r).unwrap()).unwrap_err();
    assert!(matches!(
        err,
        StoreError::RecordVersion {
            found: 9,
            expected: 1,
            ..
        }
    ));
    let text = err.to_string();
    assert!(
        text.contains("version 9") && text.contains("version 1"),
        "{text}"
    );
}

#[test]
fn unknown_fields_and_garbage_are_refused() {
    let text = br#"{"version":1,"score":1.0,"ticks":5,"model_version":1,"non_finite_commands":0,"job":1,"extra":2}"#;
    assert!(matches!(
        decode::<EvaluationRecord>(text),
        Err(StoreError::Corrupt { .. })
    ));
    assert!(matches!(
        decode::<EvaluationRecord>(b"not json"),
        Err(StoreError::Corrupt { .. })
    ));
}

#[test]
fn non_finite_values_are_refused_when_built() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            EvaluationRecord::from_evaluation(1, &evaluation(bad)),
            Err(StoreError::Invalid { .. })
        ));
        let spec = JobSpec {
            options: MethodOptions::Chocolate(RacingJobOptions::default()),
            mission: MissionSpec::new(MissionId::Foraging),
            model: ModelParams {
                light_noise: bad,
                ..ModelParams::DESIGN
            },
            budget: 10,
            seed: 1,
        };
        assert!(JobSpecRecord::from_spec(&spec).is_err());
    }
}

#[test]
fn progress_round_trips() {
    let p = Progress {
        budget_used: 12,
        budget: 100,
        iteration: 2,
        step: 3,
        alive: 4,
        best_mean: Some(0.1 + 0.2),
    };
    let r = ProgressRecord::from_progress(&p);
    let back: ProgressRecord = decode(&encode(&r).unwrap()).unwrap();
    assert_eq!(back.to_progress(), p);
}

proptest! {
    #[test]
    fn scores_round_trip_bit_for_bit(bits in any::<u64>(), job in any::<u64>()) {
        let score = f64::from_bits(bits);
        prop_assume!(score.is_finite());
        let r = EvaluationRecord::from_evaluation(job, &evaluation(score)).unwrap();
        let back: EvaluationRecord = decode(&encode(&r).unwrap()).unwrap();
        prop_assert_eq!(back.to_evaluation().score.to_bits(), bits);
        prop_assert_eq!(&back, &r);
    }

    #[test]
    fn job_specs_round_trip_exactly(
        noise in proptest::array::uniform6(0.0f64..1.0),
        scale in 0.5f64..100.0,
        seed in any::<u64>(),
        option in any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ) {
        let spec = JobSpec {
            options: MethodOptions::Chocolate(RacingJobOptions {
                racing: RacingOptions { confidence: option, ..RacingOptions::default() },
            }),
            mission: MissionSpec { arena_scale: scale, ..MissionSpec::new(MissionId::AggregationXor) },
            model: ModelParams {
                wheel_noise_sd: noise[0],
                proximity_noise: noise[1],
                light_noise: noise[2],
                ground_noise: noise[3],
                rab_loss_probability: noise[4],
                rab_range_m: noise[5],
                distortion: sim_core::pseudo_reality::Distortion {
                    proximity_power: noise[0],
                    range_power: noise[1],
                    wheels_power: noise[2],
                    wheels_max_alpha: noise[3],
                },
            },
            budget: 5000,
            seed,
        };
        let r = JobSpecRecord::from_spec(&spec).unwrap();
        let back: JobSpecRecord = serde_json::from_slice(&serde_json::to_vec(&r).unwrap()).unwrap();
        prop_assert_eq!(back.to_spec().unwrap(), spec);
    }
}

#[test]
fn a_score_that_needs_float_roundtrip_reads_back_exactly() {
    // serde_json without its `float_roundtrip` feature reads this one back one ulp off.
    let score = f64::from_bits(7_466_673_694_712_158_480);
    let r = EvaluationRecord::from_evaluation(0, &evaluation(score)).unwrap();
    let back: EvaluationRecord = decode(&encode(&r).unwrap()).unwrap();
    assert_eq!(back.score.to_bits(), score.to_bits());
}
