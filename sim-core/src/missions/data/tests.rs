//! Tests of the mission files' score primitives and regions on hand-made positions, with the
//! reference quirks.

use super::terms::{self, Estimate, Sampler};
use super::*;
use crate::missions::{Mission, MissionId, MissionSpec};
use crate::rng::{Rng, Stream};
use crate::world::World;
use glam::DVec2;
use std::f64::consts::PI;

fn circle(x: f64, y: f64, r: f64, boundary: Boundary) -> Region {
    Region::Circle {
        centre: [x, y],
        radius: r,
        boundary,
    }
}

fn at(points: &[(f64, f64)]) -> Vec<DVec2> {
    points.iter().map(|&(x, y)| DVec2::new(x, y)).collect()
}

fn world(points: &[(f64, f64)]) -> World {
    let poses: Vec<(DVec2, f64)> = at(points).into_iter().map(|p| (p, 0.0)).collect();
    World::new(&poses)
}

fn mission(id: MissionId, robots: u32) -> DataMission {
    let def = builtin_def(id).unwrap().unwrap();
    let spec = MissionSpec {
        robots,
        ..MissionSpec::new(id)
    };
    DataMission::new(def, &spec, 5)
}

#[test]
fn boundaries_are_as_declared() {
    let inc = circle(0.0, 0.6, 0.3, Boundary::Included);
    let exc = circle(0.0, 0.6, 0.5, Boundary::Excluded);
    assert!(inc.contains(DVec2::new(0.3, 0.6)));
    assert!(!exc.contains(DVec2::new(0.0, 1.1)));
    assert!(exc.contains(DVec2::new(0.0, 1.0999)));
    let open = Region::Rectangle {
        min: [-0.3, -0.075],
        max: [0.3, 0.075],
        boundary: Boundary::Excluded,
    };
    assert!(!open.contains(DVec2::new(0.3, 0.0)) && open.contains(DVec2::new(0.2999, 0.0)));
    let ring = Region::Annulus {
        centre: [0.6, 0.0],
        inner: 0.26,
        outer: 0.34,
        boundary: Boundary::Included,
    };
    assert!(ring.contains(DVec2::new(0.94, 0.0)) && ring.contains(DVec2::new(0.6, 0.26)));
    assert!(!ring.contains(DVec2::new(0.6, 0.0)) && !ring.contains(DVec2::new(0.95, 0.0)));
    let turned = Region::RotatedRectangle {
        centre: [0.0, 0.0],
        size: [1.0, 0.1],
        angle_deg: 90.0,
        boundary: Boundary::Included,
    };
    assert!(turned.contains(DVec2::new(0.0, 0.45)) && !turned.contains(DVec2::new(0.45, 0.0)));
    let tri = Region::Polygon {
        vertices: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
    };
    assert!(tri.contains(DVec2::new(0.2, 0.2)) && !tri.contains(DVec2::new(0.6, 0.6)));
    assert!((tri.area() - 0.5).abs() < 1e-15);
}

#[test]
fn the_nest_line_is_white_strictly_below_and_delivers_on_it() {
    // FORAGING: the floor is white for y < -0.6, a delivery counts at y <= -0.6.
    let m = mission(MissionId::Foraging, 1);
    assert_eq!(
        m.floor(DVec2::new(0.0, -0.6)),
        crate::sensors::ground::grey::GRAY50
    );
    assert_eq!(m.floor(DVec2::new(0.0, -0.600001)), 1.0);
    let nest = Region::HalfPlane {
        point: [0.0, -0.6],
        normal: [0.0, -1.0],
        boundary: Boundary::Included,
    };
    assert!(nest.contains(DVec2::new(-0.3, -0.6)) && !nest.contains(DVec2::new(0.3, -0.5999)));
}

