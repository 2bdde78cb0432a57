//! `arlequin bench --floor`: each phase of the control step timed as the simulator runs it and as
//! the cheapest code that computes the same model could, on the same data: the robot states of a
//! real run (recorded step by step), so that both see the same neighbours, contacts and floors.
//!
//! The floors, per robot-step (what no implementation of this model can avoid):
//! - proximity: the 8 noise draws, and one ray-circle intersection per ray that hits a robot;
//! - light: the 8 noise draws, and for a lit robot one `atan2`, one `exp` and 8 angular factors;
//! - ground: the 3 noise draws and the 3 floor lookups;
//! - range-and-bearing: one loss draw per robot in range, a `sqrt` and an `atan2` per packet;
//! - physics: the closed form of each free robot, and for each contact group the 10 sub-steps of
//!   10 sequential-impulse iterations over its contacts and motors, with nothing else (no
//!   broad or narrow phase, no warm-start cache, no early stop).
//!
//! Each figure is the median over `--reps` passes over the whole recording, in nanoseconds per
//! robot-step; the floors and the real code are timed in the same invocation.

use super::CliError;
use super::bench::{ATTRACTION_FSM, EXPLORATION_FSM};
use coordinator::stats::median;
use glam::DVec2;
use serde::Serialize;
use sim_core::arena::Arena;
use sim_core::controllers::pfsm::parse_config;
use sim_core::params::BODY_RADIUS_M;
use sim_core::rng::{Rng, Stream};
use sim_core::sensors::{self, Environment, Neighbour, SensorScratch};
use sim_core::spatial::Grid;
use sim_core::world::World;
use sim_core::{ControlSoftware, EvalKey, Mission, MissionId, MissionKind, MissionSpec};
use sim_core::{ModelParams, Observer, RunView};
use std::hint::black_box;
use std::time::Instant;

mod kernels;

/// One phase: the simulator's time and the floor's, ns per robot-step.
#[derive(Debug, Serialize)]
pub struct Phase {
    phase: &'static str,
    this_code_ns: f64,
    floor_ns: f64,
    ratio: f64,
}

/// The phases of one recorded run, with the sizes of its data.
#[derive(Debug, Serialize)]
pub struct Floors {
    mission: &'static str,
    fsm: &'static str,
    robots: usize,
    steps: usize,
    /// Mean robots within range-and-bearing (or proximity) reach of a robot.
    mean_near: f64,
    /// Mean rays per robot-step that hit a robot or a wall.
    mean_ray_hits: f64,
    /// Fraction of robot-steps with a robot or a wall within proximity reach (whose rays must
    /// be cast).
    casting_fraction: f64,
    /// Mean robot-robot and robot-wall contacts per step.
    mean_contacts: f64,
    phases: Vec<Phase>,
}

/// A recorded run: the arena, the mission and the world after every step.
struct Recording {
    arena: Arena,
    mission: MissionKind,
    params: ModelParams,
    worlds: Vec<World>,
}

struct Recorder(Vec<World>, Option<(Arena, MissionKind)>);

impl Observer for Recorder {
    fn observe(&mut self, _step: u32, run: &dyn RunView) {
        if self.1.is_none() {
            self.1 = Some((run.arena().clone(), run.mission().clone()));
        }
        self.0.push(run.world().clone());
    }
}

fn record(mission: MissionId, duration_s: u32, fsm: &str) -> Result<Recording, CliError> {
    let spec = parse_config(fsm).map_err(|e| CliError::usage(e.to_string()))?;
    let key = EvalKey {
        control: ControlSoftware::Fsm(spec),
        mission: MissionSpec {
            ticks: duration_s * sim_core::params::TICKS_PER_SECOND,
            ..MissionSpec::new(mission)
        },
        model: ModelParams::DESIGN,
        seed: coordinator::seeds::bench_seed(0),
    };
    let mut rec = Recorder(Vec::new(), None);
    sim_core::evaluate_observed(&key, &mut rec).map_err(|e| CliError::run(e.to_string()))?;
    let (arena, mission) = rec.1.ok_or_else(|| CliError::run("nothing recorded"))?;
    Ok(Recording {
        arena,
        mission,
        params: key.model,
        worlds: rec.0,
    })
}

