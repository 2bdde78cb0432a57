//! The contact behaviours of ARGoS's dynamics2d engine and the
//! free kinematics of section 1, reproduced by the physics step.

use crate::common::{Fixed, Open, sim};
use glam::DVec2;
use sim_core::Simulation;

fn speed_cm_s(s: &Simulation<Open, Fixed>, i: usize) -> f64 {
    s.world().vel[i].length() * 100.0
}

#[test]
fn free_robot_follows_tick_level_euler_with_the_start_up_lag() {
    let mut s = sim(false, &[((0.0, 0.0), 0.0, (12.0, 12.0))]);
    s.step();
    // From rest the first step covers 0.945 cm (the motor's 1.5 N limit and Chipmunk's order).
    assert!(
        (s.world().pos[0].x * 100.0 - 0.945).abs() < 0.005,
        "{}",
        s.world().pos[0].x
    );
    s.step();
    assert!((s.world().pos[0].x * 100.0 - 2.145).abs() < 0.005);

    let mut s = sim(false, &[((0.0, 0.0), 0.0, (-12.0, 12.0))]);
    s.step();
    assert!(
        (s.world().heading[0] - 0.408).abs() < 0.002,
        "{}",
        s.world().heading[0]
    );

    let mut s = sim(false, &[((0.0, 0.0), 0.0, (6.0, 12.0))]);
    s.run(50);
    let p = s.world().pos[0] * 100.0;
    // Chipmunk: (-4.66, 1.88) cm, heading 5.649 rad (= -0.634).
    assert!((p - DVec2::new(-4.66, 1.88)).length() < 0.4, "{p}");
    let h = s.world().heading[0].rem_euclid(std::f64::consts::TAU);
    assert!((h - 5.649).abs() < 0.02, "{h}");
}

#[test]
fn robot_driving_into_a_wall_stops_with_a_tiny_overlap() {
    let mut s = sim(true, &[((0.3, 0.0), 0.0, (12.0, 12.0))]);
    s.run(40);
    let x = s.world().pos[0].x;
    let overlap = x + 0.035 - 0.5;
    assert!(overlap > 0.0 && overlap < 0.0013, "overlap {overlap}");
    assert!(speed_cm_s(&s, 0) < 0.01);
    s.run(100);
    assert!(
        (s.world().pos[0].x - x).abs() < 1e-6,
        "it never creeps through"
    );
}

#[test]
fn robot_meeting_a_wall_at_an_angle_slides_along_it() {
    // phi = angle between heading and the wall normal; measured tangential speeds in cm/s.
    for (phi_deg, expect) in [
        (10.0, 1.26),
        (30.0, 5.27),
        (45.0, 7.89),
        (50.0, 8.65),
        (70.0, 10.99),
    ] {
        let phi = f64::to_radians(phi_deg);
        let mut s = sim(true, &[((0.44, 0.0), phi, (12.0, 12.0))]);
        s.run(30);
        assert!(s.world().pos[0].x + 0.035 > 0.5, "touching the wall");
        let y0 = s.world().pos[0].y;
        // Rotation is not blocked, but here the commanded rotation is 0: the heading stays.
        assert!((s.world().heading[0] - phi).abs() < 0.05);
        s.run(10);
        let v = (s.world().pos[0].y - y0) * 100.0;
        eprintln!("phi {phi_deg}: {v:.2} cm/s, ARGoS {expect}");
        assert!(
            (v - expect).abs() < 0.05,
            "phi {phi_deg}: {v} cm/s, ARGoS {expect}"
        );
    }
}

#[test]
fn head_on_pair_stops() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (12.0, 12.0)),
            ((0.2, 0.0), std::f64::consts::PI, (12.0, 12.0)),
        ],
    );
    s.run(30);
    let d = (s.world().pos[1] - s.world().pos[0]).length();
    // Closing at 24 cm/s, the overlap made in the sub-step before contact stays (slop 0.1 m).
    assert!(d < 0.07 && d > 0.07 - 0.0025, "{d}");
    assert!(speed_cm_s(&s, 0) < 0.01 && speed_cm_s(&s, 1) < 0.01);
}

#[test]
fn full_speed_robot_pushes_a_stopped_one_at_half_speed() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (12.0, 12.0)),
            ((0.2, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.run(40);
    for i in 0..2 {
        let v = speed_cm_s(&s, i);
        assert!(
            (v - 6.0).abs() < 0.3,
            "robot {i} moves at {v} cm/s, ARGoS about 6"
        );
    }
    let x = s.world().pos[1].x;
    s.run(20);
    assert!(
        ((s.world().pos[1].x - x) * 100.0 / 2.0 - 6.0).abs() < 0.3,
        "indefinitely"
    );
}

#[test]
fn pushing_a_slower_robot_gives_the_momentum_average() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (12.0, 12.0)),
            ((0.2, 0.0), 0.0, (6.0, 6.0)),
        ],
    );
    s.run(60);
    for i in 0..2 {
        assert!(
            (speed_cm_s(&s, i) - 9.0).abs() < 0.3,
            "{}",
            speed_cm_s(&s, i)
        );
    }
}

#[test]
fn a_robot_starting_in_contact_cannot_push() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (12.0, 12.0)),
            ((0.0699, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.run(20);
    assert!(
        s.world().pos[1].x - 0.0699 < 0.002,
        "{}",
        s.world().pos[1].x
    );
}

#[test]
fn a_chain_of_three_stops() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (12.0, 12.0)),
            ((0.2, 0.0), 0.0, (0.0, 0.0)),
            ((0.2705, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.run(60);
    for i in 0..3 {
        assert!(speed_cm_s(&s, i) < 0.3, "robot {i}: {}", speed_cm_s(&s, i));
    }
}

#[test]
fn rotation_is_never_blocked_by_a_contact() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (-12.0, 12.0)),
            ((0.0699, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.run(10);
    let turned = s.world().heading[0];
    let free = {
        let mut f = sim(false, &[((0.0, 0.0), 0.0, (-12.0, 12.0))]);
        f.run(10);
        f.world().heading[0]
    };
    assert!((turned - free).abs() < 0.02, "{turned} vs {free}");
    assert!((s.world().pos[1] - DVec2::new(0.0699, 0.0)).length() < 0.001);
}

#[test]
fn robots_never_pass_through_walls_or_each_other() {
    // Ten robots driving in circles in a closed box for a minute.
    let mut robots = Vec::new();
    for k in 0..10 {
        robots.push((
            (0.1 * f64::from(k) - 0.45, 0.05 * f64::from(k % 3)),
            f64::from(k),
            (12.0, 8.0 + f64::from(k)),
        ));
    }
    let mut s = sim(true, &robots);
    for _ in 0..600 {
        s.step();
        let w = s.world();
        for i in 0..w.len() {
            assert!(w.pos[i].x + 0.035 - 0.5 < 0.0015, "wall overlap");
            for j in i + 1..w.len() {
                assert!(
                    (w.pos[i] - w.pos[j]).length() > 0.07 - 0.003,
                    "robots {i} and {j} overlap"
                );
            }
        }
    }
}
