//! The six Arlequin module-training missions on hand-made trajectories: each objective against a
//! hand computation, their arena (gray floor, light on only for (anti-)phototaxis), the registry
//! entries, and EvoStick networks running in them.

use crate::common::{Fixed, Placed, noiseless, placed};
use glam::DVec2;
use sim_core::arena::DODECAGON_APOTHEM_M;
use sim_core::controllers::neural::network::N_WEIGHTS;
use sim_core::controllers::neural::{Network, NeuralController};
use sim_core::missions::{GRID_CELLS, Mission, TRAINING_LIGHT_POSITION_M};
use sim_core::sensors::ground::grey;
use sim_core::{MissionId, MissionKind, MissionSpec, Simulation};
use std::f64::consts::FRAC_PI_2;

const TRAINING: [MissionId; 6] = [
    MissionId::Exploration,
    MissionId::Stop,
    MissionId::Phototaxis,
    MissionId::AntiPhototaxis,
    MissionId::Attraction,
    MissionId::Repulsion,
];

/// A noiseless run of `id` with the robots placed by hand. Each robot's fixed wheel speeds start
/// acting at the second step (the first step's physics runs the initial stopped command), so the
/// loop functions see every robot at its start pose after the first step.
fn set_up(id: MissionId, robots: &[Placed]) -> Simulation<MissionKind, Fixed> {
    let spec = MissionSpec {
        robots: robots.len() as u32,
        ..MissionSpec::new(id)
    };
    placed(
        MissionKind::new(&spec, 3).unwrap(),
        noiseless(),
        robots,
        3,
        false,
    )
}

/// Robots standing still at the given positions.
fn standing(at: &[(f64, f64)]) -> Vec<Placed> {
    at.iter().map(|&p| (p, 0.0, (0.0, 0.0))).collect()
}

/// The score of robots standing at `at` for `steps` steps (checking they do not move).
fn standing_score(id: MissionId, at: &[(f64, f64)], steps: u32) -> f64 {
    let mut s = set_up(id, &standing(at));
    s.run(steps);
    for (p, q) in s.world().pos.iter().zip(at) {
        assert_eq!(*p, DVec2::new(q.0, q.1), "standing robots stay put");
    }
    s.score()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + b.abs())
}

#[test]
fn stopped_robots_score_zero_in_stop_and_one_cell_each_in_exploration() {
    let at = [(0.03, 0.03), (0.5, 0.2), (-0.3, -0.7), (0.11, 0.03)];
    assert_eq!(standing_score(MissionId::Stop, &at, 30), 0.0);
    // The first and last robots share a cell but each has its own visited set.
    assert_eq!(standing_score(MissionId::Exploration, &at, 30), 4.0);
    assert_eq!(standing_score(MissionId::Exploration, &at[..1], 1), 1.0);
    // Nothing is counted before the first step.
    let s = set_up(MissionId::Exploration, &standing(&at));
    assert_eq!(s.score(), 0.0);
}

#[test]
fn stop_costs_the_distance_driven_in_cm() {
    // One robot drives straight along +x at 10 cm/s, one stands.
    let robots = [
        ((-0.6, 0.3), 0.0, (10.0, 10.0)),
        ((0.0, -0.5), 0.0, (0.0, 0.0)),
    ];
    let mut s = set_up(MissionId::Stop, &robots);
    s.run(40);
    let driven = s.world().pos[0] - DVec2::new(-0.6, 0.3);
    assert!(driven.y.abs() < 1e-9 && driven.x > 0.3, "{driven}");
    // A straight path: the summed step lengths are the end-to-end distance.
    assert!(close(s.score(), -100.0 * driven.length()), "{}", s.score());
    // 39 steps of motion at up to 1 cm per step.
    assert!((-39.0..-30.0).contains(&s.score()), "{}", s.score());
}