/// The robots within `reach` of robot `i`, by index.
fn near_of(w: &World, i: usize, reach: f64) -> Vec<Neighbour> {
    let p = w.pos[i];
    (0..w.len())
        .filter(|&j| j != i)
        .filter_map(|j| {
            let offset = w.pos[j] - p;
            let dist2 = offset.length_squared();
            (dist2 < reach * reach).then_some(Neighbour {
                index: j as u32,
                offset,
                dist2,
            })
        })
        .collect()
}

/// The median of `reps` timings of `f`, ns per robot-step (`robot_steps` per call).
fn time(reps: u32, robot_steps: usize, mut f: impl FnMut()) -> f64 {
    let v: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e9 / robot_steps as f64
        })
        .collect();
    median(&v)
}

/// Measures one recorded run.
fn measure(
    mission: MissionId,
    duration_s: u32,
    fsm: (&'static str, &str),
    reps: u32,
) -> Result<Floors, CliError> {
    let r = record(mission, duration_s, fsm.1)?;
    let worlds = &r.worlds[1..];
    let n = worlds[0].len();
    let robot_steps = worlds.len() * n;
    let reach = r.params.rab_range_m.max(sensors::proximity::REACH_M);
    let near: Vec<Vec<Vec<Neighbour>>> = worlds
        .iter()
        .map(|w| (0..n).map(|i| near_of(w, i, reach)).collect())
        .collect();
    let cell = reach + 2.0 * BODY_RADIUS_M;
    let grids: Vec<Grid> = worlds
        .iter()
        .map(|w| {
            let mut g = Grid::new(cell, r.arena.extent);
            g.build(&w.pos);
            g
        })
        .collect();
    let floor = |p: DVec2| r.mission.floor(p);
    let env = |g| Environment {
        arena: &r.arena,
        floor: &floor,
        params: &r.params,
        grid: g,
    };
    let rays = kernels::ray_hits(worlds, &near, &r.arena);
    let contacts = kernels::contacts(worlds, &r.arena);
    let mut rng = Rng::stream(1, Stream::Devices, 0);
    let mut scratch = SensorScratch::default();
    let mut prox = sensors::proximity::ProximityScratch::default();
    let mut packets = Vec::new();
    let p = &r.params;
    let mut phases = Vec::new();
    let mut phase = |name: &'static str, this: f64, floor: f64| {
        phases.push(Phase {
            phase: name,
            this_code_ns: this,
            floor_ns: floor,
            ratio: this / floor,
        });
    };
    let each = |f: &mut dyn FnMut(usize, &World, usize)| {
        for (k, w) in worlds.iter().enumerate() {
            for i in 0..n {
                f(k, w, i);
            }
        }
    };
    let sensing = time(reps, robot_steps, || {
        each(&mut |k, w, i| {
            packets.clear();
            let e = env(&grids[k]);
            black_box(sensors::sense(
                i,
                w,
                &e,
                &mut rng,
                &mut scratch,
                &mut packets,
            ));
        });
    });
    let proximity = time(reps, robot_steps, || {
        each(&mut |k, w, i| {
            black_box(sensors::proximity::sense(
                i,
                w,
                &r.arena,
                &near[k][i],
                p.proximity_noise,
                &mut rng,
                &mut prox,
            ));
        });
    });
    let proximity_floor = time(reps, robot_steps, || {
        each(&mut |k, _, i| {
            black_box(kernels::proximity(
                &rays[k][i],
                p.proximity_noise,
                &mut rng,
                &r.arena,
            ));
        });
    });
    phase("proximity", proximity, proximity_floor);
    let light = time(reps, robot_steps, || {
        each(&mut |k, w, i| {
            black_box(sensors::light::sense(
                i,
                w,
                &r.arena,
                &near[k][i],
                p.light_noise,
                &mut rng,
            ));
        });
    });
    let light_floor = time(reps, robot_steps, || {
        each(&mut |_, w, i| {
            black_box(kernels::light(w, i, &r.arena, p.light_noise, &mut rng));
        });
    });
    phase("light", light, light_floor);
    let ground = time(reps, robot_steps, || {
        each(&mut |_, w, i| {
            black_box(sensors::ground::sense(
                w.pos[i],
                w.facing[i],
                &floor,
                p.ground_noise,
                &mut rng,
            ));
        });
    });
    let ground_floor = time(reps, robot_steps, || {
        each(&mut |_, w, i| {
            black_box(kernels::ground(w, i, &floor, p.ground_noise, &mut rng));
        });
    });
    phase("ground", ground, ground_floor);
    let rab = time(reps, robot_steps, || {
        each(&mut |k, w, i| {
            packets.clear();
            let e = env(&grids[k]);
            sensors::rab::sense(i, w, &e, &near[k][i], &mut rng, &mut packets);
            black_box(&packets);
        });
    });
    let rab_floor = time(reps, robot_steps, || {
        each(&mut |k, w, i| {
            packets.clear();
            kernels::rab(w, i, &near[k][i], p, &mut rng, &mut packets);
            black_box(&packets);
        });
    });
    phase("range-and-bearing", rab, rab_floor);
    // Sensing as a whole (with the neighbour gathering) against the sum of the floors.
    phase(
        "sensing (all, with gathering)",
        sensing,
        proximity_floor + light_floor + ground_floor + rab_floor,
    );
    let (physics, physics_floor) = kernels::physics(worlds, &grids, &r.arena, &contacts, reps);
    phase("physics", physics, physics_floor);
    Ok(Floors {
        mission: mission.name(),
        fsm: fsm.0,
        robots: n,
        steps: worlds.len(),
        mean_near: near.iter().flatten().map(Vec::len).sum::<usize>() as f64 / robot_steps as f64,
        mean_ray_hits: rays.iter().flatten().map(Vec::len).sum::<usize>() as f64
            / robot_steps as f64,
        casting_fraction: kernels::casting(worlds, &near, &r.arena) as f64 / robot_steps as f64,
        mean_contacts: contacts.iter().map(|c| c.contacts.len()).sum::<usize>() as f64
            / worlds.len() as f64,
        phases,
    })
}

