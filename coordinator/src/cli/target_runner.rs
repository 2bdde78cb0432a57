//! `arlequin target-runner`: a target runner that R irace calls directly. It evaluates one
//! configuration once on one instance (a mission) with irace's seed and prints irace's cost, the
//! negated score, as the only line of its output.

use super::CliError;
use super::options::{ModelName, mission_spec, pfsm_control};
use sim_core::missions::{DEFAULT_ROBOTS, MissionId};
use sim_core::{EvalKey, evaluate};

/// The help text after the options.
const AFTER_HELP: &str = "\
irace runs `targetRunner <configuration id> <instance id> <seed> <instance> <switches...>`, the \
switches built from the parameter file of `arlequin grammar chocolate` (or `arlequin`), for \
example `--nstates 2 --s0 4 --att0 3.5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.53 --s1 1`. Give this \
command's options first, in a targetRunner script:

  #!/bin/sh
  exec arlequin target-runner --duration 60 \"$@\"

The instance is a mission name (see `arlequin missions`): an instance file lists one a line, and \
the scenario sets `trainInstancesDir = \"\"` so that irace passes the names as written; or it is \
a mission file (`*.toml`, e.g. a trainInstancesDir of mission files). The seed is the run's seed. \
The output is one number, the cost that irace minimises: the negated score, or the score itself \
for a minimised mission (spc). \
Errors go to the standard error with exit status 2 (bad input) or 1, which stops irace with the \
message. Warnings are not printed (irace reads the standard error as output too); ARLEQUIN_LOG=warn \
shows them. A number between the instance and the switches (irace's bound, with capping) is \
ignored.";

/// The grammar whose switches irace passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GrammarName {
    /// AutoMoDe-Chocolate: states run the six parametric behaviours.
    Chocolate,
    /// Arlequin: states run neural modules, of --modules or the shipped set.
    Arlequin,
}

/// Arguments of `arlequin target-runner`.
#[derive(Debug, clap::Args)]
#[command(after_long_help = AFTER_HELP)]
pub struct TargetRunnerArgs {
    /// The grammar of irace's parameter file: chocolate, or arlequin (implied by --modules).
    #[arg(long, value_enum, default_value_t = GrammarName::Chocolate)]
    pub grammar: GrammarName,
    /// An Arlequin module-set file [default: the shipped set].
    #[arg(long)]
    pub modules: Option<std::path::PathBuf>,
    /// Number of robots.
    #[arg(long, default_value_t = DEFAULT_ROBOTS)]
    pub robots: u32,
    /// Run length in seconds, a multiple of the 0.1-s control step [default: the mission's].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Simulation model: design, or pseudo-reality.
    #[arg(long, value_enum, default_value_t = ModelName::Design)]
    pub model: ModelName,
    /// irace's arguments: `<configuration id> <instance id> <seed> <instance> <switches...>`.
    /// The ids are not used; the seed is the run's seed (a non-negative integer); the instance
    /// is a mission name, e.g. aggregation-xor; the switches are the configuration, an AutoMoDe
    /// configuration string in pieces. Everything after the first of them is taken as given.
    #[arg(
        value_name = "IRACE_ARGS",
        trailing_var_arg = true,
        allow_hyphen_values = true,
        num_args = 1..,
        required = true
    )]
    pub irace: Vec<String>,
}

/// irace's arguments, by meaning.
struct IraceCall<'a> {
    seed: &'a str,
    instance: &'a str,
    switches: &'a [String],
}

const IRACE_USAGE: &str = "irace runs `<configuration id> <instance id> <seed> <instance> \
                           <switches...>`, e.g. `1 1 42 aggregation-xor --nstates 1 --s0 1`";

impl TargetRunnerArgs {
    fn call(&self) -> Result<IraceCall<'_>, CliError> {
        let [_, _, seed, instance, switches @ ..] = self.irace.as_slice() else {
            return Err(CliError::usage(format!(
                "{} argument(s) given, expected at least 4; {IRACE_USAGE}",
                self.irace.len()
            )));
        };
        Ok(IraceCall {
            seed,
            instance,
            switches,
        })
    }
}