#[test]
fn counts_and_the_fuller_region() {
    let a = circle(0.55, 0.0, 0.3, Boundary::Included);
    let b = circle(-0.55, 0.0, 0.3, Boundary::Included);
    let pos = at(&[(0.55, 0.0), (0.85, 0.0), (-0.55, 0.1), (0.0, 0.0)]);
    assert_eq!(terms::count_in(&a, &pos), 2);
    assert_eq!(terms::fuller_count(&[a, b], &pos), 2);
    // AGGREGATION-XOR: max(N_left, N_right) / N at the end.
    let m = mission(MissionId::AggregationXor, 4);
    assert_eq!(
        m.score(&world(&[
            (0.55, 0.0),
            (0.85, 0.0),
            (-0.55, 0.1),
            (0.0, 0.0)
        ])),
        0.5
    );
}

#[test]
fn per_step_terms_add_up_every_step() {
    // AAC: robots within <= 0.3 of (0, 0.6), counted after every step.
    let mut m = mission(MissionId::Aac, 3);
    let w = world(&[(0.3, 0.6), (0.0, 0.6), (0.0, -0.6)]);
    for _ in 0..10 {
        m.post_step(&w);
    }
    assert_eq!(m.score(&w), 20.0);
    // SCA: the open shelter rectangle; its edges do not count.
    let mut m = mission(MissionId::Sca, 3);
    let w = world(&[(0.0, 0.0), (0.3, 0.0), (0.25, 0.074)]);
    m.post_step(&w);
    assert_eq!(m.score(&w), 2.0);
}

#[test]
fn deliveries_need_a_load_and_unload_in_the_nest() {
    let sources = [circle(0.75, 0.0, 0.15, Boundary::Included)];
    let nest = Region::HalfPlane {
        point: [0.0, -0.6],
        normal: [0.0, -1.0],
        boundary: Boundary::Included,
    };
    let mut d = terms::Deliveries::new(2);
    d.step(&sources, &nest, &at(&[(0.75, 0.0), (0.0, -0.7)]));
    assert_eq!((d.count, d.carrying.clone()), (0, vec![true, false]));
    d.step(&sources, &nest, &at(&[(0.0, -0.7), (0.0, -0.7)]));
    d.step(&sources, &nest, &at(&[(0.0, -0.7), (0.0, -0.7)]));
    assert_eq!((d.count, d.carrying), (1, vec![false, false]));
}

#[test]
fn distances_to_the_nearest_robot_are_capped() {
    let robots = at(&[(1.0, 0.0), (0.0, 0.5)]);
    assert_eq!(terms::nearest_capped(DVec2::ZERO, &robots, 2.5), 0.5);
    assert_eq!(terms::nearest_capped(DVec2::ZERO, &robots, 0.3), 0.3);
    assert_eq!(terms::nearest_capped(DVec2::ZERO, &[], 0.85), 0.85);
    let square = Sampler::Rectangle {
        min: [-0.9, -0.3],
        max: [-0.3, 0.3],
    };
    let mut rng = Rng::stream(1, Stream::Mission, 0);
    let none = terms::distance_to_nearest(&square, 1000, 0.85, Estimate::Mean, &[], &mut rng);
    assert!((none - 0.85).abs() < 1e-12, "{none}");
    // One robot at the square's centre: the mean distance from a uniform point, about 0.23.
    let one = terms::distance_to_nearest(
        &square,
        1000,
        0.85,
        Estimate::Mean,
        &at(&[(-0.6, 0.0)]),
        &mut rng,
    );
    assert!((one - 0.2296).abs() < 0.01, "{one}");
    // Points of the polar sampler stay in its disc; the circle sampler's on its circle.
    let polar = Sampler::PolarDisc {
        centre: [0.0, 0.0],
        radius: 1.2,
    };
    let ring = Sampler::Circle {
        centre: [0.6, 0.0],
        radius: 0.3,
    };
    let mut inner = 0;
    for _ in 0..10_000 {
        let p = polar.draw(&mut rng);
        assert!(p.length() < 1.2);
        inner += usize::from(p.length() < 0.6);
        assert!(((ring.draw(&mut rng) - DVec2::new(0.6, 0.0)).length() - 0.3).abs() < 1e-12);
    }
    // Not area-uniform: half the points lie within half the radius (a quarter if uniform).
    assert!((inner as f64 / 10_000.0 - 0.5).abs() < 0.02, "{inner}");
}

