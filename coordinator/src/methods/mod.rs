//! The design methods: the closed set of methods ([`Method`]), each with its typed options
//! ([`MethodOptions`]), and from a job spec to the optimizer that runs it ([`optimizer`]). This is
//! the one place that knows which grammar and which algorithm a method stands for, so the
//! embedded CLI, the service, the store and the study build identical optimizers from identical
//! specs.

mod build;

pub use build::{BoxedOptimizer, chocolate_decoder, evostick_decoder, optimizer};

use crate::engine::JobSpec;
use crate::evo::EvoOptions;
use crate::irace::iterated::{RacingOptions, TestKind};
use crate::modules::pipeline::ModulePlan;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A design method.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// AutoMoDe-Chocolate: iterated racing over the Chocolate grammar.
    Chocolate,
    /// EvoStick: an evolutionary algorithm over perceptron weights.
    Evostick,
    /// AutoMoDe-Arlequin: iterated racing over PFSMs whose states run neural modules.
    Arlequin,
    /// Arlequin's module generation (EvoStick designs per behaviour), a job of the service.
    Modules,
}

impl Method {
    /// Every method, in the order errors and listings name them.
    pub const ALL: [Method; 4] = [
        Method::Chocolate,
        Method::Evostick,
        Method::Arlequin,
        Method::Modules,
    ];

    /// The methods that design control software for a mission (`design`, studies).
    pub const DESIGN: [Method; 3] = [Method::Chocolate, Method::Evostick, Method::Arlequin];

    /// The method's name (CLI, wire, store).
    pub fn name(self) -> &'static str {
        match self {
            Method::Chocolate => "chocolate",
            Method::Evostick => "evostick",
            Method::Arlequin => "arlequin",
            Method::Modules => "modules",
        }
    }

    /// The method named `name`; the error names it and lists every method.
    pub fn from_name(name: &str) -> Result<Method, String> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| format!("unknown method `{name}`; allowed: {}", names(&Method::ALL)))
    }

    /// The design method named `name` (one of [`Method::DESIGN`]); the error names it and lists
    /// what is allowed.
    pub fn design_from_name(name: &str) -> Result<Method, String> {
        match Method::from_name(name)? {
            Method::Modules => Err(format!(
                "`modules` is not a design method (module sets are made by `arlequin modules \
                 generate`, or `submit --method modules`); allowed: {}",
                names(&Method::DESIGN)
            )),
            m => Ok(m),
        }
    }

    /// Whether the method races PFSMs (and so takes racing options).
    pub fn is_racing(self) -> bool {
        matches!(self, Method::Chocolate | Method::Arlequin)
    }
}

impl Method {
    /// The budgets `method` accepts: the smallest one and the step (for `modules`, per EvoStick
    /// design). The racing methods' minimum is irace's for their grammar; EvoStick's budget is
    /// whole generations.
    pub fn budget_rule(self) -> (u64, u64) {
        let generation = {
            let o = EvoOptions::default();
            (o.population * o.runs_per_individual) as u64
        };
        let racing = |space: crate::space::ParamSpace| {
            RacingOptions::default().minimum_budget(space.non_fixed_count().max(1))
        };
        match self {
            Method::Chocolate => (racing(crate::space::grammar::chocolate()), 1),
            Method::Arlequin => (racing(crate::space::grammar::arlequin()), 1),
            Method::Evostick | Method::Modules => (generation, generation),
        }
    }

    /// The wire spec's fields the method takes beside method, budget and seed.
    pub fn fields(self) -> &'static [&'static str] {
        match self {
            Method::Chocolate => &["mission", "robots", "duration_s", "non_elitist", "test"],
            Method::Arlequin => &[
                "mission",
                "robots",
                "duration_s",
                "non_elitist",
                "test",
                "modules",
            ],
            Method::Evostick => &["mission", "robots", "duration_s"],
            Method::Modules => &["robots", "duration_s", "designs", "reevaluations"],
        }
    }
}

/// `a, b, c` of some methods' names.
pub fn names(methods: &[Method]) -> String {
    methods
        .iter()
        .map(|m| m.name())
        .collect::<Vec<_>>()
        .join(", ")
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Options of EvoStick jobs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct EvoJobOptions {
    /// Evolution settings.
    pub evo: EvoOptions,
}

/// Options of Arlequin jobs: the racing settings and the six modules' weights (part of the job's
/// identity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArlequinJobOptions {
    /// Iterated racing settings.
    pub racing: RacingOptions,
    /// The 50 weights of each module, by behaviour id.
    pub modules: Vec<Vec<f64>>,
}

/// Options of Chocolate jobs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct RacingJobOptions {
    /// Iterated racing settings.
    pub racing: RacingOptions,
}

/// A method with its options: what a job runs.
#[derive(Debug, Clone, PartialEq)]
pub enum MethodOptions {
    /// Chocolate and its racing settings.
    Chocolate(RacingJobOptions),
    /// EvoStick and its evolution settings.
    Evostick(EvoJobOptions),
    /// Arlequin, its racing settings and modules.
    Arlequin(ArlequinJobOptions),
    /// A module generation and its plan.
    Modules(ModulePlan),
}

