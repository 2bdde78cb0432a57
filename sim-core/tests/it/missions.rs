//! AGGREGATION-XOR and FORAGING on hand-made situations: scoring (disk shares, deliveries per
//! trip), floor colours and light as the robots sense them, and the mission registry and option
//! checks.

use crate::common::{Placed, set_up};
use glam::DVec2;
use sim_core::robot_api::SENSOR_ANGLES;
use sim_core::sensors::ground::grey;
use sim_core::{EvalError, MissionId, MissionSpec};
use std::f64::consts::{FRAC_PI_2, PI};

/// Robots standing still at the given positions, all heading along +x.
fn standing(at: &[(f64, f64)]) -> Vec<Placed> {
    at.iter().map(|&p| (p, 0.0, (0.0, 0.0))).collect()
}

fn aggregation_score(at: &[(f64, f64)]) -> f64 {
    let mut s = set_up(MissionId::AggregationXor, &standing(at));
    let before = s.score();
    s.step();
    assert_eq!(
        s.score(),
        before,
        "standing robots must not change the score"
    );
    before
}

#[test]
fn aggregation_scores_the_larger_disk_share() {
    // Two on the right disk (one exactly on its rim), one on the left, two elsewhere.
    let five = [
        (0.55, 0.0),
        (0.55, 0.3),
        (-0.55, 0.1),
        (0.0, 0.0),
        (0.0, 0.8),
    ];
    assert_eq!(aggregation_score(&five), 2.0 / 5.0);
    // The larger side wins whichever it is: three left, one right.
    let four = [(-0.55, 0.0), (-0.45, 0.1), (-0.65, -0.1), (0.55, 0.0)];
    assert_eq!(aggregation_score(&four), 3.0 / 4.0);
    // A tie counts one side only (max, not sum).
    let tie = [(-0.55, 0.0), (-0.45, 0.1), (0.55, 0.0), (0.65, 0.1)];
    assert_eq!(aggregation_score(&tie), 2.0 / 4.0);
    // All on one disk.
    assert_eq!(aggregation_score(&[(0.55, 0.0), (0.65, 0.0)]), 1.0);
    // Nobody on a disk.
    assert_eq!(
        aggregation_score(&[(0.0, 0.0), (0.0, 0.5), (0.0, -0.5)]),
        0.0
    );
}

#[test]
fn aggregation_disk_boundary_is_inclusive_and_counts_the_centre_only() {
    // Exactly on the rim (0.3 m from the centre, computed exactly): counted.
    assert_eq!(aggregation_score(&[(0.55, 0.3)]), 1.0);
    assert_eq!(aggregation_score(&[(-0.55, -0.3)]), 1.0);
    // Just outside the rim: the body overlaps the disk but the centre is out, not counted.
    assert_eq!(aggregation_score(&[(0.55, 0.3001)]), 0.0);
    assert_eq!(aggregation_score(&[(0.55 - 0.31, 0.0)]), 0.0);
    // Half-way between the disks, and at the arena centre: not counted.
    assert_eq!(aggregation_score(&[(0.0, 0.0)]), 0.0);
}

#[test]
fn aggregation_score_follows_a_robot_driving_onto_a_disk() {
    // From the centre at 10 cm/s towards the right disk, whose rim is 0.25 m away.
    let mut s = set_up(
        MissionId::AggregationXor,
        &[((0.0, 0.0), 0.0, (10.0, 10.0))],
    );
    let mut entered = None;
    for t in 0..60 {
        s.step();
        let inside = (s.world().pos[0] - DVec2::new(0.55, 0.0)).length() <= 0.3;
        assert_eq!(s.score(), if inside { 1.0 } else { 0.0 }, "tick {t}");
        if inside && entered.is_none() {
            entered = Some(t);
        }
    }
    // 0.25 m at 0.1 m/s takes about 2.5 s (25 steps).
    let t = entered.expect("the robot reached the disk");
    assert!((24..=27).contains(&t), "entered at tick {t}");
}

#[test]
fn aggregation_floor_is_black_on_the_disks_and_gray_elsewhere() {
    let robots = [
        // On the right disk, on the left disk.
        ((0.55, 0.0), 0.0, (0.0, 0.0)),
        ((-0.55, 0.0), PI, (0.0, 0.0)),
        // Centre 1 cm outside the left disk's rim, facing it: the sensors, 3 cm ahead, are on it.
        ((-0.55 + 0.31, 0.0), PI, (0.0, 0.0)),
        // Centre inside the rim, facing out: the sensors are off the disk.
        ((0.55, 0.29), FRAC_PI_2, (0.0, 0.0)),
        // Elsewhere.
        ((0.0, 0.0), 0.0, (0.0, 0.0)),
        ((0.0, -0.9), 1.0, (0.0, 0.0)),
    ];
    let mut s = set_up(MissionId::AggregationXor, &robots);
    s.step();
    let ground: Vec<[f64; 3]> = s.controllers().iter().map(|c| c.ground).collect();
    let black = [grey::BLACK; 3];
    let gray = [grey::GRAY50; 3];
    assert_eq!(ground, vec![black, black, black, gray, gray, gray]);
    // The robot whose sensors are on the disk is not counted; the one reading gray is.
    assert_eq!(s.score(), 2.0 / 6.0);
    assert_eq!(grey::GRAY50, 127.0 / 255.0);
}

