//! The service's guards with real processes: wrong or missing tokens are Unauthenticated for
//! clients and workers, malformed or oversized specs get InvalidArgument or ResourceExhausted
//! naming the field, the coordinator keeps serving, and SIGTERM drains and exits cleanly.

use super::cluster::{self, Coordinator, Worker};
use proto::v1;
use proto::v1::jobs_client::JobsClient;
use std::time::Duration;
use tonic::Code;

const TOKEN: &str = "correct horse battery staple";

fn spec() -> v1::JobSpec {
    v1::JobSpec {
        method: "chocolate".into(),
        mission: "aggregation-xor".into(),
        robots: 5,
        duration_s: 5.0,
        budget: 1500,
        seed: 3,
        ..Default::default()
    }
}

fn with_token<T>(message: T, token: &str) -> tonic::Request<T> {
    let mut request = tonic::Request::new(message);
    request.metadata_mut().insert(
        "authorization",
        format!("Bearer {token}").parse().expect("ascii"),
    );
    request
}

async fn submit_status(
    client: &mut JobsClient<tonic::transport::Channel>,
    spec: v1::JobSpec,
) -> tonic::Status {
    client
        .submit(with_token(v1::SubmitRequest { spec: Some(spec) }, TOKEN))
        .await
        .expect_err("refused")
}

