//! A local cluster for the service tests: a coordinator process (`arlequin serve`) and worker
//! processes (`arlequin-worker`) on 127.0.0.1, a gRPC client, and helpers to wait, kill, freeze
//! and read logs. Every wait is bounded.

use proto::v1;
use proto::v1::jobs_client::JobsClient;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use tonic::transport::Channel;

/// A running coordinator process.
pub struct Coordinator {
    child: Child,
    /// Its address, `127.0.0.1:PORT`.
    pub addr: String,
    /// Its log file (stderr).
    pub log: PathBuf,
}

impl Coordinator {
    /// Starts `arlequin serve` on `store`, on `listen` (`127.0.0.1:0` for any port).
    pub fn start(store: &Path, listen: &str, extra: &[&str]) -> Coordinator {
        let log = store.with_extension(format!("log-{}", unique()));
        let mut child = Command::new(tests::arlequin_bin())
            .args(["serve", "--listen", listen, "--store"])
            .arg(store)
            .args(extra)
            .env("ARLEQUIN_LOG", "info")
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&log).expect("log file"))
            .spawn()
            .expect("arlequin serve starts");
        let stdout = child.stdout.take().expect("piped stdout");
        let mut line = String::new();
        BufReader::new(stdout)
            .read_line(&mut line)
            .expect("reads the listening line");
        let addr = line
            .trim()
            .strip_prefix("listening on ")
            .unwrap_or_else(|| {
                panic!(
                    "unexpected first line {line:?}; log: {}",
                    std::fs::read_to_string(&log).unwrap_or_default()
                )
            })
            .to_owned();
        Coordinator { child, addr, log }
    }

    /// Its URL.
    pub fn url(&self) -> String {
        format!("http://{}", self.addr)
    }

    /// SIGKILL, and wait for the process to end.
    pub fn kill(mut self) {
        self.child.kill().expect("SIGKILL");
        self.child.wait().expect("reaped");
    }

    /// SIGTERM; returns the exit status once it exits, within `within`.
    pub fn terminate(mut self, within: Duration) -> Option<std::process::ExitStatus> {
        signal(self.child.id(), "TERM");
        let started = Instant::now();
        while started.elapsed() < within {
            if let Some(status) = self.child.try_wait().expect("status") {
                return Some(status);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
        None
    }

    /// Its log so far.
    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for Coordinator {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A running worker process.
pub struct Worker {
    child: Child,
    /// Its log file.
    pub log: PathBuf,
}

impl Worker {
    /// Starts `arlequin-worker` against `url` with `slots` slots.
    pub fn start(dir: &Path, url: &str, slots: u32, extra: &[&str]) -> Worker {
        let log = dir.join(format!("worker-{}.log", unique()));
        let child = Command::new(tests::worker_bin())
            .args(["--coordinator", url, "--slots", &slots.to_string()])
            .args(extra)
            .env("ARLEQUIN_LOG", "info")
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).expect("log file"))
            .spawn()
            .expect("arlequin-worker starts");
        Worker { child, log }
    }

    /// Sends a signal (`STOP`, `CONT`, `KILL`, `TERM`).
    pub fn signal(&self, name: &str) {
        signal(self.child.id(), name);
    }

    /// Its log so far.
    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }

    /// Waits for the worker to exit, within `within`.
    pub fn wait(&mut self, within: Duration) -> Option<std::process::ExitStatus> {
        let started = Instant::now();
        while started.elapsed() < within {
            if let Some(status) = self.child.try_wait().expect("status") {
                return Some(status);
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        // It may have exited already: no check.
        let _ = Command::new("kill")
            .args(["-CONT", &self.child.id().to_string()])
            .stderr(Stdio::null())
            .status();
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn signal(pid: u32, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success(), "kill -{name} {pid} failed");
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    NEXT.fetch_add(1, Ordering::Relaxed) * 1000 + u64::from(std::process::id() % 1000)
}

/// A runtime for the test's gRPC calls.
pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime")
}

/// A Jobs client, retrying the connection for up to 10 s.
pub async fn client(url: &str) -> JobsClient<Channel> {
    let started = Instant::now();
    loop {
        match JobsClient::connect(url.to_owned()).await {
            Ok(c) => return c,
            Err(e) if started.elapsed() > Duration::from_secs(10) => {
                panic!("cannot reach {url}: {e}")
            }
            Err(_) => tokio::time::sleep(Duration::from_millis(100)).await,
        }
    }
}

/// Submits `spec` and returns the new job's id.
pub async fn submit(client: &mut JobsClient<Channel>, spec: v1::JobSpec) -> u64 {
    client
        .submit(v1::SubmitRequest { spec: Some(spec) })
        .await
        .expect("submit")
        .into_inner()
        .id
}

/// The job's info now.
pub async fn get(client: &mut JobsClient<Channel>, id: u64) -> v1::JobInfo {
    client
        .get(v1::JobRequest { id })
        .await
        .expect("get job")
        .into_inner()
}

/// Waits until the job has used at least `runs` runs or stopped running; returns its info.
pub async fn wait_for_runs(
    client: &mut JobsClient<Channel>,
    id: u64,
    runs: u64,
    within: Duration,
) -> v1::JobInfo {
    let started = Instant::now();
    loop {
        let info = get(client, id).await;
        let used = info.progress.as_ref().map_or(0, |p| p.budget_used);
        if used >= runs || info.state != v1::JobState::Running as i32 {
            return info;
        }
        assert!(
            started.elapsed() < within,
            "job {id} stuck at {used} runs after {within:?}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Waits until the job is finished and returns its result.
pub async fn wait_result(
    client: &mut JobsClient<Channel>,
    id: u64,
    within: Duration,
) -> v1::JobResult {
    let info = wait_for_runs(client, id, u64::MAX, within).await;
    assert_eq!(
        info.state,
        v1::JobState::Finished as i32,
        "job {id} ended as {info:?}"
    );
    client
        .result(v1::JobRequest { id })
        .await
        .expect("result")
        .into_inner()
}

/// The last value of `name=N` in a log.
pub fn last_field(log: &str, name: &str) -> Option<u64> {
    let pattern = format!("{name}=");
    log.lines().rev().find_map(|line| {
        let at = line.find(&pattern)? + pattern.len();
        let digits: String = line[at..]
            .chars()
            .take_while(char::is_ascii_digit)
            .collect();
        digits.parse().ok()
    })
}