#[test]
fn a_robot_driving_straight_visits_the_cells_it_crosses() {
    let h = DODECAGON_APOTHEM_M;
    let cell = 2.0 * h / GRID_CELLS as f64;
    let column = |x: f64| ((x + h) / cell).floor() as i64;
    // Along +x on the row of y = 0.05, from x = -0.75 (column 3) at 12 cm/s for 10 s.
    let start = (-0.75, 0.05);
    let mut s = set_up(MissionId::Exploration, &[(start, 0.0, (12.0, 12.0))]);
    let mut columns = vec![column(start.0)];
    for _ in 0..100 {
        s.step();
        let p = s.world().pos[0];
        assert!((p.y - 0.05).abs() < 1e-9);
        if *columns.last().unwrap() != column(p.x) {
            columns.push(column(p.x));
        }
    }
    let end = s.world().pos[0].x;
    assert!((0.3..0.45).contains(&end), "{end}");
    // Consecutive columns from 3 to that of the end point, each counted once.
    let expected = column(end) - column(start.0) + 1;
    assert_eq!(columns.len() as i64, expected);
    assert_eq!(column(start.0), 3);
    assert_eq!(s.score(), expected as f64);
    assert!((10.0..=11.0).contains(&s.score()), "{}", s.score());
    // Driving back over the same cells adds nothing.
    let mut back = set_up(
        MissionId::Exploration,
        &[((-0.75, 0.05), 0.0, (12.0, 12.0))],
    );
    back.run(100);
    let score = back.score();
    let pose = (back.world().pos[0], std::f64::consts::PI);
    back.set_poses(&[pose]);
    back.run(50);
    assert_eq!(back.score(), score);
}

#[test]
fn phototaxis_sums_the_floor_distance_to_the_light_every_step() {
    let at = [(0.0, 0.0), (0.5, -0.5), (-0.9, 0.4)];
    let light = DVec2::new(0.0, -1.5);
    let per_step: f64 = at
        .iter()
        .map(|&(x, y)| (DVec2::new(x, y) - light).length())
        .sum();
    // By hand: 1.5 + sqrt(0.5^2 + 1^2) + sqrt(0.9^2 + 1.9^2).
    let by_hand = 1.5 + 1.25f64.sqrt() + (0.81f64 + 3.61).sqrt();
    assert!(close(per_step, by_hand));
    let photo = standing_score(MissionId::Phototaxis, &at, 25);
    assert!(close(photo, -25.0 * by_hand), "{photo}");
    let anti = standing_score(MissionId::AntiPhototaxis, &at, 25);
    assert_eq!(anti, -photo);
    // Closer to the light scores higher in phototaxis, lower in anti-phototaxis.
    let near = [(0.0, -1.0), (0.5, -0.9), (-0.5, -0.9)];
    assert!(standing_score(MissionId::Phototaxis, &near, 25) > photo);
    assert!(standing_score(MissionId::AntiPhototaxis, &near, 25) < anti);
}

#[test]
fn attraction_rewards_closer_robots() {
    // Three robots on a line: pairs 0.3, 1.0 and 0.7 m apart.
    let line = [(0.0, 0.0), (0.3, 0.0), (1.0, 0.0)];
    let a = standing_score(MissionId::Attraction, &line, 10);
    assert!(close(a, -10.0 * 2.0), "{a}");
    // The same robots closer together score higher.
    let tight = [(0.0, 0.0), (0.1, 0.0), (0.2, 0.0)];
    let b = standing_score(MissionId::Attraction, &tight, 10);
    assert!(close(b, -10.0 * 0.4), "{b}");
    assert!(b > a);
    assert_eq!(standing_score(MissionId::Attraction, &line[..1], 10), 0.0);
}

#[test]
fn repulsion_rewards_distant_nearest_neighbours() {
    // Nearest-neighbour distances 0.3, 0.3 and 0.7 m: every robot counts, the last one included.
    let line = [(0.0, 0.0), (0.3, 0.0), (1.0, 0.0)];
    let r = standing_score(MissionId::Repulsion, &line, 10);
    assert!(close(r, 10.0 * 1.3), "{r}");
    let spread = [(-0.8, 0.0), (0.0, 0.8), (0.8, 0.0)];
    let d = (0.64f64 * 2.0).sqrt();
    let q = standing_score(MissionId::Repulsion, &spread, 10);
    assert!(close(q, 10.0 * 3.0 * d), "{q}");
    assert!(q > r);
    assert_eq!(standing_score(MissionId::Repulsion, &line[..1], 10), 0.0);
}

