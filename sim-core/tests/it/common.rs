//! Shared test fixtures: fixed-speed and recording controllers, an open-floor mission, and a
//! builder for hand-placed set-ups.

use glam::{DVec2, DVec3};
use sim_core::arena::{Arena, Light};
use sim_core::controllers::Controller;
use sim_core::geometry::WallBox;
use sim_core::rng::Rng;
use sim_core::robot_api::{Actuation, Percept, RabPacket};
use sim_core::world::World;
use sim_core::{Mission, ModelParams, Simulation};

/// Drives both wheels at fixed speeds forever and records the last percept.
#[derive(Clone, Default)]
pub struct Fixed {
    pub wheels: Actuation,
    pub proximity: [f64; 8],
    pub light: [f64; 8],
    pub ground: [f64; 3],
    pub packets: Vec<RabPacket>,
    pub steps: u32,
}

impl Fixed {
    pub fn new(wheels: Actuation) -> Self {
        Fixed {
            wheels,
            ..Fixed::default()
        }
    }
}

impl Controller for Fixed {
    fn reset(&mut self) {}
    fn step(&mut self, p: &Percept<'_>, _: &mut Rng) -> Actuation {
        self.proximity = p.proximity;
        self.light = p.light;
        self.ground = p.ground;
        self.packets.clear();
        self.packets.extend_from_slice(p.rab);
        self.steps += 1;
        self.wheels
    }
}

/// An open floor without walls, or with one wall whose inner face is the line x = 0.5; a light
/// (off unless set) and a floor pattern.
pub struct Open {
    pub wall: bool,
    pub light: Light,
    pub floor: fn(DVec2) -> f64,
}

impl Open {
    pub fn new(wall: bool) -> Self {
        Open {
            wall,
            light: Light {
                position: DVec3::new(0.0, 0.0, 1.0),
                intensity: 0.0,
            },
            floor: |_| 0.5,
        }
    }
}

impl Mission for Open {
    fn arena(&self) -> Arena {
        let mut a = Arena::dodecagon(10.0);
        a.walls.clear();
        a.interior_radius = 1e9;
        a.convex = true;
        if self.wall {
            a.walls.push(WallBox {
                centre: DVec2::new(0.505, 0.0),
                along: DVec2::Y,
                across: DVec2::X,
                half_length: 5.0,
                half_thickness: 0.005,
                height: 0.08,
            });
            a.interior_radius = 0.0;
            a.convex = false;
        }
        a.placement_walls = a.walls.len();
        a.enclosing_walls = a.walls.len();
        a.light = self.light;
        a
    }
    fn floor(&self, p: DVec2) -> f64 {
        (self.floor)(p)
    }
    fn score(&self, _: &World) -> f64 {
        0.0
    }
}

/// A hand-placed robot: ((x, y) m, heading rad, (left, right) wheel speeds cm/s).
pub type Placed = ((f64, f64), f64, (f64, f64));

/// The design model without any noise or packet loss.
pub fn noiseless() -> ModelParams {
    ModelParams {
        wheel_noise_sd: 0.0,
        proximity_noise: 0.0,
        light_noise: 0.0,
        ground_noise: 0.0,
        rab_loss_probability: 0.0,
        rab_range_m: 0.7,
        distortion: sim_core::pseudo_reality::Distortion::NONE,
    }
}

/// A noiseless simulation of robots ((x, y), heading, (left, right) cm/s) in `mission`.
pub fn sim_in(mission: Open, params: ModelParams, robots: &[Placed]) -> Simulation<Open, Fixed> {
    placed(mission, params, robots, 1, true)
}

/// A run of `mission` with robots placed by hand, each controller driving its fixed wheel
/// speeds; with `command_now` the speeds also act during the first step's physics (otherwise the
/// first step runs the initial stopped command).
pub fn placed<M: Mission>(
    mission: M,
    params: ModelParams,
    robots: &[Placed],
    seed: u64,
    command_now: bool,
) -> Simulation<M, Fixed> {
    let controllers = robots
        .iter()
        .map(|r| Fixed::new(Actuation::new(r.2.0, r.2.1)))
        .collect();
    let mut s = Simulation::new(mission, controllers, params, seed).unwrap();
    let poses: Vec<_> = robots
        .iter()
        .map(|r| (DVec2::new(r.0.0, r.0.1), r.1))
        .collect();
    s.set_poses(&poses);
    if command_now {
        for (i, r) in robots.iter().enumerate() {
            s.command(i, Actuation::new(r.2.0, r.2.1));
        }
    }
    s
}

/// A noiseless simulation on an open floor, with or without the wall at x = 0.5.
pub fn sim(wall: bool, robots: &[Placed]) -> Simulation<Open, Fixed> {
    sim_in(Open::new(wall), noiseless(), robots)
}

/// A noiseless run of `id` with the robots placed by hand, each driving its fixed wheel speeds
/// from the first step on.
pub fn set_up(
    id: sim_core::MissionId,
    robots: &[Placed],
) -> Simulation<sim_core::MissionKind, Fixed> {
    let spec = sim_core::MissionSpec {
        robots: robots.len() as u32,
        ..sim_core::MissionSpec::new(id)
    };
    placed(
        sim_core::MissionKind::new(&spec, 7).unwrap(),
        noiseless(),
        robots,
        7,
        true,
    )
}
