//! The Chocolate benchmark missions through the simulator: SCA's shelter walls (robots placed
//! before them, leaving a wall by its nearest face; walls that block motion, light and
//! messages), the floors as the ground sensors read them, and the light of each mission.

use crate::common::{Fixed, noiseless, set_up};
use glam::DVec2;
use sim_core::sensors::ground::grey;
use sim_core::{Mission, MissionId, MissionKind, MissionSpec, Simulation};
use std::f64::consts::FRAC_PI_2;

#[test]
fn a_robot_starting_inside_a_shelter_wall_leaves_by_its_nearest_face() {
    // Centre inside the south wall (y in [-0.125, -0.075]), 1.5 cm from its north face.
    let north = set_up(MissionId::Sca, &[((0.0, -0.09), FRAC_PI_2, (5.0, 5.0))]);
    let mut s = north;
    s.run(30);
    let p = s.world().pos[0];
    assert!(p.y > -0.075 + 0.035, "did not leave northwards: {p}");
    // Driving deeper (south) is blocked: the contact stops it where it started.
    let mut s = set_up(MissionId::Sca, &[((0.0, -0.09), -FRAC_PI_2, (5.0, 5.0))]);
    s.run(30);
    let p = s.world().pos[0];
    assert!((p.y + 0.09).abs() < 0.005, "moved through the wall: {p}");
}

#[test]
fn shelter_walls_stop_robots_from_the_outside() {
    // A robot south of the shelter driving north meets the south wall's south face.
    let mut s = set_up(MissionId::Sca, &[((0.0, -0.3), FRAC_PI_2, (10.0, 10.0))]);
    s.run(50);
    let p = s.world().pos[0];
    assert!(p.y < -0.125 - 0.03 && p.y > -0.125 - 0.036, "{p}");
}

#[test]
fn placement_ignores_the_shelter_and_every_robot_starts_in_the_disc() {
    let spec = MissionSpec::new(MissionId::Sca);
    let mut overlapping = 0;
    for seed in 0..30 {
        let controllers = vec![Fixed::new(sim_core::robot_api::Actuation::STOP); 20];
        let s = Simulation::new(
            MissionKind::new(&spec, seed).unwrap(),
            controllers,
            noiseless(),
            seed,
        )
        .unwrap();
        for p in &s.world().pos {
            assert!(p.length() <= 1.2);
            overlapping += usize::from(s.arena().overlaps_wall(*p) && p.length() < 0.5);
        }
    }
    // About 14 robots in 30 runs in the reference (spec: random walk, seeds 1-30).
    assert!((3..=40).contains(&overlapping), "{overlapping}");
}

#[test]
fn floors_read_as_the_spec_paints_them() {
    let floor = |id: MissionId, x: f64, y: f64| {
        MissionKind::new(&MissionSpec::new(id), 0)
            .unwrap()
            .floor(DVec2::new(x, y))
    };
    assert_eq!(floor(MissionId::Aac, 0.0, 0.6), grey::BLACK);
    assert_eq!(floor(MissionId::Aac, 0.0, -0.6), grey::WHITE);
    assert_eq!(floor(MissionId::Aac, 0.6, 0.0), grey::GRAY50);
    for (x, y) in [(0.5, 0.5), (0.5, -0.5), (-0.5, 0.0)] {
        assert_eq!(floor(MissionId::Cfa, x, y), grey::BLACK);
    }
    assert_eq!(floor(MissionId::Lcn, 0.5, 0.5), grey::GRAY50);
    assert_eq!(floor(MissionId::Sca, 0.0, 0.0), grey::WHITE);
    assert_eq!(floor(MissionId::Sca, 0.0, 0.075), grey::GRAY50);
    assert_eq!(floor(MissionId::Sca, -0.8, -0.1), grey::BLACK);
    assert_eq!(floor(MissionId::Sca, 0.8, -0.1), grey::BLACK);
    // SPC: the square is closed and tested first; the disk's edge is excluded.
    assert_eq!(floor(MissionId::Spc, -0.9, 0.3), grey::WHITE);
    assert_eq!(floor(MissionId::Spc, 0.6, 0.0), grey::BLACK);
    assert_eq!(floor(MissionId::Spc, 0.9, 0.0), grey::GRAY50);
}

#[test]
fn lights_are_those_of_the_reference_scenarios() {
    let light = |id: MissionId| {
        MissionKind::new(&MissionSpec::new(id), 0)
            .unwrap()
            .arena()
            .light
    };
    for id in [MissionId::Aac, MissionId::Cfa] {
        assert_eq!(light(id).position.to_array(), [0.0, -1.5, 0.4]);
        assert_eq!(light(id).intensity, 3.0);
    }
    for id in [MissionId::Lcn, MissionId::Sca] {
        assert_eq!(light(id).position.to_array(), [0.0, 1.5, 0.4]);
        assert_eq!(light(id).intensity, 2.0);
    }
    assert_eq!(light(MissionId::Spc).intensity, 0.0);
    for id in [
        MissionId::Aac,
        MissionId::Cfa,
        MissionId::Lcn,
        MissionId::Sca,
        MissionId::Spc,
    ] {
        assert_eq!(MissionSpec::new(id).ticks, 1200);
    }
}