#[test]
fn cfa_keeps_only_its_last_sample_as_the_reference_does() {
    // 250 - 100 d / 10 000 with d <= 2.5: always in [249.975, 250].
    let m = mission(MissionId::Cfa, 2);
    for layout in [
        [(0.0, 0.0), (0.1, 0.0)],
        [(0.5, 0.5), (-0.5, 0.0)],
        [(1.1, 0.0), (-1.1, 0.0)],
    ] {
        let s = m.score(&world(&layout));
        assert!((249.975..=250.0).contains(&s), "{s}");
    }
    // Both robots on forbidden disks: no eligible robot, d = 2.5.
    assert_eq!(
        m.score(&world(&[(0.5, 0.5), (-0.5, 0.0)])),
        250.0 - 100.0 * (2.5 / 10_000.0)
    );
    // The intended objective averages: a far larger spread.
    let fixed = mission(MissionId::CfaFixed, 2);
    let s = fixed.score(&world(&[(0.0, 0.0), (0.1, 0.0)]));
    assert!((150.0..240.0).contains(&s), "{s}");
}

#[test]
fn the_largest_network_breaks_ties_by_its_first_robot() {
    // Two networks of two: robots 0-3 and 1-2; the one holding robot 0 wins.
    let pos = at(&[(0.0, 0.0), (1.0, 0.0), (1.3, 0.0), (0.34, 0.0)]);
    assert_eq!(terms::largest_network(&pos, 0.35), vec![0, 3]);
    // Links are strict: 0.35 apart is not linked.
    let pos = at(&[(0.0, 0.0), (0.35, 0.0), (0.5, 0.5), (0.5, 0.84)]);
    assert_eq!(terms::largest_network(&pos, 0.35), vec![2, 3]);
    // A chain is one network.
    let pos = at(&[(0.0, 0.0), (0.3, 0.0), (0.6, 0.0), (2.0, 2.0)]);
    assert_eq!(terms::largest_network(&pos, 0.35), vec![0, 1, 2]);
}

#[test]
fn covered_area_is_exact_to_the_integration_error() {
    let r = 0.25;
    let disc = PI * r * r;
    assert!((terms::covered_area(&at(&[(0.0, 0.0)]), r, 1.2) - disc).abs() < 1e-5);
    // Two disks d apart overlap by the lens 2 r^2 acos(d / 2r) - (d / 2) sqrt(4 r^2 - d^2).
    let d = 0.3;
    let lens = 2.0 * r * r * (d / (2.0 * r)).acos() - d / 2.0 * (4.0 * r * r - d * d).sqrt();
    let two = terms::covered_area(&at(&[(0.0, 0.0), (d, 0.0)]), r, 1.2);
    assert!((two - (2.0 * disc - lens)).abs() < 1e-5, "{two}");
    // A disk centred on the 1.2 circle keeps about half its area inside.
    let edge = terms::covered_area(&at(&[(1.2, 0.0)]), r, 1.2);
    assert!((edge / disc - 0.47).abs() < 0.02, "{edge}");
    // LCN scores one robot alone as one disk.
    let m = mission(MissionId::Lcn, 1);
    assert!((m.score(&world(&[(0.0, 0.0)])) - 0.19635).abs() < 1e-5);
}

#[test]
fn spc_is_worst_with_no_robot_on_the_square_or_the_perimeter() {
    let m = mission(MissionId::Spc, 2);
    let s = m.score(&world(&[(0.0, 1.0), (0.0, -1.0)]));
    assert!((s - 20.625).abs() < 1e-12, "{s}");
    // Robots on both: far better (lower).
    let s = m.score(&world(&[(-0.6, 0.0), (0.9, 0.0)]));
    assert!(s < 10.0, "{s}");
}
