//! Integration tests of the job engine, the sled store and the local evaluator: determinism,
//! reuse, resumption after a cancellation or a crash mid-batch, refusal of foreign stores and
//! record round trips.

use coordinator::engine::{self, EngineError, EngineOutcome, JobSpec};
use coordinator::evaluator::{Evaluator, EvaluatorError, LocalEvaluator, Origin, ResultSender};
use coordinator::methods::{EvoJobOptions, MethodOptions};
use coordinator::optimizer::{Ask, Candidate, DesignResult, Elite, Optimizer, Progress, Task};
use coordinator::store::{JobStatus, Store};
use sim_core::controllers::pfsm::parse_config;
use sim_core::rng::{Rng, Stream};
use sim_core::{ControlSoftware, EvalKey, MissionId, MissionSpec, ModelParams};
use std::future::Future;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

const GENERATIONS: u32 = 4;
const PER_GENERATION: u64 = 4;
const SEEDS: [u64; 3] = [11, 12, 13];
/// Tasks asked by one complete design: 4 generations x 4 candidates x 3 seeds.
const TASKS: u64 = GENERATIONS as u64 * PER_GENERATION * SEEDS.len() as u64;

mod failures;

/// Random search with elitism: each generation proposes the best so far again (under a new id,
/// so its evaluations are reused from the store) and three random PFSMs, each on 3 seeds.
pub(super) struct RandomSearch {
    seed: u64,
    generation: u32,
    next_id: u64,
    batch: Option<(Vec<Candidate>, Vec<Task>)>,
    best: Option<(Candidate, f64)>,
    budget_used: u64,
}

impl RandomSearch {
    pub(super) fn new(spec: &JobSpec) -> RandomSearch {
        RandomSearch {
            seed: spec.seed,
            generation: 0,
            next_id: 0,
            batch: None,
            best: None,
            budget_used: 0,
        }
    }

    fn candidate(&mut self, text: String) -> Candidate {
        let id = self.next_id;
        self.next_id += 1;
        let control = ControlSoftware::Fsm(parse_config(&text).unwrap());
        Candidate { id, control, text }
    }

    fn propose(&mut self) -> Vec<Candidate> {
        let mut rng = Rng::stream(self.seed, Stream::Model, u64::from(self.generation));
        let mut out = Vec::new();
        if let Some((best, _)) = self.best.clone() {
            out.push(self.candidate(best.text));
        }
        while (out.len() as u64) < PER_GENERATION {
            let text = match rng.uniform_int(0, 3) {
                0 => format!("--nstates 1 --s0 0 --rwm0 {}", rng.uniform_int(1, 101)),
                1 => format!(
                    "--nstates 2 --s0 0 --rwm0 {} --n0 1 --n0x0 0 --c0x0 0 --p0x0 {} --s1 1",
                    rng.uniform_int(1, 101),
                    rng.uniform_int(0, 100) as f64 / 100.0
                ),
                _ => format!("--nstates 1 --s0 4 --att0 {}", rng.uniform_int(1, 6)),
            };
            out.push(self.candidate(text));
        }
        out
    }
}

impl Optimizer for RandomSearch {
    fn ask(&mut self) -> Ask {
        if self.generation == GENERATIONS {
            let (best, mean) = self.best.clone().unwrap();
            return Ask::Done(DesignResult {
                elites: vec![Elite {
                    candidate: best,
                    mean_score: mean,
                    runs: SEEDS.len() as u64,
                }],
                budget_used: self.budget_used,
            });
        }
        if self.batch.is_none() {
            let candidates = self.propose();
            let tasks = candidates
                .iter()
                .flat_map(|c| {
                    SEEDS.map(|seed| Task {
                        candidate: c.id,
                        seed,
                    })
                })
                .collect();
            self.batch = Some((candidates, tasks));
        }
        let (new_candidates, tasks) = self.batch.clone().unwrap();
        Ask::Evaluate {
            new_candidates,
            tasks,
        }
    }

    fn tell(&mut self, scores: &[f64]) {
        let (candidates, _) = self.batch.take().unwrap();
        for (c, s) in candidates.into_iter().zip(scores.chunks(SEEDS.len())) {
            let mean = s.iter().sum::<f64>() / s.len() as f64;
            if self.best.as_ref().is_none_or(|(_, m)| mean > *m) {
                self.best = Some((c, mean));
            }
        }
        self.budget_used += scores.len() as u64;
        self.generation += 1;
    }

