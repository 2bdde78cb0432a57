//! One run: the world, the arena, the mission and one controller per robot, advanced one control
//! step at a time in the reference's phase order.

use crate::arena::Arena;
use crate::controllers::Controller;
use crate::missions::Mission;
use crate::params::{BODY_RADIUS_M, ModelParams};
use crate::physics::Physics;
use crate::rng::{Rng, Stream};
use crate::robot_api::{Actuation, Percept, RabPacket};
use crate::sensors::{self, Environment, SensorScratch};
use crate::spatial::Grid;
use crate::world::World;

/// Counters of things that went wrong but were contained (a run never fails mid-way).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    /// Wheel commands that were not finite numbers and were replaced by 0.
    pub non_finite_commands: u64,
}

/// A run in progress.
pub struct Simulation<M: Mission, C: Controller> {
    world: World,
    arena: Arena,
    mission: M,
    controllers: Vec<C>,
    devices: Vec<Rng>,
    brains: Vec<Rng>,
    params: ModelParams,
    physics: Physics,
    grid: Grid,
    scratch: SensorScratch,
    packets: Vec<RabPacket>,
    wheels: Vec<(f64, f64)>,
    diagnostics: Diagnostics,
}

impl<M: Mission, C: Controller> Simulation<M, C> {
    /// Sets up a run: the mission's arena, robots placed from the seed's placement stream, one
    /// controller per robot (reset), and per-robot device and controller streams.
    pub fn new(
        mission: M,
        mut controllers: Vec<C>,
        params: ModelParams,
        seed: u64,
    ) -> Result<Self, String> {
        let n = controllers.len();
        let mut arena = mission.arena();
        arena.index_walls();
        let poses = arena.place_robots(n, &mut Rng::stream(seed, Stream::Placement, 0))?;
        for c in &mut controllers {
            c.reset();
        }
        let world = World::new(&poses);
        // Cells as wide as the communication range: a range query visits 3 x 3 cells.
        let cell = params
            .rab_range_m
            .max(sensors::proximity::REACH_M + 2.0 * BODY_RADIUS_M);
        let mut grid = Grid::new(cell, arena.extent);
        grid.build(&world.pos);
        Ok(Simulation {
            devices: (0..n as u64)
                .map(|i| Rng::stream(seed, Stream::Devices, i))
                .collect(),
            brains: (0..n as u64)
                .map(|i| Rng::stream(seed, Stream::Controller, i))
                .collect(),
            world,
            arena,
            mission,
            controllers,
            params,
            physics: Physics::default(),
            grid,
            scratch: SensorScratch::default(),
            packets: Vec::new(),
            wheels: Vec::with_capacity(n),
            diagnostics: Diagnostics::default(),
        })
    }

    /// Advances one control step (0.1 s), in ARGoS's order:
    /// 1. act: each wheel command of the last control step gets its multiplicative noise;
    /// 2. physics: 10 sub-steps with contacts;
    /// 3. the neighbour grid is rebuilt from the new poses (range-and-bearing medium);
    /// 4. mission `pre_step`;
    /// 5. for each robot in turn: sense, then control (the command acts in the next step);
    /// 6. mission `post_step`.
    pub fn step(&mut self) {
        self.act();
        self.physics
            .step(&mut self.world, &self.arena, &self.grid, &self.wheels);
        self.grid.build(&self.world.pos);
        self.mission.pre_step(&self.world);
        let floor = |p| self.mission.floor(p);
        let env = Environment {
            arena: &self.arena,
            floor: &floor,
            params: &self.params,
            grid: &self.grid,
        };
        for i in 0..self.world.len() {
            self.packets.clear();
            let r = sensors::sense(
                i,
                &self.world,
                &env,
                &mut self.devices[i],
                &mut self.scratch,
                &mut self.packets,
            );
            let percept = Percept {
                proximity: r.proximity,
                light: r.light,
                ground: r.ground,
                rab: &self.packets,
                id: i as u32,
            };
            self.world.command[i] = self.controllers[i].step(&percept, &mut self.brains[i]);
        }
        self.mission.post_step(&self.world);
        self.world.tick += 1;
    }

    /// Wheel noise (v <- v + v N(0, sd^2) per wheel, drawn every step, independently for the two
    /// wheels) and cm/s -> m/s.
    fn act(&mut self) {
        let sd = self.params.wheel_noise_sd;
        self.wheels.clear();
        for (i, cmd) in self.world.command.iter_mut().enumerate() {
            if !(cmd.left_cm_s.is_finite() && cmd.right_cm_s.is_finite()) {
                self.diagnostics.non_finite_commands += 1;
                *cmd = Actuation::STOP;
            }
            let (mut l, mut r) = (cmd.left_cm_s, cmd.right_cm_s);
            if sd > 0.0 && (l != 0.0 || r != 0.0) {
                // A stopped wheel stays stopped (the noise is multiplicative), so no draw is needed.
                let (nl, nr) = self.devices[i].gaussian_pair(0.0, sd);
                l += l * nl;
                r += r * nr;
            }
            self.wheels.push((l * 0.01, r * 0.01));
        }
    }

    /// Runs `ticks` control steps.
    pub fn run(&mut self, ticks: u32) {
        for _ in 0..ticks {
            self.step();
        }
    }

    /// The mission's score now.
    pub fn score(&self) -> f64 {
        self.mission.score(&self.world)
    }

    /// The robots' state.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Moves the robots to `poses` (at rest), for set-ups made by hand.
    pub fn set_poses(&mut self, poses: &[(glam::DVec2, f64)]) {
        assert_eq!(poses.len(), self.world.len(), "one pose per robot");
        self.world = World::new(poses);
        self.grid.build(&self.world.pos);
    }

    /// Overrides the wheel command of robot `i` for the next step.
    pub fn command(&mut self, i: usize, actuation: Actuation) {
        self.world.command[i] = actuation;
    }

    /// The arena.
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// The mission's loop functions.
    pub fn mission(&self) -> &M {
        &self.mission
    }

    /// The controllers.
    pub fn controllers(&self) -> &[C] {
        &self.controllers
    }

    /// What was contained so far.
    pub fn diagnostics(&self) -> Diagnostics {
        self.diagnostics
    }
}
