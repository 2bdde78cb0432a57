//! The `arlequin-worker` binary: its options and exit codes, its health subcommand, a refusal
//! (exit 1) and a SIGTERM (exit 0) against a fake coordinator.

use super::common::{FakeCoordinator, bounded};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;
use tonic::Status;

const BIN: &str = env!("CARGO_BIN_EXE_arlequin-worker");

/// Runs the binary to its end with a clean environment for its options.
fn worker(args: &[&str]) -> Output {
    command(args).output().expect("the binary runs")
}

fn command(args: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(args)
        .env_remove("ARLEQUIN_COORDINATOR")
        .env_remove("ARLEQUIN_TOKEN")
        .env_remove("ARLEQUIN_TOKEN_FILE")
        .env("ARLEQUIN_LOG", "info")
        .stdin(Stdio::null());
    c
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn help_lists_the_options_but_not_the_hidden_one() {
    let out = worker(&["--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    for option in [
        "--coordinator",
        "--slots",
        "--name",
        "--token",
        "--token-file",
        "--ca-cert",
        "--tls-domain",
        "--health-listen",
        "health",
    ] {
        assert!(help.contains(option), "--help lacks {option}:\n{help}");
    }
    assert!(!help.contains("--trivial"));
    let out = worker(&["health", "--help"]);
    assert!(out.status.success());
    assert!(text(&out.stdout).contains("--timeout-ms"));
}

#[test]
fn bad_input_exits_2() {
    for args in [
        &["--slots", "0"][..],
        &["--slots", "4097"],
        &["--slots", "many"],
        &["--health-listen", "nowhere"],
        &["--tls-domain", "example.org"],
        &["--coordinator", "https://127.0.0.1:1"],
        &["--coordinator", "ftp://127.0.0.1:1"],
        &[
            "--ca-cert",
            "/nonexistent.pem",
            "--coordinator",
            "https://127.0.0.1:1",
        ],
        &["--token-file", "/nonexistent/token"],
        &["health"],
        &["--token", "a", "--token-file", "/etc/hostname"],
    ] {
        let out = worker(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    let out = worker(&["--coordinator", "https://127.0.0.1:1"]);
    assert!(text(&out.stderr).contains("--ca-cert"));
    let out = worker(&["--slots", "0"]);
    assert!(text(&out.stderr).contains("--slots"));
}

#[test]
fn health_of_nothing_exits_1() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let out = worker(&[
        "health",
        "--addr",
        &format!("127.0.0.1:{port}"),
        "--timeout-ms",
        "500",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(!text(&out.stdout).contains("serving\n"));
}

/// Waits for `child` to exit, at most `limit`.
async fn wait(child: &mut Child, limit: Duration) -> std::process::ExitStatus {
    let deadline = Instant::now() + limit;
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("the worker did not exit within {limit:?}");
        }
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// Starts the binary (with environment `env`) with its stderr lines forwarded to a channel.
fn start(args: &[&str], env: &[(&str, &str)]) -> (Child, mpsc::UnboundedReceiver<String>) {
    let mut child = command(args)
        .envs(env.iter().copied())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts");
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = mpsc::unbounded_channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    (child, rx)
}

/// The first stderr line containing `needle`.
async fn line_with(lines: &mut mpsc::UnboundedReceiver<String>, needle: &str) -> String {
    loop {
        let line = tokio::time::timeout(Duration::from_secs(20), lines.recv())
            .await
            .unwrap_or_else(|_| panic!("no log line with {needle:?}"))
            .unwrap_or_else(|| panic!("stderr closed before a line with {needle:?}"));
        if line.contains(needle) {
            return line;
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_refused_worker_exits_1() {
    bounded(async {
        let fake =
            FakeCoordinator::start(Some(Status::failed_precondition("api version 0 != 1"))).await;
        let (mut child, mut lines) = start(&["--coordinator", &fake.url, "--slots", "1"], &[]);
        let status = wait(&mut child, Duration::from_secs(10)).await;
        assert_eq!(status.code(), Some(1));
        line_with(&mut lines, "api version 0 != 1").await;
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_connected_worker_is_healthy_and_exits_0_on_sigterm() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let dir = tempfile::tempdir().unwrap();
        let token_file = dir.path().join("token");
        std::fs::write(&token_file, "file-token\n").unwrap();
        let (mut child, mut lines) = start(
            &[
                "--coordinator",
                &fake.url,
                "--slots",
                "2",
                "--name",
                "cli-worker",
                "--token-file",
                token_file.to_str().unwrap(),
                "--health-listen",
                "127.0.0.1:0",
            ],
            // The command line's --token-file overrides the environment's token.
            &[("ARLEQUIN_TOKEN", "env-token")],
        );
        let line = line_with(&mut lines, "serving gRPC health checks on ").await;
        let addr = line
            .rsplit("serving gRPC health checks on ")
            .next()
            .unwrap()
            .trim()
            .to_owned();
        let mut session = fake.accept().await;
        assert_eq!(
            session.metadata.get("authorization").unwrap(),
            "Bearer file-token"
        );
        let hello = session.hello().await;
        assert_eq!((hello.slots, hello.name.as_str()), (2, "cli-worker"));
        let check = {
            let addr = addr.clone();
            move || worker(&["health", "--addr", &addr, "--timeout-ms", "2000"])
        };
        let before = tokio::task::spawn_blocking(check.clone()).await.unwrap();
        assert_eq!(before.status.code(), Some(1));
        session.welcome(42).await;
        line_with(&mut lines, "as worker 42").await;
        let after = tokio::task::spawn_blocking(check).await.unwrap();
        assert_eq!(text(&after.stdout).trim(), "serving");
        assert_eq!(after.status.code(), Some(0));

        let started = Instant::now();
        let killed = Command::new("kill")
            .args(["-TERM", &child.id().to_string()])
            .status()
            .expect("the kill command (procps) is installed");
        assert!(killed.success());
        let status = wait(&mut child, Duration::from_secs(5)).await;
        assert_eq!(status.code(), Some(0));
        assert!(started.elapsed() < Duration::from_millis(1500));
    })
    .await;
}
