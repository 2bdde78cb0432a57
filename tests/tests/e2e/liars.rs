//! Lying workers do not change a design: with a liar (NaN, error, empty, wrong model version,
//! wrong step count, out-of-range score, a plausible but wrong score, silence, a stream dropped
//! mid-batch) connected before an honest `arlequin-worker`, the job finishes with the embedded
//! design's exact result; the liars whose results are refused are quarantined and their name
//! refused, the plausible liar is found by re-execution (at 100 % and at the default 1 %) and
//! quarantined, the silent one is dropped and the deserter's tasks are re-queued.

use super::cluster::{self, Coordinator, Worker};
use super::liar_worker::{self, End, Liar, Lie, Report};
use proto::v1;
use std::process::Command;
use std::time::{Duration, Instant};

/// A small design with enough runs for every liar to get tasks (the smallest elitist Chocolate
/// budget is 1350): 4 robots for 3 s take milliseconds a run.
pub(crate) const BUDGET: u64 = 1350;
pub(crate) const SEED: u64 = 7;
pub(crate) const ROBOTS: u32 = 4;
const DURATION_S: f64 = 3.0;
pub(crate) const MISSION: &str = "aggregation-xor";
const LIAR: &str = "liar";
pub(crate) const JOB_TIMEOUT: Duration = Duration::from_secs(120);
/// Refused results after which the coordinator quarantines a worker (`DispatchConfig`).
const MAX_FAULTS: usize = 3;

pub(crate) fn spec() -> v1::JobSpec {
    v1::JobSpec {
        method: "chocolate".into(),
        mission: MISSION.into(),
        robots: ROBOTS,
        duration_s: DURATION_S,
        budget: BUDGET,
        seed: SEED,
        ..Default::default()
    }
}

/// What defines a design: (text, mean, runs) of every elite, and the budget used.
pub(crate) type Design = (Vec<(String, f64, u64)>, u64);

pub(crate) fn design_of(r: &v1::JobResult) -> Design {
    let elites = r.elites.iter();
    let elites = elites.map(|e| (e.text.clone(), e.mean_score, e.runs));
    (elites.collect(), r.budget_used)
}

/// The same design run by `arlequin design` (embedded), computed once per test binary.
pub(crate) fn embedded() -> &'static Design {
    static DESIGN: std::sync::OnceLock<Design> = std::sync::OnceLock::new();
    DESIGN.get_or_init(|| design_embedded(None).0)
}

/// Runs the design with `arlequin design` (on `store` if given): the design and its report.
pub(crate) fn design_embedded(store: Option<&std::path::Path>) -> (Design, serde_json::Value) {
    let mut command = Command::new(tests::arlequin_bin());
    command
        .args(["design", "--method", "chocolate", "--mission", MISSION])
        .args(["--budget", &BUDGET.to_string(), "--seed", &SEED.to_string()])
        .args(["--robots", &ROBOTS.to_string(), "--duration", "3"])
        .args(["--assess", "0", "--threads", "2", "--json"]);
    if let Some(store) = store {
        command.arg("--store").arg(store);
    }
    let out = command.output().expect("arlequin design runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let elite = |e: &serde_json::Value| {
        (
            e["fsm"].as_str().expect("fsm").to_owned(),
            e["race_mean"].as_f64().expect("mean"),
            e["race_runs"].as_u64().expect("runs"),
        )
    };
    let elites = r["elites"].as_array().expect("elites");
    let used = r["budget_used"].as_u64().expect("budget_used");
    ((elites.iter().map(elite).collect(), used), r)
}

/// Prints the tail of the coordinator's log if the test fails while it is alive.
pub(crate) struct LogOnPanic<'a>(pub(crate) &'a Coordinator);

impl Drop for LogOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            let log = self.0.log_text();
            let lines: Vec<&str> = log.lines().collect();
            let tail = lines[lines.len().saturating_sub(60)..].join("\n");
            eprintln!("coordinator log (tail):\n{tail}");
        }
    }
}

