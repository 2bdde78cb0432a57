//! What the client commands print: JSON mirrors of the wire messages (`JobInfo`, `JobResult`)
//! and their text layouts (the job table, one job in detail, a progress line, a result laid out
//! like `arlequin design`'s).

use coordinator::design_report::DesignReport;
use proto::v1;
use serde::Serialize;
use sim_core::MissionId;
use sim_core::missions::DEFAULT_ROBOTS;

/// A job's state as a lowercase word.
pub fn state_name(state: i32) -> &'static str {
    match v1::JobState::try_from(state) {
        Ok(v1::JobState::Running) => "running",
        Ok(v1::JobState::Finished) => "finished",
        Ok(v1::JobState::Failed) => "failed",
        Ok(v1::JobState::Cancelled) => "cancelled",
        Ok(v1::JobState::Cancelling) => "cancelling",
        _ => "unknown",
    }
}

/// `JobInfo` as JSON.
#[derive(Debug, Serialize)]
pub struct JobJson {
    id: u64,
    spec: SpecJson,
    /// running, cancelling, finished, failed, cancelled (unknown for a state this build does not
    /// know).
    state: &'static str,
    /// Workers connected to the coordinator.
    workers: u32,
    /// This job's runs waiting for a worker.
    queued_runs: u64,
    /// Running with no worker connected.
    waiting_for_workers: bool,
    /// Why the job failed (failed only).
    #[serde(skip_serializing_if = "String::is_empty")]
    message: String,
    progress: ProgressJson,
    created_ms: u64,
}

/// `JobSpec` as JSON, the modules by their number only (their weights are in the module file).
#[derive(Debug, Serialize)]
struct SpecJson {
    method: String,
    mission: String,
    /// 0: the default, 20.
    robots: u32,
    /// 0: the mission's default.
    duration_s: f64,
    budget: u64,
    seed: u64,
    non_elitist: bool,
    /// Empty: the default, f-test.
    test: String,
    modules: usize,
}

/// `Progress` as JSON.
#[derive(Debug, Serialize)]
struct ProgressJson {
    budget_used: u64,
    budget: u64,
    iteration: u32,
    step: u32,
    alive: u32,
    best_mean: Option<f64>,
}

impl JobJson {
    /// The mirror of `job`.
    pub fn of(job: &v1::JobInfo) -> JobJson {
        let spec = job.spec.clone().unwrap_or_default();
        let p = job.progress.unwrap_or_default();
        JobJson {
            id: job.id,
            spec: SpecJson {
                method: spec.method,
                mission: spec.mission,
                robots: spec.robots,
                duration_s: spec.duration_s,
                budget: spec.budget,
                seed: spec.seed,
                non_elitist: spec.non_elitist,
                test: spec.test,
                modules: spec.modules.len(),
            },
            state: state_name(job.state),
            workers: job.workers,
            queued_runs: job.queued_runs,
            waiting_for_workers: job.waiting_for_workers,
            message: job.message.clone(),
            progress: ProgressJson {
                budget_used: p.budget_used,
                budget: p.budget,
                iteration: p.iteration,
                step: p.step,
                alive: p.alive,
                best_mean: p.best_mean,
            },
            created_ms: job.created_ms,
        }
    }
}

/// The number of robots of `spec` (0 meaning the default).
fn robots(spec: &v1::JobSpec) -> u32 {
    if spec.robots == 0 {
        DEFAULT_ROBOTS
    } else {
        spec.robots
    }
}

/// The run length of `spec` in seconds (0 meaning the mission's default), as text.
fn duration(spec: &v1::JobSpec) -> String {
    if spec.duration_s > 0.0 {
        return format!("{}", spec.duration_s);
    }
    MissionId::from_name(&spec.mission).map_or("the default".to_owned(), |id| {
        id.default_duration_s().to_string()
    })
}

/// The budget of `job`: the progress's, else the spec's.
pub fn budget(job: &v1::JobInfo) -> u64 {
    match job.progress {
        Some(p) if p.budget > 0 => p.budget,
        _ => job.spec.as_ref().map_or(0, |s| s.budget),
    }
}