impl MethodOptions {
    /// The method.
    pub fn method(&self) -> Method {
        match self {
            MethodOptions::Chocolate(_) => Method::Chocolate,
            MethodOptions::Evostick(_) => Method::Evostick,
            MethodOptions::Arlequin(_) => Method::Arlequin,
            MethodOptions::Modules(_) => Method::Modules,
        }
    }

    /// The options as the store keeps them (the JSON object of the method's options type).
    pub fn to_value(&self) -> serde_json::Value {
        match self {
            MethodOptions::Chocolate(o) => serde_json::to_value(o),
            MethodOptions::Evostick(o) => serde_json::to_value(o),
            MethodOptions::Arlequin(o) => serde_json::to_value(o),
            MethodOptions::Modules(o) => serde_json::to_value(o),
        }
        .expect("method options always serialize")
    }

    /// The options of `method` from their stored JSON; the error names the method.
    pub fn from_value(method: Method, value: &serde_json::Value) -> Result<Self, String> {
        let v = value.clone();
        let options = match method {
            Method::Chocolate => serde_json::from_value(v).map(MethodOptions::Chocolate),
            Method::Evostick => serde_json::from_value(v).map(MethodOptions::Evostick),
            Method::Arlequin => serde_json::from_value(v).map(MethodOptions::Arlequin),
            Method::Modules => serde_json::from_value(v).map(MethodOptions::Modules),
        };
        options.map_err(|e| format!("invalid options for method {method}: {e}"))
    }

    /// The racing settings of a racing method.
    pub fn racing(&self) -> Option<&RacingOptions> {
        match self {
            MethodOptions::Chocolate(o) => Some(&o.racing),
            MethodOptions::Arlequin(o) => Some(&o.racing),
            _ => None,
        }
    }

    /// The modules' weights of an Arlequin job.
    pub fn modules(&self) -> Option<&[Vec<f64>]> {
        match self {
            MethodOptions::Arlequin(o) => Some(&o.modules),
            _ => None,
        }
    }
}

/// What a design asks for, as the CLI and the service receive it.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignRequest {
    /// The method (one of [`Method::DESIGN`]).
    pub method: Method,
    /// The mission.
    pub mission: sim_core::MissionSpec,
    /// Budget in runs.
    pub budget: u64,
    /// Seed of the design.
    pub seed: u64,
    /// Racing methods: non-elitist racing.
    pub non_elitist: bool,
    /// Racing methods: the statistical test.
    pub test: TestKind,
    /// Arlequin: the 50 weights of each of the six modules.
    pub modules: Option<Vec<Vec<f64>>>,
}

/// The job spec of a design request, with the design model: the one construction shared by
/// `arlequin design`, the service and the study, so that equal requests give equal specs (and
/// results). The error names the field (`method`, `modules`) and what is allowed.
pub fn job_spec(request: &DesignRequest) -> Result<JobSpec, String> {
    let racing = RacingOptions {
        elitist: !request.non_elitist,
        test: request.test,
        ..RacingOptions::default()
    };
    let options = match (request.method, &request.modules) {
        (Method::Modules, _) => {
            return Err(format!(
                "method: `modules` generates a module set, it does not design for a mission; \
                 design methods: {}",
                names(&Method::DESIGN)
            ));
        }
        (Method::Arlequin, None) => {
            return Err("modules: method arlequin needs a module set (six modules)".to_owned());
        }
        (Method::Arlequin, Some(modules)) => MethodOptions::Arlequin(ArlequinJobOptions {
            racing,
            modules: modules.clone(),
        }),
        (method, Some(_)) => {
            return Err(format!(
                "modules: only method arlequin takes modules, not {method}"
            ));
        }
        (Method::Evostick, None) => MethodOptions::Evostick(EvoJobOptions::default()),
        (Method::Chocolate, None) => MethodOptions::Chocolate(RacingJobOptions { racing }),
    };
    Ok(JobSpec {
        options,
        mission: request.mission,
        model: sim_core::ModelParams::DESIGN,
        budget: request.budget,
        seed: request.seed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_errors_list_every_method() {
        for m in Method::ALL {
            assert_eq!(Method::from_name(m.name()), Ok(m));
            assert_eq!(serde_json::to_value(m).unwrap(), m.name());
        }
        let e = Method::from_name("irace").unwrap_err();
        assert!(e.contains("chocolate, evostick, arlequin, modules"), "{e}");
    }

    #[test]
    fn options_keep_their_stored_json() {
        let o = MethodOptions::Chocolate(RacingJobOptions::default());
        let v = o.to_value();
        assert_eq!(MethodOptions::from_value(Method::Chocolate, &v).unwrap(), o);
        assert!(v["racing"]["test"] == "FTest", "{v}");
        let e = MethodOptions::from_value(Method::Evostick, &serde_json::json!(3)).unwrap_err();
        assert!(e.contains("method evostick"), "{e}");
    }
}