/// Runs the command: prints the cost.
pub fn run(args: TargetRunnerArgs) -> Result<(), CliError> {
    println!("{}", cost(&args)?);
    Ok(())
}

/// The cost of the run that `args` describe: the negated score, never `-0`.
pub fn cost(args: &TargetRunnerArgs) -> Result<f64, CliError> {
    let call = args.call()?;
    let seed: u64 = call.seed.parse().map_err(|_| {
        CliError::usage(format!(
            "seed `{}` (the third argument): allowed: a non-negative integer; {IRACE_USAGE}",
            call.seed
        ))
    })?;
    let file = std::path::Path::new(call.instance);
    let id = if call.instance.ends_with(".toml") && file.is_file() {
        // A mission file as the instance: irace's instance directory of mission files.
        super::options::mission_id(None, Some(file))?
    } else {
        instance_name(call.instance)?
    };
    let duration = args
        .duration
        .unwrap_or_else(|| f64::from(id.default_duration_s()));
    let mission = mission_spec(id, args.robots, duration)?;
    let mut switches = call.switches;
    if let Some(first) = switches.first()
        && !first.starts_with('-')
        && first.parse::<f64>().is_ok()
    {
        switches = &switches[1..];
    }
    if switches.is_empty() {
        return Err(CliError::usage(format!(
            "no configuration switches after the instance; {IRACE_USAGE}"
        )));
    }
    let text = switches.join(" ");
    let arlequin = args.grammar == GrammarName::Arlequin || args.modules.is_some();
    let what = format!("configuration `{text}`");
    let control = pfsm_control(&text, arlequin, args.modules.as_deref(), &what)?;
    let key = EvalKey {
        control,
        mission,
        model: args.model.params(),
        seed,
    };
    let score = evaluate(&key)
        .map_err(|e| CliError::usage(e.to_string()))?
        .score;
    if !score.is_finite() {
        return Err(CliError {
            code: 1,
            message: format!("the run's score is {score}, not a number irace can use"),
        });
    }
    // irace minimises: the cost is the negated score of a maximised mission, the score itself
    // of a minimised one (SPC).
    let minimised = sim_core::missions::ScoreRule::of(&key.mission).direction
        == sim_core::missions::Direction::Minimise;
    Ok(if score == 0.0 || minimised {
        score + 0.0
    } else {
        -score
    })
}