#[test]
fn training_arena_is_gray_with_the_light_on_only_for_phototaxis() {
    for id in TRAINING {
        let m = MissionKind::new(&MissionSpec::new(id), 0).unwrap();
        let arena = m.arena();
        assert_eq!(arena.walls.len(), 12, "{id:?}");
        assert_eq!(arena.light.position, TRAINING_LIGHT_POSITION_M, "{id:?}");
        let on = matches!(id, MissionId::Phototaxis | MissionId::AntiPhototaxis);
        assert_eq!(arena.light.intensity, if on { 5.0 } else { 0.0 }, "{id:?}");
        for p in [
            (0.0, 0.0),
            (0.55, 0.0),
            (0.75, 0.0),
            (0.0, -1.0),
            (1.1, 0.3),
        ] {
            assert_eq!(m.floor(DVec2::new(p.0, p.1)), grey::GRAY50, "{id:?} {p:?}");
        }
        // What a robot facing the light senses: gray ground, light only when on.
        let mut s = set_up(id, &[((0.0, -0.9), -FRAC_PI_2, (0.0, 0.0))]);
        s.step();
        let c = &s.controllers()[0];
        assert_eq!(c.ground, [grey::GRAY50; 3], "{id:?}");
        let seen = c.light[0] + c.light[7];
        assert!(if on { seen > 0.5 } else { seen == 0.0 }, "{id:?} {seen}");
    }
}

#[test]
fn training_missions_are_registered() {
    use serde::Deserialize;
    use serde::de::IntoDeserializer;
    use serde::de::value::{Error, StrDeserializer};
    let names = [
        "exploration",
        "stop",
        "phototaxis",
        "anti-phototaxis",
        "attraction",
        "repulsion",
    ];
    for (id, name) in TRAINING.into_iter().zip(names) {
        assert_eq!(MissionId::from_name(name), Ok(id));
        assert_eq!(id.name(), name);
        let d: StrDeserializer<'_, Error> = name.into_deserializer();
        assert_eq!(MissionId::deserialize(d), Ok(id), "serde name");
        assert_eq!(id.default_duration_s(), 120);
        assert_eq!(MissionSpec::new(id).ticks, 1200);
        assert_eq!(MissionSpec::new(id).robots, 20);
        assert!(sim_core::MISSIONS.iter().any(|m| m.id == id));
    }
    for id in [MissionId::AggregationXor, MissionId::Foraging] {
        assert_eq!(
            (id.default_duration_s(), MissionSpec::new(id).ticks),
            (180, 1800)
        );
    }
    assert_eq!(sim_core::MISSIONS.len(), 14);
}

/// A network whose bias weights drive both wheels at `speed` cm/s (|speed| < 12).
fn cruise(speed: f64) -> Network {
    // output = sigmoid(w) = (1 + speed / 12) / 2  =>  w = ln(o / (1 - o)) / 4.924273.
    let o = (1.0 + speed / 12.0) / 2.0;
    let w = (o / (1.0 - o)).ln() / 4.924273;
    let mut weights = [0.0; N_WEIGHTS];
    weights[24] = w;
    weights[49] = w;
    Network::new(weights).unwrap()
}

#[test]
fn evostick_networks_run_in_the_training_missions() {
    let spec = MissionSpec {
        robots: 20,
        ticks: 100,
        ..MissionSpec::new(MissionId::Stop)
    };
    let run = |net: Network, id: MissionId| {
        let controllers = vec![NeuralController::new(net); 20];
        let mission = MissionKind::new(&MissionSpec { id, ..spec }, 11).unwrap();
        let mut s = Simulation::new(mission, controllers, noiseless(), 11).unwrap();
        s.run(spec.ticks);
        s.score()
    };
    let zero = Network::new([0.0; N_WEIGHTS]).unwrap();
    // A zero network stands still: no cost in STOP, one cell per robot in EXPLORATION.
    assert_eq!(run(zero.clone(), MissionId::Stop), 0.0);
    assert_eq!(run(zero, MissionId::Exploration), 20.0);
    // Cruising at 6 cm/s for 99 steps: at most 20 robots x 59.4 cm (less where walls or robots
    // block), and more cells.
    let stop = run(cruise(6.0), MissionId::Stop);
    assert!((-20.0 * 59.4 * 1.05..-200.0).contains(&stop), "{stop}");
    assert!(run(cruise(6.0), MissionId::Exploration) > 40.0);
    // Deterministic: same seed, same score bits.
    assert_eq!(
        run(cruise(6.0), MissionId::Repulsion).to_bits(),
        run(cruise(6.0), MissionId::Repulsion).to_bits()
    );
}