#[test]
fn aggregation_light_is_off() {
    // Every heading, including facing the (switched-off) light below the arena.
    let robots: Vec<Placed> = (0..8)
        .map(|k| {
            let a = f64::from(k) * PI / 4.0;
            ((0.5 * a.cos(), 0.5 * a.sin()), -FRAC_PI_2 + a, (0.0, 0.0))
        })
        .collect();
    let mut s = set_up(MissionId::AggregationXor, &robots);
    assert_eq!(s.arena().light.intensity, 0.0);
    s.run(3);
    for (i, c) in s.controllers().iter().enumerate() {
        assert_eq!(c.light, [0.0; 8], "robot {i}");
    }
}

/// Runs a lone robot in FORAGING from `start` heading `heading` at 10 cm/s for `ticks` steps;
/// returns the deliveries and the final position.
fn forage(start: (f64, f64), heading: f64, ticks: u32) -> (f64, DVec2) {
    let mut s = set_up(MissionId::Foraging, &[(start, heading, (10.0, 10.0))]);
    s.run(ticks);
    (s.score(), s.world().pos[0])
}

#[test]
fn foraging_counts_one_delivery_per_trip_from_a_source_to_the_nest() {
    // From the right source's centre straight down into the nest (0.6 m at 10 cm/s).
    let mut s = set_up(
        MissionId::Foraging,
        &[((0.75, 0.0), -FRAC_PI_2, (10.0, 10.0))],
    );
    let mut delivered_at = None;
    for t in 0..120 {
        s.step();
        let y = s.world().pos[0].y;
        if y <= -0.6 && delivered_at.is_none() {
            delivered_at = Some(t);
        }
        let expected = if delivered_at.is_some() { 1.0 } else { 0.0 };
        assert_eq!(s.score(), expected, "tick {t}, y = {y}");
    }
    let t = delivered_at.expect("the robot reached the nest");
    assert!((58..=62).contains(&t), "delivered at tick {t}");
    // Staying in the nest (here against the wall) delivers nothing more.
    assert!(s.world().pos[0].y < -0.6);
    s.run(50);
    assert_eq!(s.score(), 1.0);

    // Second trip: back onto a source (the left one this time), then down into the nest again.
    s.set_poses(&[(DVec2::new(-0.75, 0.0), -FRAC_PI_2)]);
    s.run(30);
    assert_eq!(s.score(), 1.0, "loaded but not yet home");
    s.run(60);
    assert_eq!(s.score(), 2.0);
}

#[test]
fn foraging_needs_the_centre_inside_a_source() {
    // Straight into the nest from the arena centre: nothing.
    let (score, p) = forage((0.0, 0.0), -FRAC_PI_2, 90);
    assert!(p.y < -0.6, "{p}");
    assert_eq!(score, 0.0);
    // Centre 1 cm outside the right source's rim (the body overlaps it): nothing.
    let (score, p) = forage((0.75 - 0.16, 0.0), -FRAC_PI_2, 90);
    assert!(p.y < -0.6, "{p}");
    assert_eq!(score, 0.0);
    // Centre 1 cm inside the left source's rim: one.
    let (score, p) = forage((-0.75 + 0.14, 0.0), -FRAC_PI_2, 90);
    assert!(p.y < -0.6, "{p}");
    assert_eq!(score, 1.0);
    // Loaded but driving away from the nest: nothing.
    let (score, p) = forage((0.75, 0.0), FRAC_PI_2, 60);
    assert!(p.y > 0.5, "{p}");
    assert_eq!(score, 0.0);
}

#[test]
fn foraging_adds_up_the_deliveries_of_all_robots() {
    let robots = [
        ((0.75, 0.0), -FRAC_PI_2, (10.0, 10.0)),
        ((-0.75, 0.0), -FRAC_PI_2, (10.0, 10.0)),
        // Reaches the nest without a load.
        ((0.0, 0.0), -FRAC_PI_2, (10.0, 10.0)),
        // Loaded, never reaches the nest.
        ((0.75, 0.1), FRAC_PI_2, (0.0, 0.0)),
    ];
    let mut s = set_up(MissionId::Foraging, &robots);
    s.run(90);
    assert_eq!(s.score(), 2.0);
}

