//! The pseudo-reality ensemble: a family of assessment models around the design model, so that a
//! study can tell which of its findings hold for one invented pseudo-reality only.
//!
//! A member is a [`ModelParams`] whose ten fields are drawn independently and uniformly from the
//! ranges below ([`RANGES`]), each value rounded to 4 decimals so that `results.json` shows it as
//! used. Every noise, loss and range interval holds the design model's value, and every interval
//! holds the value of the single pseudo-reality ([`ModelParams::PSEUDO_REALITY`]), so the family
//! spreads the gap around the choices that pseudo-reality makes:
//!
//! - `wheel_noise_sd` U(0.05, 0.25): from the design model's 0.05 to five times it; IRIDIA's
//!   pseudo-reality (0.15) is the middle.
//! - `proximity_noise` and `ground_noise` U(0.05, 0.15): from the design model's 0.05 to three
//!   times it.
//! - `light_noise` U(0.05, 0.9): from the design model's 0.05 to IRIDIA's pseudo-reality's 0.9.
//! - `rab_loss_probability` U(0.85, 0.95): from the design model's 0.85; IRIDIA's pseudo-reality
//!   (0.90) is the middle.
//! - `rab_range_m` U(0.6, 0.8): 0.1 m either side of the design model's 0.7 (the reference's
//!   module training used 0.6).
//! - `proximity_power`, `range_power`, `wheels_power` U(0.5, 2): alpha = u^power has mean
//!   1 / (1 + power), so from 2/3 (strong) to 1/3 (mild); the single pseudo-reality's 1 gives 1/2.
//! - `wheels_max_alpha` U(0, 0.8): from no wheel distortion to a strong one; the single
//!   pseudo-reality's 0.5 is inside.
//!
//! Member `k` (from 0) of a study of seed `S` is drawn from its own seed,
//! [`crate::seeds::ensemble_member_seed`]`(S, k)`, so it does not depend on the number of members.

use crate::seeds;
use serde::{Deserialize, Serialize};
use sim_core::ModelParams;
use sim_core::pseudo_reality::Distortion;

/// The largest number of members a study may ask for.
pub const MAX_MEMBERS: u32 = 100;

/// The range one field of a member is drawn from, uniformly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// The field of [`ModelParams`] (or of its distortion).
    pub field: &'static str,
    /// Lowest value.
    pub low: f64,
    /// Highest value.
    pub high: f64,
}

const fn range(field: &'static str, low: f64, high: f64) -> Range {
    Range { field, low, high }
}

/// The ranges of the ten fields, in the order they are drawn (that of [`values`]); the module
/// docs say why each range is what it is.
pub const RANGES: [Range; 10] = [
    range("wheel_noise_sd", 0.05, 0.25),
    range("proximity_noise", 0.05, 0.15),
    range("light_noise", 0.05, 0.9),
    range("ground_noise", 0.05, 0.15),
    range("rab_loss_probability", 0.85, 0.95),
    range("rab_range_m", 0.6, 0.8),
    range("proximity_power", 0.5, 2.0),
    range("range_power", 0.5, 2.0),
    range("wheels_power", 0.5, 2.0),
    range("wheels_max_alpha", 0.0, 0.8),
];

/// One member of a study's ensemble, as `results.json` records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// Its index, from 0.
    pub member: u32,
    /// The seed its parameters were drawn from.
    pub seed: u64,
    /// The model it assesses in.
    pub model: ModelParams,
}

/// The ten drawn fields of `model`, in the order of [`RANGES`].
pub fn values(model: &ModelParams) -> [f64; 10] {
    let d = &model.distortion;
    [
        model.wheel_noise_sd,
        model.proximity_noise,
        model.light_noise,
        model.ground_noise,
        model.rab_loss_probability,
        model.rab_range_m,
        d.proximity_power,
        d.range_power,
        d.wheels_power,
        d.wheels_max_alpha,
    ]
}

/// Rounds to 4 decimals (every range's ends are multiples of 0.0001, so a value stays inside).
fn round4(x: f64) -> f64 {
    (x * 10_000.0).round() / 10_000.0
}

/// The member drawn from `member_seed`: one uniform draw per field, in the order of [`RANGES`].
pub fn draw(member_seed: u64) -> ModelParams {
    let mut rng = seeds::ensemble_member_rng(member_seed);
    let v = RANGES.map(|r| round4(r.low + (r.high - r.low) * rng.uniform()));
    ModelParams {
        wheel_noise_sd: v[0],
        proximity_noise: v[1],
        light_noise: v[2],
        ground_noise: v[3],
        rab_loss_probability: v[4],
        rab_range_m: v[5],
        distortion: Distortion {
            proximity_power: v[6],
            range_power: v[7],
            wheels_power: v[8],
            wheels_max_alpha: v[9],
        },
    }
}

/// The first `count` members of the ensemble of a study of seed `study_seed`.
pub fn members(study_seed: u64, count: u32) -> Vec<Member> {
    (0..count)
        .map(|member| {
            let seed = seeds::ensemble_member_seed(study_seed, member);
            Member {
                member,
                seed,
                model: draw(seed),
            }
        })
        .collect()
}

/// Checks that every drawn field of `model` lies in its range; the error names the field.
pub fn check_ranges(model: &ModelParams) -> Result<(), String> {
    for (r, v) in RANGES.iter().zip(values(model)) {
        if !(r.low..=r.high).contains(&v) {
            return Err(format!(
                "{} = {v} is outside [{}, {}]",
                r.field, r.low, r.high
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn any_seed_gives_a_valid_member_inside_the_ranges(seed in any::<u64>()) {
            let model = draw(seed);
            prop_assert_eq!(model.validate(), Ok(()));
            prop_assert_eq!(check_ranges(&model), Ok(()));
            prop_assert_eq!(draw(seed), model);
        }

        #[test]
        fn members_are_deterministic_and_prefixes(study in any::<u64>(), count in 1u32..6) {
            let a = members(study, count);
            prop_assert_eq!(&a, &members(study, count));
            prop_assert_eq!(&a[..count as usize - 1], &members(study, count - 1)[..]);
        }
    }

    #[test]
    fn the_single_pseudo_reality_lies_inside_the_ranges() {
        assert_eq!(check_ranges(&ModelParams::PSEUDO_REALITY), Ok(()));
        let design = values(&ModelParams::DESIGN);
        for (r, v) in RANGES.iter().zip(design).take(6) {
            assert!((r.low..=r.high).contains(&v), "{} = {v}", r.field);
        }
    }

    #[test]
    fn members_differ_and_keep_their_values() {
        let m = members(1, 3);
        assert_ne!(m[0].model, m[1].model);
        assert_ne!(m[1].model, m[2].model);
        assert_eq!(m[2].seed, seeds::ensemble_member_seed(1, 2));
        for member in &m {
            for v in values(&member.model) {
                assert_eq!(v, round4(v), "{v} has 4 decimals at most");
            }
        }
    }

    #[test]
    fn a_field_outside_its_range_is_named() {
        let mut model = draw(3);
        model.rab_range_m = 0.9;
        let e = check_ranges(&model).unwrap_err();
        assert!(e.contains("rab_range_m"), "{e}");
    }
}