/// Runs `bench --floor` on `mission` (default AGGREGATION-XOR), 20 robots, both PFSMs, runs of
/// `duration_s` seconds.
pub fn run(mission: Option<&str>, duration_s: u32, reps: u32, json: bool) -> Result<(), CliError> {
    let mission = match mission {
        Some(m) => MissionId::from_name(m).map_err(CliError::usage)?,
        None => MissionId::AggregationXor,
    };
    if duration_s == 0 || duration_s > sim_core::missions::MAX_DURATION_S {
        return Err(CliError::usage(format!(
            "--duration {duration_s}: allowed 1..={} s",
            sim_core::missions::MAX_DURATION_S
        )));
    }
    let mut all = Vec::new();
    for fsm in [
        ("exploration", EXPLORATION_FSM),
        ("attraction", ATTRACTION_FSM),
    ] {
        all.push(measure(mission, duration_s, fsm, reps)?);
    }
    if json {
        let text = serde_json::to_string(&all).map_err(|e| CliError::run(e.to_string()))?;
        println!("{text}");
        return Ok(());
    }
    for f in &all {
        println!(
            "{} with {} ({} robots, {} steps): {:.1} robots within reach, rays cast in {:.0} % \
             of robot-steps, {:.2} ray hits per robot-step, {:.1} contacts per step",
            f.mission,
            f.fsm,
            f.robots,
            f.steps,
            f.mean_near,
            100.0 * f.casting_fraction,
            f.mean_ray_hits,
            f.mean_contacts
        );
        println!("| phase | this code, ns per robot-step | floor, ns | ratio |");
        println!("|---|---|---|---|");
        for p in &f.phases {
            println!(
                "| {} | {:.0} | {:.0} | {:.2} |",
                p.phase, p.this_code_ns, p.floor_ns, p.ratio
            );
        }
        println!();
    }
    Ok(())
}