#[test]
fn foraging_floor_is_white_in_the_nest_black_on_the_sources_gray_elsewhere() {
    let robots = [
        // On each source.
        ((0.75, 0.0), 0.0, (0.0, 0.0)),
        ((-0.75, 0.0), PI, (0.0, 0.0)),
        // In the nest.
        ((0.0, -0.8), 0.0, (0.0, 0.0)),
        // Centre 2 cm above the nest, facing it: the sensors, 3 cm ahead, are in it.
        ((0.3, -0.58), -FRAC_PI_2, (0.0, 0.0)),
        // Elsewhere, including on the aggregation disk positions.
        ((0.0, 0.0), 0.0, (0.0, 0.0)),
        ((0.55, 0.4), 0.0, (0.0, 0.0)),
        ((-0.3, -0.5), FRAC_PI_2, (0.0, 0.0)),
    ];
    let mut s = set_up(MissionId::Foraging, &robots);
    s.step();
    let ground: Vec<[f64; 3]> = s.controllers().iter().map(|c| c.ground).collect();
    let (b, w, g) = ([grey::BLACK; 3], [grey::WHITE; 3], [grey::GRAY50; 3]);
    assert_eq!(ground, vec![b, b, w, w, g, g, g]);
    // Only the robot whose centre is in the nest could deliver; it carries nothing.
    assert_eq!(s.score(), 0.0);
}

#[test]
fn foraging_light_shines_from_behind_the_nest() {
    let facing = |heading: f64| {
        let mut s = set_up(MissionId::Foraging, &[((0.0, 0.0), heading, (0.0, 0.0))]);
        s.step();
        s.controllers()[0].light
    };
    let l = set_up(MissionId::Foraging, &standing(&[(0.0, 0.0)]))
        .arena()
        .light;
    assert_eq!(l.position.to_array(), [0.0, -1.25, 0.75]);
    assert_eq!(l.intensity, 5.0);
    // Facing the light (-y): each sensor reads exp(-2 d / 5) (1 - 2 delta / pi), delta its angle
    // from the light direction, 0 beyond 90 degrees; the front pair (+-17 degrees) reads ~0.453.
    let r = facing(-FRAC_PI_2);
    let d = (1.25f64 * 1.25 + 0.75 * 0.75).sqrt();
    for (k, a) in SENSOR_ANGLES.iter().enumerate() {
        let delta = a.min(2.0 * PI - a);
        let expected = (-2.0 * d / 5.0).exp() * (1.0 - delta / FRAC_PI_2).max(0.0);
        assert!((r[k] - expected).abs() < 1e-9, "sensor {k}: {r:?}");
    }
    assert!(
        (r[0] - 0.4527).abs() < 1e-3 && (r[7] - 0.4527).abs() < 1e-3,
        "{r:?}"
    );
    assert!(r[1] > 0.2 && r[6] > 0.2 && r[1] < r[0], "{r:?}");
    assert_eq!([r[2], r[3], r[4], r[5]], [0.0; 4], "{r:?}");
    // Facing away: only the rear sensors see it.
    let r = facing(FRAC_PI_2);
    assert!(r[3] > 0.35 && r[4] > 0.35, "{r:?}");
    assert_eq!([r[0], r[1], r[6], r[7]], [0.0; 4], "{r:?}");
}

#[test]
fn mission_names_round_trip_and_errors_list_the_allowed_names() {
    assert_eq!(
        MissionId::from_name("aggregation-xor"),
        Ok(MissionId::AggregationXor)
    );
    assert_eq!(MissionId::from_name("foraging"), Ok(MissionId::Foraging));
    for m in sim_core::MISSIONS {
        assert_eq!(MissionId::from_name(m.name), Ok(m.id));
        assert_eq!(m.id.name(), m.name);
    }
    for bad in ["aggregation", "Foraging", "", "foraging "] {
        let e = MissionId::from_name(bad).unwrap_err();
        assert!(e.contains(&format!("`{bad}`")), "{e}");
        assert!(
            e.contains("aggregation-xor") && e.contains("foraging"),
            "{e}"
        );
    }
}

#[test]
fn mission_options_are_validated() {
    let ok = MissionSpec::new(MissionId::Foraging);
    assert_eq!(ok.validate(), Ok(()));
    assert_eq!((ok.robots, ok.ticks, ok.arena_scale), (20, 1800, 1.0));
    let one = MissionSpec {
        robots: 1,
        ticks: 1,
        ..ok
    };
    assert_eq!(one.validate(), Ok(()));

    let e = MissionSpec { robots: 0, ..ok }.validate().unwrap_err();
    assert!(e.contains("robots"), "{e}");
    let e = MissionSpec {
        robots: 10_001,
        ..ok
    }
    .validate()
    .unwrap_err();
    assert!(e.contains("robots"), "{e}");
    let e = MissionSpec { ticks: 0, ..ok }.validate().unwrap_err();
    assert!(e.contains("duration"), "{e}");
    for scale in [0.0, 0.1, -1.0, 1e3, f64::NAN, f64::INFINITY] {
        let e = MissionSpec {
            arena_scale: scale,
            ..ok
        }
        .validate()
        .unwrap_err();
        assert!(e.contains("arena_scale"), "{scale}: {e}");
    }
    // evaluate() refuses them too, before simulating anything.
    let key = sim_core::EvalKey {
        control: sim_core::ControlSoftware::Fsm(
            sim_core::controllers::pfsm::parse_config("--nstates 1 --s0 1 --n0 0").unwrap(),
        ),
        mission: MissionSpec { robots: 0, ..ok },
        model: sim_core::ModelParams::DESIGN,
        seed: 1,
    };
    assert!(matches!(
        sim_core::evaluate(&key),
        Err(EvalError::Mission(_))
    ));
}