/// A built-in mission named as irace's instance; the error hints at the scenario setting that
/// makes irace pass names as written.
fn instance_name(instance: &str) -> Result<MissionId, CliError> {
    MissionId::from_name(instance).map_err(|e| {
        let hint = if instance.contains('/') {
            "; set `trainInstancesDir = \"\"` in the scenario so that irace passes the instance \
             file's names as written, or give mission files (`*.toml`)"
        } else {
            ""
        };
        CliError::usage(format!("instance (the fourth argument): {e}{hint}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::{CommandFactory, Parser};

    #[derive(Debug, Parser)]
    struct Wrapper {
        #[command(flatten)]
        args: TargetRunnerArgs,
    }

    fn parse(argv: &[&str]) -> Result<TargetRunnerArgs, clap::Error> {
        Wrapper::try_parse_from(std::iter::once("target-runner").chain(argv.iter().copied()))
            .map(|w| w.args)
    }

    #[test]
    fn irace_arguments_parse_with_the_switches_as_given() {
        Wrapper::command().debug_assert();
        let a = parse(&[
            "--duration",
            "10",
            "7",
            "3",
            "123",
            "aggregation-xor",
            "--nstates",
            "1",
            "--s0",
            "1",
        ])
        .unwrap();
        assert_eq!(a.duration, Some(10.0));
        let call = a.call().unwrap();
        assert_eq!((call.seed, call.instance), ("123", "aggregation-xor"));
        assert_eq!(call.switches, ["--nstates", "1", "--s0", "1"]);
        // Switches that look like this command's options stay switches.
        let a = parse(&["1", "1", "5", "foraging", "--robots", "3", "--s0", "1"]).unwrap();
        assert_eq!(
            (a.robots, a.call().unwrap().switches.len()),
            (DEFAULT_ROBOTS, 4)
        );
        let a = parse(&["1", "1", "5", "foraging", "--help"]).unwrap();
        assert_eq!(a.call().unwrap().switches, ["--help"]);
        assert!(parse(&["--robots", "3"]).is_err());
    }

    #[test]
    fn the_cost_is_the_negated_score_of_the_run_with_irace_s_seed() {
        let argv = |seed: &'static str| {
            parse(&[
                "--robots",
                "5",
                "--duration",
                "5",
                "1",
                "1",
                seed,
                "aggregation-xor",
                "--nstates",
                "1",
                "--s0",
                "0",
                "--rwm0",
                "50",
            ])
            .unwrap()
        };
        let c = cost(&argv("9")).unwrap();
        assert!((-1.0..=0.0).contains(&c), "{c}");
        assert_eq!(c.to_bits(), cost(&argv("9")).unwrap().to_bits());
        let mission = mission_spec(MissionId::from_name("aggregation-xor").unwrap(), 5, 5.0);
        let key = EvalKey {
            control: pfsm_control("--nstates 1 --s0 0 --rwm0 50", false, None, "x").unwrap(),
            mission: mission.unwrap(),
            model: ModelName::Design.params(),
            seed: 9,
        };
        let score = evaluate(&key).unwrap().score;
        assert_eq!(c, if score == 0.0 { 0.0 } else { -score });
        assert_ne!(c.to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn a_minimised_mission_costs_its_score_and_a_mission_file_is_an_instance() {
        let argv = |instance: &str| {
            let owned: Vec<String> = ["--robots", "5", "--duration", "5", "1", "1", "9", instance]
                .iter()
                .map(|s| s.to_string())
                .chain(["--nstates", "1", "--s0", "0", "--rwm0", "50"].map(String::from))
                .collect();
            let refs: Vec<&str> = owned.iter().map(String::as_str).collect();
            parse(&refs).unwrap()
        };
        let spc = cost(&argv("spc")).unwrap();
        assert!((0.0..=20.625).contains(&spc), "{spc}");
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("spc-copy.toml");
        let text = MissionId::from_name("spc").unwrap().file_text().unwrap();
        std::fs::write(&file, text.replace("name = \"spc\"", "name = \"spc-copy\"")).unwrap();
        let copy = cost(&argv(file.to_str().unwrap())).unwrap();
        assert_eq!(copy.to_bits(), spc.to_bits());
    }

    #[test]
    fn bad_input_names_what_is_wrong() {
        let err = |argv: &[&str]| cost(&parse(argv).unwrap()).unwrap_err();
        let cases: [(&[&str], &str); 7] = [
            (&["1", "1", "x"], "3 argument(s) given, expected at least 4"),
            (&["1", "1", "x", "foraging", "--nstates", "1"], "seed `x`"),
            (
                &["1", "1", "4", "./Instances/foraging", "--nstates", "1"],
                "trainInstancesDir",
            ),
            (&["1", "1", "4", "foraging"], "no configuration switches"),
            (
                &["1", "1", "4", "foraging", "--nstates", "1", "--s0", "0"],
                "configuration `--nstates 1 --s0 0`",
            ),
            (
                &[
                    "--modules",
                    "no-such.json",
                    "1",
                    "1",
                    "4",
                    "foraging",
                    "--nstates",
                    "1",
                ],
                "no-such.json",
            ),
            (
                &[
                    "--duration",
                    "0.05",
                    "1",
                    "1",
                    "4",
                    "foraging",
                    "--nstates",
                    "1",
                ],
                "--duration",
            ),
        ];
        for (argv, needle) in cases {
            let e = err(argv);
            assert_eq!(e.code, 2, "{argv:?}");
            assert!(e.message.contains(needle), "{argv:?}: {}", e.message);
        }
        assert!(
            err(&["1", "1", "4", "mars", "--nstates", "1"])
                .message
                .contains("allowed: aggregation-xor")
        );
    }
}