/// Polls `done` every 20 ms until it holds; panics after `within`.
pub(crate) fn wait_until(what: &str, within: Duration, mut done: impl FnMut() -> bool) {
    let started = Instant::now();
    while !done() {
        assert!(started.elapsed() < within, "not within {within:?}: {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The coordinator's log lines about `worker` (its `worker=ID` field) that contain `text`.
fn lines_of<'a>(log: &'a str, worker: u64, text: &str) -> Vec<&'a str> {
    log.lines()
        .filter(|l| l.contains(text) && cluster::last_field(l, "worker") == Some(worker))
        .collect()
}

/// Runs the design with `lie`'s liar and one honest worker; checks the result equals the
/// embedded design's; returns the liar's report and id, the coordinator's log and the
/// coordinator (still serving).
fn run(lie: Lie, serve: &[&str]) -> (Report, u64, String, Coordinator) {
    let expected = embedded();
    let dir = tempfile::tempdir().expect("temp dir");
    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", serve);
    let guard = LogOnPanic(&coordinator);
    let url = coordinator.url();
    // The liar first: the dispatcher fills workers in the order they connected.
    let liar = Liar::start(&url, LIAR, lie);
    let id = liar.worker_id;
    let _honest = Worker::start(dir.path(), &url, 2, &["--name", "honest"]);
    wait_until("both workers connected", Duration::from_secs(30), || {
        coordinator.log_text().matches("worker connected").count() >= 2
    });
    let result = cluster::runtime().block_on(async {
        let mut client = cluster::client(&url).await;
        let id = cluster::submit(&mut client, spec()).await;
        cluster::wait_result(&mut client, id, JOB_TIMEOUT).await
    });
    // A quarantined, silent or deserting liar's session has ended (or is about to).
    let report = liar.finish(Duration::from_secs(15));
    assert_eq!(&design_of(&result), expected, "{lie:?}: {report:?}");
    assert!(report.tasks > 0, "{lie:?}: the liar got no task");
    drop(guard);
    (report, id, coordinator.log_text(), coordinator)
}

/// A liar whose results are refused: every lie it told is refused, up to the quarantine; with
/// 3 it is quarantined, told so on its stream, and its name is refused afterwards.
fn check_refused(lie: Lie) {
    let (report, id, log, coordinator) = run(lie, &[]);
    let _guard = LogOnPanic(&coordinator);
    let refused = lines_of(&log, id, "result refused");
    assert_eq!(
        refused.len(),
        report.lies.min(MAX_FAULTS),
        "{lie:?}: {report:?}"
    );
    assert!(
        refused.iter().all(|l| l.contains(lie.needle())),
        "{refused:#?}"
    );
    if report.lies < MAX_FAULTS {
        // The job finished before the liar had lied 3 times: refused, not quarantined.
        assert!(lines_of(&log, id, "quarantined").is_empty(), "{lie:?}");
        return;
    }
    match &report.end {
        End::Status(s) => {
            assert_eq!(s.code(), tonic::Code::Unavailable, "{s:?}");
            let says = format!("quarantined after {MAX_FAULTS} refused results; the last: ");
            assert!(s.message().contains(&says), "{s:?}");
            assert!(s.message().contains(lie.needle()), "{s:?}");
        }
        other => panic!("{lie:?}: the quarantined liar's session ended as {other:?}"),
    }
    assert_eq!(lines_of(&log, id, "worker dropped: quarantined").len(), 1);
    // Its name is refused now, with the reason.
    let again = cluster::runtime().block_on(liar_worker::connect(&coordinator.url(), LIAR));
    let status = again.err().expect("the quarantined name is refused");
    assert_eq!(status.code(), tonic::Code::PermissionDenied, "{status:?}");
    assert!(status.message().contains("quarantined"), "{status:?}");
}

/// A liar that never answers, or leaves: dropped with its tasks re-queued.
fn check_dropped(lie: Lie, ended: impl Fn(&End) -> bool) {
    let (report, id, log, coordinator) = run(lie, &[]);
    let _guard = LogOnPanic(&coordinator);
    assert!(ended(&report.end), "{lie:?}: {report:?}");
    assert_eq!(report.lies, 0);
    let dropped = lines_of(&log, id, "worker dropped");
    assert_eq!(dropped.len(), 1, "{dropped:#?}");
    assert!(dropped[0].contains(lie.needle()), "{dropped:#?}");
    // It held every task it got (the first batch) until then.
    let requeued = cluster::last_field(dropped[0], "requeued");
    assert_eq!(requeued, Some(report.tasks as u64), "{dropped:#?}");
    assert!(lines_of(&log, id, "result refused").is_empty());
}

#[test]
fn a_nan_score_is_refused_and_its_worker_quarantined() {
    check_refused(Lie::NanScore);
}

#[test]
fn an_error_outcome_is_refused_and_its_worker_quarantined() {
    check_refused(Lie::Error);
}

#[test]
fn an_empty_outcome_is_refused_and_its_worker_quarantined() {
    check_refused(Lie::Empty);
}

#[test]
fn a_wrong_model_version_is_refused_and_its_worker_quarantined() {
    check_refused(Lie::WrongModel);
}

#[test]
fn a_wrong_step_count_is_refused_and_its_worker_quarantined() {
    check_refused(Lie::WrongTicks);
}

#[test]
fn an_out_of_range_score_is_refused_and_its_worker_quarantined() {
    check_refused(Lie::OutOfRange);
}

/// The plausible liar with verification at `fraction`: the design is the embedded one, and the
/// liar is quarantined for a result that differs from its re-execution, its name refused. It
/// lies from its first result, so (P = ceil(1/F)) the re-execution of a result of rank at most
/// P finds it, unless it is found earlier, re-executing an honest worker's result.
fn check_verified(fraction: &str, period: u64) {
    let (report, id, log, coordinator) = run(Lie::WrongScore, &["--verify-fraction", fraction]);
    let _guard = LogOnPanic(&coordinator);
    assert!(report.lies > 0, "{report:?}");
    match &report.end {
        End::Status(s) => {
            assert_eq!(s.code(), tonic::Code::Unavailable, "{s:?}");
            assert!(s.message().contains("quarantined: "), "{s:?}");
            assert!(s.message().contains("differs from"), "{s:?}");
        }
        other => panic!("the plausible liar's session ended as {other:?}"),
    }
    let dropped = lines_of(&log, id, "worker dropped: quarantined");
    assert_eq!(dropped.len(), 1, "{dropped:#?}");
    let rank = dropped[0]
        .split("(its result ")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .map(|r| r.parse::<u64>().expect("a rank"));
    match rank {
        Some(rank) => assert!(rank <= period, "found at its result {rank}: {dropped:#?}"),
        None => assert!(
            dropped[0].contains("its re-execution of key"),
            "{dropped:#?}"
        ),
    }
    assert!(
        lines_of(&log, id, "result refused").is_empty(),
        "every check admits it"
    );
    let again = cluster::runtime().block_on(liar_worker::connect(&coordinator.url(), LIAR));
    let status = again.err().expect("the quarantined name is refused");
    assert_eq!(status.code(), tonic::Code::PermissionDenied, "{status:?}");
}

#[test]
fn a_plausible_liar_never_changes_a_result_with_every_result_verified() {
    check_verified("1", u64::MAX);
}

#[test]
fn a_plausible_liar_is_found_within_the_bound_at_the_default_fraction() {
    check_verified("0.01", 100);
}

#[test]
fn a_silent_worker_is_dropped_and_its_tasks_requeued() {
    check_dropped(Lie::Silence, |end| {
        matches!(end, End::Status(s) if s.code() == tonic::Code::Unavailable
            && s.message().contains("silent for longer than the worker timeout"))
    });
}

#[test]
fn a_worker_leaving_mid_batch_has_its_tasks_requeued() {
    check_dropped(Lie::Disconnect, |end| matches!(end, End::Dropped));
}

/// Each lie breaks the rule it is named for, by the coordinator's own check, and the answer
/// it is made from passes it: the cases above test what they claim.
#[test]
fn each_lie_breaks_exactly_the_coordinators_rule_it_names() {
    use coordinator::service::faults::check_result;
    let mut mission = sim_core::MissionSpec::new(sim_core::MissionId::AggregationXor);
    mission.robots = ROBOTS;
    let wire = proto::convert::mission_to_wire(&mission);
    let honest = Some(v1::task_result::Outcome::Evaluation(
        liar_worker::plausible(&wire),
    ));
    assert!(check_result(&mission, honest).is_ok());
    let fsm = sim_core::controllers::pfsm::parse_config("--nstates 1 --s0 1").expect("valid");
    let key = sim_core::EvalKey {
        control: sim_core::ControlSoftware::Fsm(fsm),
        mission,
        model: sim_core::ModelParams::DESIGN,
        seed: SEED,
    };
    let wire_key = proto::convert::key_to_wire(&key);
    // The plausible lie passes every check of a single result, yet is not the true one.
    let truth = sim_core::evaluate(&key).expect("evaluates");
    let lie = Lie::WrongScore.outcome(&wire_key);
    let Some(v1::task_result::Outcome::Evaluation(wrong)) = &lie else {
        panic!("{lie:?}")
    };
    assert_ne!(wrong.score.to_bits(), truth.score.to_bits());
    assert!((wrong.score - truth.score).abs() <= 1.0 / f64::from(ROBOTS) + 1e-12);
    assert_eq!(wrong.ticks, truth.ticks);
    assert!(check_result(&mission, lie).is_ok());
    let lies = [
        Lie::NanScore,
        Lie::Error,
        Lie::Empty,
        Lie::WrongModel,
        Lie::WrongTicks,
        Lie::OutOfRange,
    ];
    for lie in lies {
        assert!(lie.answers());
        let why = check_result(&mission, lie.outcome(&wire_key)).expect_err("refused");
        assert!(why.contains(lie.needle()), "{lie:?}: {why}");
    }
    assert!(!Lie::Silence.answers() && !Lie::Disconnect.answers());
}
