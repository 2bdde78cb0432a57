//! The simulated workers of `arlequin bench --service --simulated-workers`: a child process
//! that opens one gRPC connection and one `Work.Session` stream per simulated worker, says
//! hello with one slot, and answers each task after a delay drawn (seeded) from measured run
//! times, with an evaluation the coordinator accepts (the mission's ticks, this build's model
//! version, a score the mission admits: `ScoreRule::pseudo_score`, as `arlequin-worker
//! --trivial` does). It measures each slot's idle gap, from a result sent to the next task
//! received, and prints one JSON summary when every stream has ended. The readings of
//! `/proc` that both processes report (CPU time, memory, limits, load) are here too.

use super::CliError;
use super::bench_service::fail;
use proto::v1;
use proto::v1::coordinator_message::Kind as In;
use proto::v1::worker_message::Kind as Out;
use serde::{Deserialize, Serialize};
use sim_core::missions::ScoreRule;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::time::Instant;
use tokio_stream::wrappers::ReceiverStream;

/// What the child is asked to do (written by the parent as a JSON file).
#[derive(Debug, Serialize, Deserialize)]
pub struct Plan {
    /// The coordinator's Work endpoint.
    pub url: String,
    /// Connections to open, one slot each.
    pub connections: u32,
    /// The empirical delays to draw from, microseconds.
    pub delays_us: Vec<u64>,
}

/// What the child measured.
#[derive(Debug, Default, Serialize, Deserialize)]
pub struct Summary {
    /// Connections the coordinator welcomed.
    pub welcomed: u32,
    /// Tasks answered.
    pub answered: u64,
    /// Idle gaps measured (result sent to next task received on the same slot).
    pub gaps: u64,
    /// Their median, ms.
    pub gap_median_ms: f64,
    /// Their 99th percentile, ms.
    pub gap_p99_ms: f64,
    /// Mean time a task was held, from received to answered (the drawn delay plus the
    /// timer's overshoot), ms.
    pub hold_mean_ms: f64,
    /// CPU time of this process (user + system) over its life, s.
    pub cpu_s: f64,
    /// Sessions that failed other than by the coordinator's shutdown, with why (first few).
    pub errors: Vec<String>,
}

/// Interval of the simulated workers' heartbeats (that of `arlequin-worker`).
const HEARTBEAT: Duration = Duration::from_secs(5);

/// The child's entry point: reads the plan, runs every connection, prints the summary.
pub fn run(plan: &Path) -> Result<(), CliError> {
    let text = std::fs::read_to_string(plan)
        .map_err(|e| fail(format!("cannot read {}: {e}", plan.display())))?;
    let plan: Plan = serde_json::from_str(&text).map_err(fail)?;
    if plan.delays_us.is_empty() {
        return Err(fail("the plan has no delays"));
    }
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(fail)?;
    let mut summary = runtime.block_on(all(plan));
    summary.cpu_s = cpu_s();
    println!("{}", serde_json::to_string(&summary).map_err(fail)?);
    Ok(())
}

async fn all(plan: Plan) -> Summary {
    let delays = Arc::new(plan.delays_us);
    let mut set = tokio::task::JoinSet::new();
    for c in 0..plan.connections {
        set.spawn(connection(plan.url.clone(), c, Arc::clone(&delays)));
    }
    let (mut summary, mut gaps, mut held_us) = (Summary::default(), Vec::new(), 0u64);
    while let Some(joined) = set.join_next().await {
        let one = match joined {
            Ok(one) => one,
            Err(e) => Connection {
                error: Some(format!("connection task failed: {e}")),
                ..Connection::default()
            },
        };
        summary.welcomed += u32::from(one.welcomed);
        summary.answered += one.answered;
        held_us += one.held_us;
        gaps.extend(one.gaps_us);
        if let Some(e) = one.error
            && summary.errors.len() < 5
        {
            summary.errors.push(e);
        }
    }
    summary.hold_mean_ms = held_us as f64 / 1e3 / summary.answered.max(1) as f64;
    gaps.sort_unstable();
    summary.gaps = gaps.len() as u64;
    if !gaps.is_empty() {
        let ms: Vec<f64> = gaps.iter().map(|&g| g as f64 / 1e3).collect();
        summary.gap_median_ms = coordinator::stats::quantile_sorted(&ms, 0.5);
        summary.gap_p99_ms = coordinator::stats::quantile_sorted(&ms, 0.99);
    }
    summary
}

/// What one connection did.
#[derive(Debug, Default)]
struct Connection {
    welcomed: bool,
    answered: u64,
    held_us: u64,
    gaps_us: Vec<u64>,
    error: Option<String>,
}

/// The evaluation a simulated worker returns for `key`: the mission's ticks, this build's
/// model version, and a pseudo-score the mission admits derived from the key's seed.
fn answer(key: &v1::EvalKey) -> Result<v1::Evaluation, String> {
    let wire = key.mission.as_ref().ok_or("the key has no mission")?;
    let mission = proto::convert::mission_from_wire(wire)?;
    let hash = sim_core::rng::mix64(key.seed);
    let u = (hash >> 11) as f64 / (1u64 << 53) as f64;
    Ok(v1::Evaluation {
        score: ScoreRule::of(&mission).pseudo_score(u),
        ticks: mission.ticks,
        model_version: sim_core::MODEL_VERSION,
        non_finite_commands: 0,
    })
}