    fn progress(&self) -> Progress {
        Progress {
            budget_used: self.budget_used,
            budget: TASKS,
            iteration: self.generation,
            best_mean: self.best.as_ref().map(|(_, m)| *m),
            ..Progress::default()
        }
    }
}

/// Counts the keys it is asked to simulate; with `limit`, simulates only that many in total
/// and then fails like a crash in the middle of a batch.
pub(super) struct Counting {
    inner: LocalEvaluator,
    simulated: AtomicUsize,
    limit: Option<usize>,
}

impl Counting {
    pub(super) fn new(limit: Option<usize>) -> Counting {
        Counting {
            inner: LocalEvaluator::new(2).unwrap(),
            simulated: AtomicUsize::new(0),
            limit,
        }
    }
}

impl Evaluator for Counting {
    fn evaluate(
        &self,
        mut keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> impl Future<Output = Result<(), EvaluatorError>> + Send {
        let done = self.simulated.load(Ordering::SeqCst);
        let allowed = self.limit.map_or(keys.len(), |l| l.saturating_sub(done));
        let crash = allowed < keys.len();
        keys.truncate(allowed);
        self.simulated.fetch_add(keys.len(), Ordering::SeqCst);
        let run = self.inner.evaluate(keys, results);
        async move {
            run.await?;
            if crash {
                return Err(EvaluatorError("simulated crash".into()));
            }
            Ok(())
        }
    }
}

/// The spec names the job in the store; its runs come from the random search optimizer here.
pub(super) fn spec() -> JobSpec {
    JobSpec {
        options: MethodOptions::Evostick(EvoJobOptions::default()),
        mission: MissionSpec {
            ticks: 100,
            robots: 5,
            ..MissionSpec::new(MissionId::AggregationXor)
        },
        model: ModelParams::DESIGN,
        budget: TASKS,
        seed: 2024,
    }
}

pub(super) async fn design(
    store: &Store,
    job: u64,
    evaluator: &impl Evaluator,
    cancel: &AtomicBool,
    mut on_progress: impl FnMut(&Progress),
) -> Result<EngineOutcome, EngineError> {
    let spec = spec();
    let optimizer = RandomSearch::new(&spec);
    engine::run(
        job,
        &spec,
        optimizer,
        store,
        evaluator,
        cancel,
        &mut on_progress,
    )
    .await
}

/// A complete design on a fresh store.
async fn uninterrupted() -> (EngineOutcome, usize) {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let job = store.create_job(&spec()).unwrap();
    let counting = Counting::new(None);
    let out = design(&store, job, &counting, &AtomicBool::new(false), |_| {})
        .await
        .unwrap();
    (out, counting.simulated.load(Ordering::SeqCst))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_design_is_deterministic_and_recorded() {
    let (first, simulated) = uninterrupted().await;
    let (second, _) = uninterrupted().await;
    assert_eq!(first, second);
    assert_eq!(first.evaluated, simulated as u64);
    assert_eq!(first.evaluated + first.reused, TASKS);
    // The elite is proposed again each generation: its runs come from the store.
    assert!(first.reused >= (GENERATIONS as u64 - 1) * SEEDS.len() as u64);
    assert!(first.result.elites[0].mean_score > 0.0);

    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let job = store.create_job(&spec()).unwrap();
    let mut reports = 0;
    let out = design(
        &store,
        job,
        &Counting::new(None),
        &AtomicBool::new(false),
        |_| reports += 1,
    )
    .await
    .unwrap();
    assert!(reports >= GENERATIONS as usize);
    assert_eq!(store.evaluation_count() as u64, out.evaluated);
    let stored = store.job(job).unwrap().unwrap();
    assert_eq!(stored.status, JobStatus::Finished);
    assert_eq!(stored.result.as_ref(), Some(&out.result));
    assert_eq!(
        store.candidates(job).unwrap().len() as u64,
        GENERATIONS as u64 * PER_GENERATION
    );
    assert_eq!(store.progress(job).unwrap().unwrap().iteration, GENERATIONS);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_second_run_on_the_same_store_reuses_everything() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let job = store.create_job(&spec()).unwrap();
    let evaluator = Counting::new(None);
    let never = AtomicBool::new(false);
    let first = design(&store, job, &evaluator, &never, |_| {})
        .await
        .unwrap();
    let again = design(&store, job, &evaluator, &never, |_| {})
        .await
        .unwrap();
    assert_eq!(again.evaluated, 0);
    assert_eq!(again.reused, TASKS);
    assert_eq!(again.result, first.result);
    assert_eq!(store.job(job).unwrap().unwrap().status, JobStatus::Finished);
    assert_eq!(
        evaluator.simulated.load(Ordering::SeqCst) as u64,
        first.evaluated
    );

    // A second job with the same spec shares the evaluations: nothing is simulated again.
    let other = store.create_job(&spec()).unwrap();
    assert_ne!(other, job);
    let shared = design(&store, other, &evaluator, &never, |_| {})
        .await
        .unwrap();
    assert_eq!((shared.evaluated, shared.result), (0, first.result));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancelled_design_resumes_to_the_same_result() {
    let (full, _) = uninterrupted().await;
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let job = store.create_job(&spec()).unwrap();
    let cancel = AtomicBool::new(false);
    let first = Counting::new(None);
    let err = design(&store, job, &first, &cancel, |p| {
        if p.iteration >= 2 {
            cancel.store(true, Ordering::SeqCst);
        }
    })
    .await
    .unwrap_err();
    assert!(matches!(err, EngineError::Cancelled), "{err}");
    let first = first.simulated.load(Ordering::SeqCst) as u64;
    assert!(first > 0 && first < full.evaluated);
    assert_eq!(store.evaluation_count() as u64, first);
    assert_eq!(
        store.job(job).unwrap().unwrap().status,
        JobStatus::Cancelled
    );

    let resumed = design(
        &store,
        job,
        &Counting::new(None),
        &AtomicBool::new(false),
        |_| {},
    )
    .await
    .unwrap();
    assert_eq!(resumed.result, full.result);
    assert_eq!(first + resumed.evaluated, full.evaluated);
    assert_eq!(store.job(job).unwrap().unwrap().status, JobStatus::Finished);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_crash_mid_batch_loses_no_flushed_evaluation() {
    let (full, _) = uninterrupted().await;
    let dir = tempfile::tempdir().unwrap();
    let job;
    let limit = 17; // in the middle of the second generation
    {
        let store = Store::open(dir.path()).unwrap();
        job = store.create_job(&spec()).unwrap();
        let err = design(
            &store,
            job,
            &Counting::new(Some(limit)),
            &AtomicBool::new(false),
            |_| {},
        )
        .await
        .unwrap_err();
        assert!(matches!(err, EngineError::Evaluator(_)), "{err}");
        assert_eq!(store.evaluation_count(), limit);
        assert_eq!(store.job(job).unwrap().unwrap().status, JobStatus::Running);
    } // "process exit": the store is closed and reopened.
    let store = Store::open(dir.path()).unwrap();
    assert_eq!(store.evaluation_count(), limit);
    let resumed = design(
        &store,
        job,
        &Counting::new(None),
        &AtomicBool::new(false),
        |_| {},
    )
    .await
    .unwrap();
    assert_eq!(resumed.result, full.result);
    assert_eq!(limit as u64 + resumed.evaluated, full.evaluated);
}

/// Delivers one result every 25 ms, so that a batch spans several flush intervals.
struct Slow;

impl Evaluator for Slow {
    async fn evaluate(
        &self,
        keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> Result<(), EvaluatorError> {
        for (i, key) in keys.iter().enumerate() {
            tokio::time::sleep(std::time::Duration::from_millis(25)).await;
            let _ = results.send((i, sim_core::evaluate(key), Origin::Local));
        }
        Ok(())
    }
}

#[tokio::test]
async fn results_are_flushed_and_reported_during_a_batch() {
    let (full, _) = uninterrupted().await;
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let job = store.create_job(&spec()).unwrap();
    let mut reports = Vec::new();
    let out = design(&store, job, &Slow, &AtomicBool::new(false), |p| {
        reports.push((p.budget_used, store.evaluation_count()))
    })
    .await
    .unwrap();
    assert_eq!(out, full);
    let batch = PER_GENERATION * SEEDS.len() as u64;
    // Some report came from inside the first batch, after a periodic flush.
    assert!(
        reports.iter().any(|&(used, n)| used < batch && n > 0),
        "{reports:?}"
    );
    assert!(reports.windows(2).all(|w| w[0].0 <= w[1].0), "{reports:?}");
}

#[test]
fn the_engine_future_can_be_spawned() {
    fn assert_send<T: Send>(_: T) {}
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let evaluator = LocalEvaluator::new(1).unwrap();
    let (spec, never) = (spec(), AtomicBool::new(false));
    let optimizer = RandomSearch::new(&spec);
    assert_send(engine::run(
        1,
        &spec,
        optimizer,
        &store,
        &evaluator,
        &never,
        |_| {},
    ));
}
