//! `arlequin render`: one run of a control software, recorded step by step and drawn as an SVG
//! picture (arena, floor, light, trajectories, final poses) and optionally as a self-contained
//! HTML replay.

mod html;
mod svg;

use super::CliError;
use super::options::{ControlArgs, MissionArgs, ModelName};
use serde::Serialize;
use sim_core::arena::Arena;
use sim_core::evaluate::EvalError;
use sim_core::{
    ControlSoftware, EvalKey, MODEL_VERSION, Mission, Observer, RunView, evaluate_observed,
};
use std::path::{Path, PathBuf};

/// Arguments of `arlequin render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[command(flatten)]
    control: ControlArgs,
    /// Seed: the run is run 0 of `arlequin eval --seed S`, so its score is eval's first score.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulation model: design, or pseudo-reality (stronger noise and per-robot distortions).
    #[arg(long, value_enum, default_value_t = ModelName::Design)]
    model: ModelName,
    /// The SVG picture to write.
    #[arg(long, value_name = "FILE.svg")]
    out: PathBuf,
    /// Also write a self-contained HTML replay of the run (play, scrub, speed).
    #[arg(long, value_name = "FILE.html")]
    html: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

/// One run, recorded: the static scene, every control step's poses and states, the score.
pub(crate) struct Recording {
    /// Mission name.
    pub mission: String,
    /// Seed given on the command line.
    pub seed: u64,
    /// The run's own seed (derived from `seed` and run index 0).
    pub run_seed: u64,
    /// The final score.
    pub score: f64,
    /// The arena (walls, light).
    pub arena: Arena,
    /// The floor, sampled on a grid.
    pub floor: svg::Floor,
    /// One frame per control step, the initial poses first (ticks + 1 frames).
    pub frames: Vec<Frame>,
    /// A label for each controller state (empty for controllers without states).
    pub state_names: Vec<String>,
}

/// The robots at one instant.
pub(crate) struct Frame {
    /// Position x, y (m) and heading (rad) of each robot.
    pub poses: Vec<[f64; 3]>,
    /// Active state of each robot's controller, if it has states.
    pub states: Vec<Option<usize>>,
}

#[derive(Debug, Serialize)]
struct Report<'a> {
    mission: &'a str,
    robots: u32,
    duration_s: f64,
    seed: u64,
    run_seed: u64,
    model: &'a str,
    model_version: u32,
    steps: usize,
    score: f64,
    svg: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    html: Option<String>,
}

/// Runs the command.
pub fn run(args: RenderArgs) -> Result<(), CliError> {
    let mission = args.mission.spec()?;
    let control = args.control.control_software()?;
    let model = args.model.params();
    check_writable(&args.out, "--out")?;
    if let Some(h) = &args.html {
        check_writable(h, "--html")?;
    }
    let state_names = state_names(&control);
    let key = EvalKey {
        control,
        mission,
        model,
        seed: coordinator::seeds::eval_run_seed(args.seed, 0),
    };
    let (arena, floor, frames, score) = record(&key)?;
    let rec = Recording {
        mission: key.mission.id.name().to_owned(),
        seed: args.seed,
        run_seed: key.seed,
        score,
        arena,
        floor,
        frames,
        state_names,
    };
    write(&args.out, &svg::picture(&rec), "--out")?;
    if let Some(h) = &args.html {
        write(h, &html::player(&rec), "--html")?;
    }
    let report = Report {
        mission: &rec.mission,
        robots: mission.robots,
        duration_s: f64::from(mission.ticks) / 10.0,
        seed: rec.seed,
        run_seed: rec.run_seed,
        model: args.model.name(),
        model_version: MODEL_VERSION,
        steps: rec.frames.len() - 1,
        score: rec.score,
        svg: args.out.display().to_string(),
        html: args.html.as_ref().map(|h| h.display().to_string()),
    };
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| CliError::from(anyhow::Error::from(e)))?
        );
    } else {
        println!(
            "{}: {} robots, {} s, seed {} (run seed {}, {} model v{})",
            report.mission,
            report.robots,
            report.duration_s,
            report.seed,
            report.run_seed,
            report.model,
            report.model_version
        );
        println!("score {}", report.score);
        println!("wrote {}", report.svg);
        if let Some(h) = &report.html {
            println!("wrote {h}");
        }
    }
    Ok(())
}

/// A label per controller state: the behaviour (Chocolate) or module (Arlequin) it runs.
fn state_names(control: &ControlSoftware) -> Vec<String> {
    match control {
        ControlSoftware::Fsm(fsm) => fsm
            .states
            .iter()
            .enumerate()
            .map(|(i, s)| format!("state {i}: {}", s.behaviour.name()))
            .collect(),
        ControlSoftware::Arlequin { fsm, .. } => fsm
            .states
            .iter()
            .enumerate()
            .map(|(i, s)| format!("state {i}: module {}", s.behaviour.name()))
            .collect(),
        ControlSoftware::Network(_) => Vec::new(),
    }
}

type Recorded = (Arena, svg::Floor, Vec<Frame>, f64);

/// Records every control step of a run.
#[derive(Default)]
struct Recorder {
    scene: Option<(Arena, svg::Floor)>,
    frames: Vec<Frame>,
}

impl Observer for Recorder {
    fn observe(&mut self, _step: u32, run: &dyn RunView) {
        if self.scene.is_none() {
            let arena = run.arena().clone();
            let floor = svg::Floor::sample(&arena, |x, y| run.mission().floor([x, y].into()));
            self.scene = Some((arena, floor));
        }
        let w = run.world();
        self.frames.push(Frame {
            poses: (0..w.len())
                .map(|i| [w.pos[i].x, w.pos[i].y, w.heading[i]])
                .collect(),
            states: (0..w.len()).map(|i| run.controller_state(i)).collect(),
        });
    }
}

/// Runs the simulation of `key` exactly as `sim_core::evaluate` does, recording every step.
fn record(key: &EvalKey) -> Result<Recorded, CliError> {
    let mut recorder = Recorder {
        frames: Vec::with_capacity(key.mission.ticks as usize + 1),
        ..Recorder::default()
    };
    let evaluation = evaluate_observed(key, &mut recorder).map_err(|e| match e {
        EvalError::Model(m) => CliError::usage(format!("--model: {m}")),
        e => CliError::usage(e.to_string()),
    })?;
    let (arena, floor) = recorder.scene.expect("a run shows its first step");
    Ok((arena, floor, recorder.frames, evaluation.score))
}

/// Fails (exit 2) when `path` cannot be an output file: its directory is missing, or it is a
/// directory.
fn check_writable(path: &Path, option: &str) -> Result<(), CliError> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if path.is_dir() {
        return Err(CliError::usage(format!(
            "{option} {}: is a directory",
            path.display()
        )));
    }
    if let Some(d) = dir
        && !d.is_dir()
    {
        return Err(CliError::usage(format!(
            "{option} {}: no such directory {}",
            path.display(),
            d.display()
        )));
    }
    Ok(())
}

fn write(path: &Path, text: &str, option: &str) -> Result<(), CliError> {
    std::fs::write(path, text)
        .map_err(|e| CliError::usage(format!("{option} {}: cannot write: {e}", path.display())))
}
