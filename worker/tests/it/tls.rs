//! The worker over TLS: it verifies the coordinator against `--ca-cert`, under the name of
//! `--tls-domain` when the URL's host is not in the certificate.

use super::common::{FakeCoordinator, bounded, config};
use std::path::PathBuf;
use std::time::Duration;
use tokio_util::sync::CancellationToken;
use tonic::transport::{Identity, ServerTlsConfig};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

async fn tls_fake() -> FakeCoordinator {
    let identity = Identity::from_pem(
        std::fs::read(data("server.pem")).unwrap(),
        std::fs::read(data("server.key")).unwrap(),
    );
    FakeCoordinator::start_with(None, Some(ServerTlsConfig::new().identity(identity))).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_worker_speaks_tls_with_the_given_ca_and_domain() {
    bounded(async {
        let mut fake = tls_fake().await;
        assert!(fake.url.starts_with("https://127.0.0.1:"));
        let shutdown = CancellationToken::new();
        let cfg = worker::WorkerConfig {
            ca_cert: Some(data("ca.pem")),
            tls_domain: Some("coordinator.test".into()),
            token: Some("tls-token".into()),
            ..config(&fake.url, 1)
        };
        let running = tokio::spawn(worker::run(cfg, shutdown.clone()));
        let mut session = fake.accept().await;
        assert_eq!(
            session.metadata.get("authorization").unwrap(),
            "Bearer tls-token"
        );
        assert_eq!(session.hello().await.slots, 1);
        session.welcome(1).await;
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_certificate_for_another_name_is_not_accepted() {
    bounded(async {
        let mut fake = tls_fake().await;
        let shutdown = CancellationToken::new();
        // The certificate names coordinator.test, not 127.0.0.1: verification must fail.
        let cfg = worker::WorkerConfig {
            ca_cert: Some(data("ca.pem")),
            ..config(&fake.url, 1)
        };
        let running = tokio::spawn(worker::run(cfg, shutdown.clone()));
        let accepted = tokio::time::timeout(Duration::from_millis(1500), fake.accept()).await;
        assert!(
            accepted.is_err(),
            "a session was opened over an unverified TLS connection"
        );
        assert!(!running.is_finished());
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

#[tokio::test]
async fn a_file_that_is_not_pem_is_a_configuration_error() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("ca.pem");
    std::fs::write(&bad, "not a certificate").unwrap();
    let cfg = worker::WorkerConfig {
        ca_cert: Some(bad),
        ..config("https://127.0.0.1:1", 1)
    };
    let result = bounded(worker::run(cfg, CancellationToken::new())).await;
    assert!(
        result
            .as_ref()
            .unwrap_err()
            .to_string()
            .contains("no PEM certificate")
    );
    assert!(
        matches!(result, Err(worker::WorkerError::Config(_))),
        "{result:?}"
    );
}
