//! Each sensor model against the reference's tables: proximity reading vs distance (and the
//! ray/report-angle mismatch and contact blindness), light vs distance, angle and occlusion,
//! ground grey levels and noise bounds, range-and-bearing range, bearing, range limit, occlusion
//! and packet-loss rate.

use crate::common::{Open, noiseless, sim, sim_in};
use glam::{DVec2, DVec3};
use sim_core::ModelParams;
use sim_core::arena::Light;
use sim_core::sensors::{light, proximity};
use std::f64::consts::{FRAC_PI_2, PI};

#[test]
fn proximity_reading_matches_the_table() {
    // d (cm) -> reading, derived from 298.701 d^2 - 36.8961 d + 1.08212, clamped.
    let table = [
        (0.0, 1.0),
        (0.5, 0.905),
        (1.0, 0.743),
        (1.5, 0.596),
        (2.0, 0.464),
        (2.5, 0.346),
        (3.0, 0.244),
        (3.5, 0.157),
        (4.0, 0.084),
        (4.5, 0.027),
        (4.8, 0.0),
        (6.0, 0.0),
    ];
    for (cm, r) in table {
        assert!(
            (proximity::reading(cm / 100.0) - r).abs() < 1.5e-3,
            "{cm} cm"
        );
    }
}

#[test]
fn proximity_ray_sees_a_robot_along_its_true_direction_and_reports_the_e_puck_angle() {
    let a0 = proximity::ray_angle(0); // 11.25 degrees
    assert!((a0.to_degrees() - 11.25).abs() < 1e-9);
    for gap_cm in [0.5, 1.0, 2.0, 3.0, 4.0] {
        // Another robot centred on ray 0, its surface `gap_cm` from the ray start.
        let centre = DVec2::from_angle(a0) * (0.036 + gap_cm / 100.0 + 0.035);
        let mut s = sim(
            false,
            &[
                ((0.0, 0.0), 0.0, (0.0, 0.0)),
                ((centre.x, centre.y), 0.0, (0.0, 0.0)),
            ],
        );
        s.step();
        let r = s.controllers()[0].proximity;
        assert!(
            (r[0] - proximity::reading(gap_cm / 100.0)).abs() < 1e-9,
            "{gap_cm} cm: {r:?}"
        );
    }
    // Beyond 0.121 m centre to centre nothing is seen.
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (0.0, 0.0)),
            ((0.125, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.step();
    assert_eq!(s.controllers()[0].proximity, [0.0; 8]);
}

#[test]
fn proximity_is_blind_to_what_it_touches_but_its_neighbours_see_it() {
    // A robot touching (0.65 mm overlap) straight ahead of ray 2 (101.25 degrees).
    let a2 = proximity::ray_angle(2);
    let c = DVec2::from_angle(a2) * 0.06935;
    let mut s = sim(
        false,
        &[((0.0, 0.0), 0.0, (0.0, 0.0)), ((c.x, c.y), 0.0, (0.0, 0.0))],
    );
    s.step();
    let r = s.controllers()[0].proximity;
    assert_eq!(
        r, [0.0; 8],
        "the facing ray starts inside the other robot; the others pass it by"
    );
    // Against a wall at contact (0.6 mm overlap): the facing ray is blind, the rays at +-45 deg hit
    // at about 1.3 cm (reading about 0.62-0.66, as measured in Chipmunk).
    let mut s = sim(
        true,
        &[(
            (0.5 - 0.035 + 0.0006, 0.0),
            -proximity::ray_angle(0),
            (0.0, 0.0),
        )],
    );
    s.step();
    let r = s.controllers()[0].proximity;
    assert_eq!(r[0], 0.0);
    assert!(
        (0.6..0.68).contains(&r[1]) && (0.6..0.68).contains(&r[7]),
        "{r:?}"
    );
}

#[test]
fn proximity_noise_is_uniform_and_clamped() {
    let params = ModelParams {
        proximity_noise: 0.05,
        ..noiseless()
    };
    let mut s = sim_in(Open::new(false), params, &[((0.0, 0.0), 0.0, (0.0, 0.0))]);
    let (mut zeros, mut total, mut max) = (0, 0, 0.0f64);
    for _ in 0..500 {
        s.step();
        for v in s.controllers()[0].proximity {
            total += 1;
            if v == 0.0 {
                zeros += 1;
            }
            max = max.max(v);
        }
    }
    let frac = f64::from(zeros) / f64::from(total);
    assert!(
        (frac - 0.5).abs() < 0.04,
        "half the mass at exactly 0, got {frac}"
    );
    assert!(max <= 0.05 && max > 0.045);
}

fn light_at(position: DVec3, intensity: f64) -> Open {
    Open {
        light: Light {
            position,
            intensity,
        },
        ..Open::new(false)
    }
}

#[test]
fn light_reading_follows_distance_and_angle() {
    for (dist, heading) in [(0.5, 0.0), (1.0, 0.3), (2.0, -1.0)] {
        let mission = light_at(DVec3::new(dist, 0.0, 0.0), 1.0);
        let mut s = sim_in(mission, noiseless(), &[((0.0, 0.0), heading, (0.0, 0.0))]);
        s.step();
        let r = s.controllers()[0].light;
        let g = (-2.0f64 * dist).exp();
        for (k, beta) in sim_core::robot_api::SENSOR_ANGLES.iter().enumerate() {
            let delta = sim_core::geometry::wrap_pi(-heading - beta).abs();
            let expect = if delta < FRAC_PI_2 {
                g * (1.0 - 2.0 * delta / PI)
            } else {
                0.0
            };
            assert!(
                (r[k] - expect).abs() < 1e-12,
                "sensor {k}: {} vs {expect}",
                r[k]
            );
        }
    }
    // Beyond s = 2.5 the light adds nothing; intensity scales the distance.
    let mut s = sim_in(
        light_at(DVec3::new(2.6, 0.0, 0.0), 1.0),
        noiseless(),
        &[((0.0, 0.0), 0.0, (0.0, 0.0))],
    );
    s.step();
    assert_eq!(s.controllers()[0].light, [0.0; 8]);
    assert_eq!(light::base_value(2.6 / 5.0), (-2.0f64 * 0.52).exp());
}

#[test]
fn light_is_occluded_by_robots_low_on_its_path() {
    // A low light: a robot between the sensing robot and the light blocks it.
    let blocked = light_at(DVec3::new(1.0, 0.0, 0.05), 1.0);
    let mut s = sim_in(
        blocked,
        noiseless(),
        &[((0.0, 0.0), 0.0, (0.0, 0.0)), ((0.5, 0.0), 0.0, (0.0, 0.0))],
    );
    s.step();
    assert_eq!(s.controllers()[0].light, [0.0; 8]);
    assert!(s.controllers()[1].light[0] > 0.0);
    // A high light passes over a robot that is far enough away (the ray is above its top there).
    let high = light_at(DVec3::new(1.0, 0.0, 0.75), 1.0);
    let mut s = sim_in(
        high,
        noiseless(),
        &[((0.0, 0.0), 0.0, (0.0, 0.0)), ((0.5, 0.0), 0.0, (0.0, 0.0))],
    );
    s.step();
    assert!(s.controllers()[0].light[0] > 0.0);
    // ... but not over one right in front (0.08 m: the ray is at 0.045 m when it reaches it).
    let high = light_at(DVec3::new(1.0, 0.0, 0.75), 1.0);
    let mut s = sim_in(
        high,
        noiseless(),
        &[
            ((0.0, 0.0), 0.0, (0.0, 0.0)),
            ((0.08, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.step();
    assert_eq!(s.controllers()[0].light, [0.0; 8]);
}

#[test]
fn ground_reads_grey_levels_with_bounded_noise() {
    let floor = Open {
        floor: |p| if p.x > 0.0 { 0.0 } else { 1.0 },
        ..Open::new(false)
    };
    let mut s = sim_in(
        floor,
        noiseless(),
        &[
            ((-0.02, 0.0), 0.0, (0.0, 0.0)),
            ((-0.5, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.step();
    // Robot 0's sensors are 3 cm ahead of its centre, on the black half; robot 1 is on white.
    assert_eq!(s.controllers()[0].ground, [0.0; 3]);
    assert_eq!(s.controllers()[1].ground, [1.0; 3]);
    // Facing the other way, the same robot's sensors are on white.
    let floor = Open {
        floor: |p| if p.x > 0.0 { 0.0 } else { 1.0 },
        ..Open::new(false)
    };
    let mut s = sim_in(floor, noiseless(), &[((0.02, 0.0), PI, (0.0, 0.0))]);
    s.step();
    assert_eq!(s.controllers()[0].ground, [1.0; 3]);
    let floor = Open {
        floor: |p| if p.x > 0.0 { 0.0 } else { 1.0 },
        ..Open::new(false)
    };
    let params = ModelParams {
        ground_noise: 0.05,
        ..noiseless()
    };
    let mut s = sim_in(
        floor,
        params,
        &[
            ((0.1, 0.0), 0.0, (0.0, 0.0)),
            ((-0.5, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    let mut below = 0;
    for _ in 0..1000 {
        s.step();
        for v in s.controllers()[0].ground {
            assert!((0.0..=0.05).contains(&v));
            if v < 0.03 {
                below += 1;
            }
        }
        for v in s.controllers()[1].ground {
            assert!((0.95..=1.0).contains(&v));
        }
    }
    // On black a sample is below RM1.2's 0.03 threshold with probability 0.8.
    let p = f64::from(below) / 3000.0;
    assert!((p - 0.8).abs() < 0.03, "{p}");
    assert!((sim_core::sensors::ground::grey::GRAY50 - 0.498).abs() < 1e-3);
}

#[test]
fn rab_range_is_in_cm_surface_to_surface_and_bearing_in_the_receiver_frame() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), FRAC_PI_2, (0.0, 0.0)),
            ((0.3, 0.4), 0.0, (0.0, 0.0)),
        ],
    );
    s.step();
    let p = s.controllers()[0].packets.clone();
    assert_eq!(p.len(), 1);
    assert_eq!(p[0].sender, 1);
    assert!((p[0].range_cm - 43.0).abs() < 1e-9, "100 * 0.5 - 7");
    let expect = (0.4f64).atan2(0.3) - FRAC_PI_2;
    assert!((p[0].bearing - expect).abs() < 1e-12);
    // Range limit: 0.7 m centre to centre.
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (0.0, 0.0)),
            ((0.699, 0.0), 0.0, (0.0, 0.0)),
            ((-0.701, 0.0), 0.0, (0.0, 0.0)),
        ],
    );
    s.step();
    let p = &s.controllers()[0].packets;
    assert_eq!(p.len(), 1);
    assert!((p[0].range_cm - 62.9).abs() < 1e-9);
}

#[test]
fn rab_is_occluded_by_a_robot_in_between() {
    let mut s = sim(
        false,
        &[
            ((0.0, 0.0), 0.0, (0.0, 0.0)),
            ((0.2, 0.0), 0.0, (0.0, 0.0)),
            ((0.4, 0.01), 0.0, (0.0, 0.0)),
        ],
    );
    s.step();
    let senders: Vec<u32> = s.controllers()[0]
        .packets
        .iter()
        .map(|p| p.sender)
        .collect();
    assert_eq!(senders, vec![1]);
    let senders: Vec<u32> = s.controllers()[1]
        .packets
        .iter()
        .map(|p| p.sender)
        .collect();
    assert_eq!(senders, vec![0, 2]);
}

#[test]
fn rab_loses_85_percent_of_packets() {
    let params = ModelParams {
        rab_loss_probability: 0.85,
        ..noiseless()
    };
    let mut s = sim_in(
        Open::new(false),
        params,
        &[((0.0, 0.0), 0.0, (0.0, 0.0)), ((0.3, 0.0), 0.0, (0.0, 0.0))],
    );
    let mut got = 0;
    let steps = 20_000;
    for _ in 0..steps {
        s.step();
        got += s.controllers()[0].packets.len();
    }
    let rate = got as f64 / f64::from(steps);
    assert!((rate - 0.15).abs() < 0.01, "kept {rate}");
}