async fn connection(url: String, index: u32, delays: Arc<Vec<u64>>) -> Connection {
    let mut c = Connection::default();
    if let Err(e) = session(&url, index, &delays, &mut c).await {
        c.error = Some(format!("connection {index}: {e}"));
    }
    c
}

async fn session(url: &str, index: u32, delays: &[u64], c: &mut Connection) -> Result<(), String> {
    let message = |kind| v1::WorkerMessage { kind: Some(kind) };
    // Each simulated worker has its own channel, so its own TCP connection.
    let channel = tonic::transport::Endpoint::from_shared(url.to_owned())
        .map_err(|e| e.to_string())?
        .connect()
        .await
        .map_err(|e| format!("cannot connect: {e}"))?;
    let (out, out_rx) = mpsc::channel(64);
    let hello = Out::Hello(v1::Hello {
        api_version: proto::API_VERSION,
        model_version: sim_core::MODEL_VERSION,
        slots: 1,
        name: format!("simulated-{index}"),
    });
    out.try_send(message(hello)).map_err(|e| e.to_string())?;
    let mut client = v1::work_client::WorkClient::new(channel);
    let mut inbound = client
        .session(ReceiverStream::new(out_rx))
        .await
        .map_err(|s| format!("session refused: {}", s.message()))?
        .into_inner();
    match inbound.message().await {
        Ok(Some(v1::CoordinatorMessage {
            kind: Some(In::Welcome(_)),
        })) => c.welcomed = true,
        other => return Err(format!("no welcome: {other:?}")),
    }
    let mut rng = coordinator::seeds::bench_rng((1 << 32) | u64::from(index));
    let (done_tx, mut done_rx) = mpsc::unbounded_channel::<(u64, Option<v1::EvalKey>, Instant)>();
    let mut heartbeat = tokio::time::interval_at(Instant::now() + HEARTBEAT, HEARTBEAT);
    let (mut in_flight, mut last_sent) = (0u32, None::<Instant>);
    loop {
        tokio::select! {
            received = inbound.message() => match received {
                Ok(Some(v1::CoordinatorMessage { kind: Some(In::Tasks(batch)) })) => {
                    let now = Instant::now();
                    if in_flight == 0
                        && let Some(sent) = last_sent
                    {
                        c.gaps_us.push(now.duration_since(sent).as_micros() as u64);
                    }
                    for task in batch.tasks {
                        in_flight += 1;
                        let pick = rng.next_u64() % delays.len() as u64;
                        let delay = Duration::from_micros(delays[pick as usize]);
                        let tx = done_tx.clone();
                        tokio::spawn(async move {
                            tokio::time::sleep(delay).await;
                            let _ = tx.send((task.id, task.key, now));
                        });
                    }
                }
                Ok(Some(_)) => {}
                // The coordinator ends every stream when it shuts down: the normal end.
                Ok(None) => return Ok(()),
                Err(s) if s.message().contains("shutting down") => return Ok(()),
                Err(s) => return Err(format!("stream failed: {} {}", s.code(), s.message())),
            },
            Some((id, key, received)) = done_rx.recv() => {
                in_flight -= 1;
                let outcome = match key.as_ref().map(answer) {
                    Some(Ok(e)) => v1::task_result::Outcome::Evaluation(e),
                    Some(Err(e)) => v1::task_result::Outcome::Error(e),
                    None => v1::task_result::Outcome::Error("key is missing".into()),
                };
                let results = vec![v1::TaskResult { id, outcome: Some(outcome) }];
                if out.send(message(Out::Results(v1::ResultBatch { results }))).await.is_err() {
                    return Ok(());
                }
                let now = Instant::now();
                last_sent = Some(now);
                c.answered += 1;
                c.held_us += now.duration_since(received).as_micros() as u64;
            }
            _ = heartbeat.tick() => {
                let beat = v1::Heartbeat { sent_ms: 0, busy: u64::from(in_flight) };
                if out.send(message(Out::Heartbeat(beat))).await.is_err() {
                    return Ok(());
                }
            }
        }
    }
}

/// The soft limit on open files (Linux `/proc/self/limits`); `None` if unknown or unlimited.
pub(super) fn open_files_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max open files"))?;
    line.split_whitespace().nth(3)?.parse().ok()
}

/// Resident memory of this process, MB (Linux `/proc/self/status`, 0 elsewhere).
pub(super) fn rss_mb() -> f64 {
    let text = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    text.lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

/// CPU time (user + system) of this process, s (Linux `/proc/self/stat`, in 1/100 s).
pub(super) fn cpu_s() -> f64 {
    let text = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which may hold spaces) start at the state, field 3.
    let rest = text.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// The machine's load average over one minute (Linux `/proc/loadavg`, NaN elsewhere).
pub(super) fn load_average() -> f64 {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|l| l.split_whitespace().next()?.parse().ok())
        .unwrap_or(f64::NAN)
}