#[test]
fn tokens_and_malformed_specs_get_the_right_status_and_the_coordinator_keeps_serving() {
    let dir = tempfile::tempdir().expect("temp dir");
    let coordinator = Coordinator::start(
        &dir.path().join("store"),
        "127.0.0.1:0",
        &[
            "--token",
            TOKEN,
            "--max-robots",
            "50",
            "--max-message-bytes",
            "65536",
        ],
    );
    let url = coordinator.url();
    let mut intruder = Worker::start(dir.path(), &url, 1, &["--token", "guess"]);
    let status = intruder.wait(Duration::from_secs(20));
    assert_eq!(
        status.and_then(|s| s.code()),
        Some(1),
        "a worker with a wrong token must stop with exit code 1; log:\n{}",
        intruder.log_text()
    );
    let _worker = Worker::start(dir.path(), &url, 2, &["--token", TOKEN]);
    let rt = cluster::runtime();
    rt.block_on(async {
        let mut client = cluster::client(&url).await;
        let missing = client.list(v1::ListRequest {}).await.expect_err("no token");
        assert_eq!(missing.code(), Code::Unauthenticated);
        let wrong = client
            .list(with_token(v1::ListRequest {}, "guess"))
            .await
            .expect_err("wrong token");
        assert_eq!(wrong.code(), Code::Unauthenticated);

        let cases = [
            (
                v1::JobSpec {
                    mission: "dance".into(),
                    ..spec()
                },
                Code::InvalidArgument,
                "spec.mission",
            ),
            (
                v1::JobSpec {
                    method: "magic".into(),
                    ..spec()
                },
                Code::InvalidArgument,
                "spec.method",
            ),
            (
                v1::JobSpec {
                    budget: 10,
                    ..spec()
                },
                Code::InvalidArgument,
                "spec.budget",
            ),
            (
                v1::JobSpec {
                    duration_s: 0.05,
                    ..spec()
                },
                Code::InvalidArgument,
                "spec.duration_s",
            ),
            (
                v1::JobSpec {
                    test: "coin".into(),
                    ..spec()
                },
                Code::InvalidArgument,
                "spec.test",
            ),
            (
                v1::JobSpec {
                    modules: vec![v1::Network {
                        weights: vec![0.0; 3],
                    }],
                    ..spec()
                },
                Code::InvalidArgument,
                "spec.modules",
            ),
            (
                v1::JobSpec {
                    robots: 51,
                    ..spec()
                },
                Code::ResourceExhausted,
                "spec.robots",
            ),
        ];
        for (bad, code, field) in cases {
            let status = submit_status(&mut client, bad.clone()).await;
            assert_eq!(status.code(), code, "{bad:?}: {status:?}");
            assert!(status.message().contains(field), "{field}: {status:?}");
        }
        let missing_spec = client
            .submit(with_token(v1::SubmitRequest { spec: None }, TOKEN))
            .await
            .expect_err("no spec");
        assert_eq!(missing_spec.code(), Code::InvalidArgument);
        let huge = v1::JobSpec {
            method: "x".repeat(100_000),
            ..spec()
        };
        let oversized = submit_status(&mut client, huge).await;
        assert_eq!(oversized.code(), Code::ResourceExhausted, "{oversized:?}");
        assert!(oversized.message().contains("too large"), "{oversized:?}");
        let unknown = client
            .get(with_token(v1::JobRequest { id: 99 }, TOKEN))
            .await
            .expect_err("unknown job");
        assert_eq!(unknown.code(), Code::NotFound);

        // Still serving: a valid job runs to its end.
        let id = client
            .submit(with_token(v1::SubmitRequest { spec: Some(spec()) }, TOKEN))
            .await
            .expect("valid job")
            .into_inner()
            .id;
        let started = std::time::Instant::now();
        loop {
            let info = client
                .get(with_token(v1::JobRequest { id }, TOKEN))
                .await
                .expect("get")
                .into_inner();
            if info.state == v1::JobState::Finished as i32 {
                break;
            }
            assert_eq!(info.state, v1::JobState::Running as i32, "{info:?}");
            assert!(started.elapsed() < Duration::from_secs(120), "job too slow");
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    });
}

#[test]
fn sigterm_drains_a_running_job_and_a_restart_resumes_it() {
    let dir = tempfile::tempdir().expect("temp dir");
    let store = dir.path().join("store");
    let coordinator = Coordinator::start(&store, "127.0.0.1:0", &[]);
    let addr = coordinator.addr.clone();
    let url = coordinator.url();
    let _worker = Worker::start(dir.path(), &url, 2, &[]);
    let rt = cluster::runtime();
    let id = rt.block_on(async {
        let mut client = cluster::client(&url).await;
        let spec = v1::JobSpec {
            duration_s: 30.0,
            robots: 10,
            ..spec()
        };
        let id = cluster::submit(&mut client, spec).await;
        cluster::wait_for_runs(&mut client, id, 100, Duration::from_secs(60)).await;
        id
    });
    let status = coordinator.terminate(Duration::from_secs(15));
    assert!(
        status.is_some_and(|s| s.success()),
        "no clean exit on SIGTERM: {status:?}"
    );
    let restarted = Coordinator::start(&store, &addr, &[]);
    rt.block_on(async {
        let mut client = cluster::client(&restarted.url()).await;
        let info = cluster::get(&mut client, id).await;
        assert_eq!(info.state, v1::JobState::Running as i32, "{info:?}");
        cluster::wait_result(&mut client, id, Duration::from_secs(240)).await;
    });
}

#[test]
fn a_tls_cluster_runs_a_job_submitted_and_collected_with_the_cli() {
    let data = tests::workspace_root().join("worker/tests/data");
    let pem = |name: &str| data.join(name).display().to_string();
    let dir = tempfile::tempdir().expect("temp dir");
    let coordinator = Coordinator::start(
        &dir.path().join("store"),
        "127.0.0.1:0",
        &[
            "--tls-cert",
            &pem("server.pem"),
            "--tls-key",
            &pem("server.key"),
        ],
    );
    let url = format!("https://{}", coordinator.addr);
    let tls = [
        "--ca-cert",
        &pem("ca.pem"),
        "--tls-domain",
        "coordinator.test",
    ];
    let _worker = Worker::start(dir.path(), &url, 2, &tls);
    let cli = |args: &[&str]| {
        let out = std::process::Command::new(tests::arlequin_bin())
            .args(args)
            .args(["--coordinator", &url])
            .args(tls)
            .output()
            .expect("arlequin runs");
        assert!(
            out.status.success(),
            "arlequin {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).expect("utf-8")
    };
    let id = cli(&[
        "submit",
        "--method",
        "chocolate",
        "--mission",
        "aggregation-xor",
        "--robots",
        "5",
        "--duration",
        "5",
        "--budget",
        "1500",
        "--seed",
        "3",
    ]);
    let id = id.trim();
    cli(&["watch", id, "--json"]);
    let result: serde_json::Value =
        serde_json::from_str(&cli(&["result", id, "--json"])).expect("JSON result");
    assert!(
        result["best"]
            .as_str()
            .is_some_and(|b| b.starts_with("--nstates")),
        "{result}"
    );
    // Plain HTTP/2 is not served on a TLS port.
    let plain = std::process::Command::new(tests::arlequin_bin())
        .args([
            "status",
            "--coordinator",
            &format!("http://{}", coordinator.addr),
        ])
        .output()
        .expect("arlequin runs");
    assert!(!plain.status.success());
}
