//! Unit tests of [`super`]: tokens, endpoints, error chains, the health check.

use super::*;

const FLAGS: TokenFlags = TokenFlags::ARLEQUIN;

const SETTINGS: EndpointSettings = EndpointSettings {
    connect_timeout: Duration::from_secs(5),
    keep_alive_interval: Duration::from_secs(10),
    keep_alive_timeout: Duration::from_secs(10),
    keep_alive_while_idle: true,
    tcp_keepalive: Some(Duration::from_secs(30)),
};

fn endpoint_error(url: &str, ca_cert: Option<&Path>, tls_domain: Option<&str>) -> String {
    client_endpoint(url, ca_cert, tls_domain, SETTINGS)
        .unwrap_err()
        .to_string()
}

#[test]
fn a_token_flag_is_trimmed() {
    assert_eq!(resolve_token(None, None, FLAGS).unwrap(), None);
    let token = resolve_token(Some(" s3cret\n"), None, FLAGS).unwrap();
    assert_eq!(token.as_deref(), Some("s3cret"));
}

#[test]
fn a_token_file_is_read_and_trimmed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("token");
    std::fs::write(&path, "  abc.def\n").unwrap();
    let token = resolve_token(None, Some(&path), FLAGS).unwrap();
    assert_eq!(token.as_deref(), Some("abc.def"));
}

#[test]
fn a_token_and_a_token_file_are_refused() {
    let e = resolve_token(Some("a"), Some(Path::new("/etc/hostname")), FLAGS).unwrap_err();
    assert!(matches!(e, TransportError::TokenTwice(_)), "{e:?}");
    let e = e.to_string();
    assert!(e.contains("--token (ARLEQUIN_TOKEN)"), "{e}");
    assert!(e.contains("--token-file (ARLEQUIN_TOKEN_FILE)"), "{e}");
    assert!(e.contains("not both"), "{e}");
}

#[test]
fn empty_tokens_are_refused() {
    let e = resolve_token(Some(" \t"), None, FLAGS).unwrap_err();
    assert_eq!(e.to_string(), "--token: the token is empty");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("token");
    std::fs::write(&path, " \n").unwrap();
    let e = resolve_token(None, Some(&path), FLAGS)
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("--token-file "), "{e}");
    assert!(e.contains(&path.display().to_string()), "{e}");
    assert!(e.ends_with("the file is empty"), "{e}");
}

#[test]
fn an_unreadable_token_file_is_named() {
    let path = Path::new("/nonexistent/token");
    let e = resolve_token(None, Some(path), FLAGS).unwrap_err();
    assert!(e.is_input());
    let e = e.to_string();
    assert!(
        e.starts_with("cannot read --token-file /nonexistent/token: "),
        "{e}"
    );
}

#[test]
fn a_bearer_is_printable_ascii() {
    assert_eq!(bearer("abc").unwrap(), "Bearer abc");
    assert!(matches!(bearer("a\nb"), Err(TransportError::TokenNotAscii)));
}

#[test]
fn https_without_a_ca_certificate_is_refused() {
    let e = endpoint_error("https://coordinator.example:50051", None, None);
    assert!(e.contains("--ca-cert"), "{e}");
    assert!(e.contains("https://coordinator.example:50051"), "{e}");
}

#[test]
fn tls_options_need_an_https_url_and_a_pem_file() {
    let ca = Path::new("/nonexistent/ca.pem");
    let e = endpoint_error("http://127.0.0.1:1", Some(ca), None);
    assert!(e.contains("--ca-cert") && e.contains("https://"), "{e}");
    let e = endpoint_error("http://127.0.0.1:1", None, Some("example.org"));
    assert!(e.contains("--tls-domain"), "{e}");
    let e = endpoint_error("https://127.0.0.1:1", Some(ca), None);
    assert!(
        e.starts_with("cannot read --ca-cert /nonexistent/ca.pem"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let not_pem = dir.path().join("ca.pem");
    std::fs::write(&not_pem, "hello").unwrap();
    let e = endpoint_error("https://127.0.0.1:1", Some(&not_pem), None);
    assert!(e.contains("holds no PEM certificate"), "{e}");
}

#[test]
fn bad_urls_are_refused() {
    for url in ["127.0.0.1:50051", "ftp://127.0.0.1:1", ""] {
        let e = endpoint_error(url, None, None);
        assert!(e.contains("http:// or https://"), "{url}: {e}");
    }
    let e = client_endpoint("http://exa mple:1", None, None, SETTINGS).unwrap_err();
    assert!(matches!(e, TransportError::UrlInvalid { .. }), "{e:?}");
    assert!(
        e.to_string()
            .starts_with("--coordinator http://exa mple:1: "),
        "{e}"
    );
    assert!(client_endpoint(" http://127.0.0.1:1 ", None, None, SETTINGS).is_ok());
}

/// An error with an optional cause, for [`error_chain`].
#[derive(Debug)]
struct Layer(&'static str, Option<Box<Layer>>);

impl std::fmt::Display for Layer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

impl std::error::Error for Layer {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.1.as_deref().map(|e| e as _)
    }
}

fn layers(texts: &[&'static str]) -> Layer {
    let (first, rest) = texts.split_first().unwrap();
    Layer(first, (!rest.is_empty()).then(|| Box::new(layers(rest))))
}

#[test]
fn error_chains_join_the_causes_once() {
    let e = layers(&["outer", "middle", "inner"]);
    assert_eq!(error_chain(&e), "outer: middle: inner");
    let e = layers(&["cannot connect: refused", "refused"]);
    assert_eq!(error_chain(&e), "cannot connect: refused");
    let e = layers(&["transport error", "tcp connect error", "refused"]);
    assert_eq!(error_chain(&e), "tcp connect error: refused");
    assert_eq!(
        error_chain(&layers(&["transport error"])),
        "transport error"
    );
}

#[tokio::test]
async fn a_health_check_of_nothing_fails() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let addr = format!("127.0.0.1:{port}");
    let e = health_check(&addr, "", Duration::from_secs(2))
        .await
        .unwrap_err();
    assert!(!e.is_input(), "{e:?}");
    assert!(e.to_string().contains(&addr), "{e}");
    let e = health_check("http://exa mple:1", "", Duration::from_secs(1))
        .await
        .unwrap_err();
    assert!(e.is_input(), "{e:?}");
    assert!(e.to_string().starts_with("--addr http://exa mple:1"), "{e}");
}

#[cfg(unix)]
#[tokio::test]
async fn sigterm_is_caught_once_the_signal_is_armed() {
    let signal = shutdown_signal();
    let sent = std::process::Command::new("kill")
        .args(["-TERM", &std::process::id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let caught = tokio::time::timeout(Duration::from_secs(5), signal).await;
    assert_eq!(caught, Ok(Signal::Terminate));
}