fn best(p: &v1::Progress) -> String {
    p.best_mean.map_or("-".to_owned(), |b| format!("{b:.4}"))
}

/// The progress counters in one line: iteration, step, alive, best mean.
pub fn progress_line(p: &v1::Progress) -> String {
    format!(
        "iteration {} step {} alive {} best {}",
        p.iteration,
        p.step,
        p.alive,
        best(p)
    )
}

/// One line: the job's state and what it used ("job 3 finished: 1000 of 1000 runs, best 0.52").
pub fn state_line(job: &v1::JobInfo) -> String {
    let p = job.progress.unwrap_or_default();
    let mut line = format!(
        "job {} {}: {} of {} runs, best {}",
        job.id,
        state_name(job.state),
        p.budget_used,
        budget(job),
        best(&p)
    );
    if !job.message.is_empty() {
        line.push_str(&format!(": {}", job.message));
    }
    if job.waiting_for_workers {
        line.push_str(" (waiting for workers: none is connected)");
    }
    line
}

/// The table of `jobs`, one line each.
pub fn print_table(jobs: &[v1::JobInfo]) {
    if jobs.is_empty() {
        println!("no jobs");
        return;
    }
    let header = ["id", "method", "mission", "state", "runs", "best mean"];
    let rows: Vec<[String; 6]> = jobs
        .iter()
        .map(|j| {
            let spec = j.spec.clone().unwrap_or_default();
            let p = j.progress.unwrap_or_default();
            [
                j.id.to_string(),
                spec.method,
                spec.mission,
                state_name(j.state).to_owned(),
                format!("{}/{}", p.budget_used, budget(j)),
                best(&p),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for row in &rows {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.len());
        }
    }
    let line = |cells: [&str; 6]| {
        let [id, method, mission, state, runs, best] = cells;
        format!(
            "{id:>w0$}  {method:<w1$}  {mission:<w2$}  {state:<w3$}  {runs:>w4$}  {best:>w5$}",
            w0 = widths[0],
            w1 = widths[1],
            w2 = widths[2],
            w3 = widths[3],
            w4 = widths[4],
            w5 = widths[5],
        )
    };
    println!("{}", line(header).trim_end());
    for row in &rows {
        println!("{}", line(row.each_ref().map(String::as_str)).trim_end());
    }
}

/// One job in detail.
pub fn print_job(job: &v1::JobInfo) {
    let spec = job.spec.clone().unwrap_or_default();
    let p = job.progress.unwrap_or_default();
    println!(
        "job {}: {} design on {} ({} robots, {} s), seed {}",
        job.id,
        spec.method,
        spec.mission,
        robots(&spec),
        duration(&spec),
        spec.seed
    );
    println!("state: {}", state_name(job.state));
    if !job.message.is_empty() {
        println!("message: {}", job.message);
    }
    println!("runs: {} of {}", p.budget_used, budget(job));
    println!("progress: {}", progress_line(&p));
    let mut options = vec![
        if spec.non_elitist {
            "non-elitist"
        } else {
            "elitist"
        }
        .to_owned(),
    ];
    options.push(format!(
        "test {}",
        if spec.test.is_empty() {
            "f-test"
        } else {
            &spec.test
        }
    ));
    if !spec.modules.is_empty() {
        options.push(format!("{} modules", spec.modules.len()));
    }
    println!("options: {}", options.join(", "));
    println!("created: {}", utc_time(job.created_ms));
}

/// Milliseconds since the Unix epoch as `YYYY-MM-DD HH:MM:SS UTC`.
fn utc_time(ms: u64) -> String {
    let secs = ms / 1000;
    let (days, rem) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// A finished job's result, with the fields of `arlequin design --json` that the coordinator
/// knows (no assessment, no timing).
/// Prints a job's result as `arlequin design` prints its own.
pub fn print_result(r: &DesignReport) {
    println!("{}", r.headline(&format!(" (job {})", r.job)));
    for line in r.best_lines().into_iter().chain(r.elite_lines()) {
        println!("{line}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_times() {
        assert_eq!(utc_time(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_time(951_782_400_000), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc_time(1_735_689_599_000), "2024-12-31 23:59:59 UTC");
    }
}
