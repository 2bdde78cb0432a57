//! The client commands of a coordinator (`submit`, `status`, `watch`, `result`, `cancel`): the
//! connection flags they share, the connection itself (TLS, bearer token and timeouts, set up by
//! `proto::transport`) and the translation of gRPC errors into messages and exit codes.

mod jobs;
mod rules;
mod view;
mod watch;

pub use jobs::{CancelArgs, ResultArgs, StatusArgs, SubmitArgs, cancel, result, status, submit};
pub use rules::{RulesArgs, rules};
pub use view::state_name;
pub use watch::{WatchArgs, run as watch};

use super::CliError;
use proto::transport::{
    EndpointSettings, TokenFlags, bearer, client_endpoint, error_chain, resolve_token,
};
use proto::v1::jobs_client::JobsClient;
use std::future::Future;
use std::path::PathBuf;
use std::time::Duration;
use tonic::Code;
use tonic::metadata::AsciiMetadataValue;
use tonic::service::interceptor::InterceptedService;
use tonic::transport::Channel;

/// Longest wait for the TCP (and TLS) connection to the coordinator.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// Longest wait for the answer to a call other than `Watch`.
const CALL_TIMEOUT: Duration = Duration::from_secs(30);
/// The connection's timeouts; the HTTP/2 pings detect a dead connection during a long `Watch`.
const SETTINGS: EndpointSettings = EndpointSettings {
    connect_timeout: CONNECT_TIMEOUT,
    keep_alive_interval: Duration::from_secs(30),
    keep_alive_timeout: Duration::from_secs(20),
    keep_alive_while_idle: false,
    tcp_keepalive: None,
};

/// How to reach the coordinator, shared by every client command.
#[derive(Debug, Clone, clap::Args)]
pub struct ConnectArgs {
    /// URL of the coordinator (http://HOST:PORT, or https://HOST:PORT with --ca-cert).
    #[arg(
        long,
        env = "ARLEQUIN_COORDINATOR",
        default_value = "http://127.0.0.1:50051",
        value_name = "URL"
    )]
    coordinator: String,
    /// Access token, sent as `authorization: Bearer <token>` with every call.
    #[arg(long, env = "ARLEQUIN_TOKEN", hide_env_values = true, value_name = "T")]
    token: Option<String>,
    /// File holding the access token (surrounding white space is ignored).
    #[arg(long, env = "ARLEQUIN_TOKEN_FILE", value_name = "FILE")]
    token_file: Option<PathBuf>,
    /// PEM file of the certificate authority of the coordinator's TLS certificate; needed for
    /// an https:// URL.
    #[arg(long, value_name = "FILE")]
    ca_cert: Option<PathBuf>,
    /// Name the coordinator's certificate must carry, if not the URL's host.
    #[arg(long, value_name = "NAME", requires = "ca_cert")]
    tls_domain: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The generated client with the token interceptor.
pub type Client = JobsClient<InterceptedService<Channel, Auth>>;

/// Adds the `authorization` metadata to every call (when there is a token).
#[derive(Debug, Clone)]
pub struct Auth(Option<AsciiMetadataValue>);

impl tonic::service::Interceptor for Auth {
    fn call(
        &mut self,
        mut request: tonic::Request<()>,
    ) -> Result<tonic::Request<()>, tonic::Status> {
        if let Some(value) = &self.0 {
            request
                .metadata_mut()
                .insert("authorization", value.clone());
        }
        Ok(request)
    }
}

/// A connected client and what the error messages need to know.
pub struct Session {
    /// The client.
    pub client: Client,
    /// The coordinator's URL, for messages.
    pub url: String,
}

impl ConnectArgs {
    /// The settings of a connection to the coordinator at `url` (for commands that talk to a
    /// coordinator only on request, such as `arlequin experiment --coordinator`).
    pub fn to_coordinator(
        url: &str,
        token: Option<String>,
        token_file: Option<PathBuf>,
        ca_cert: Option<PathBuf>,
        tls_domain: Option<String>,
    ) -> ConnectArgs {
        ConnectArgs {
            coordinator: url.to_owned(),
            token,
            token_file,
            ca_cert,
            tls_domain,
            json: false,
        }
    }

    /// Checks the flags, then connects (at most [`CONNECT_TIMEOUT`] per attempt).
    pub async fn connect(&self) -> Result<Session, CliError> {
        let flags = TokenFlags::ARLEQUIN;
        let token = resolve_token(self.token.as_deref(), self.token_file.as_deref(), flags)?;
        let auth = Auth(token.as_deref().map(bearer).transpose()?);
        let endpoint = client_endpoint(
            &self.coordinator,
            self.ca_cert.as_deref(),
            self.tls_domain.as_deref(),
            SETTINGS,
        )?;
        let url = self.coordinator.clone();
        let unreachable = |cause: String| CliError {
            code: 1,
            message: format!("cannot reach the coordinator at {url}: {cause}"),
        };
        // The connect timeout bounds the TCP and TLS set-up; this one bounds the whole of it.
        let channel = tokio::time::timeout(CONNECT_TIMEOUT * 2, endpoint.connect())
            .await
            .map_err(|_| unreachable(format!("no answer within {CONNECT_TIMEOUT:?}")))?
            .map_err(|e| unreachable(error_chain(&e)))?;
        Ok(Session {
            client: JobsClient::with_interceptor(channel, auth),
            url,
        })
    }
}

impl Session {
    /// Awaits a unary call for at most [`CALL_TIMEOUT`]; errors become messages for `job`.
    pub async fn call<T>(
        &self,
        job: Option<u64>,
        call: impl Future<Output = Result<tonic::Response<T>, tonic::Status>>,
    ) -> Result<T, CliError> {
        self.try_call(call)
            .await?
            .map_err(|status| self.error(&status, job))
    }

    /// Awaits a unary call for at most [`CALL_TIMEOUT`], leaving its gRPC error to the caller.
    pub async fn try_call<T>(
        &self,
        call: impl Future<Output = Result<tonic::Response<T>, tonic::Status>>,
    ) -> Result<Result<T, tonic::Status>, CliError> {
        match tokio::time::timeout(CALL_TIMEOUT, call).await {
            Ok(answer) => Ok(answer.map(tonic::Response::into_inner)),
            Err(_) => Err(CliError {
                code: 1,
                message: format!(
                    "the coordinator at {} did not answer within {CALL_TIMEOUT:?}",
                    self.url
                ),
            }),
        }
    }

    /// The message and exit code of a gRPC error (about `job`, when the call names one).
    pub fn error(&self, status: &tonic::Status, job: Option<u64>) -> CliError {
        let message = match status.message() {
            "" => "(no message)".to_owned(),
            m => m.to_owned(),
        };
        let (code, message) = match status.code() {
            Code::NotFound => (
                2,
                job.map_or(message.clone(), |id| format!("job {id} not found")),
            ),
            Code::InvalidArgument => (2, format!("the coordinator refused the job: {message}")),
            Code::Unauthenticated => (
                2,
                format!(
                    "the coordinator refused the token: {message} (give it with --token or \
                     ARLEQUIN_TOKEN, or --token-file or ARLEQUIN_TOKEN_FILE)"
                ),
            ),
            Code::ResourceExhausted => (1, message),
            Code::Unavailable => (
                1,
                format!("cannot reach the coordinator at {}: {message}", self.url),
            ),
            other => (1, format!("{}: {message}", code_name(other))),
        };
        CliError { code, message }
    }
}

/// A gRPC code in lowercase words ("failed precondition").
fn code_name(code: Code) -> String {
    let mut out = String::new();
    for c in format!("{code:?}").chars() {
        if c.is_uppercase() && !out.is_empty() {
            out.push(' ');
        }
        out.push(c.to_ascii_lowercase());
    }
    out
}

/// Runs `f` on a fresh current-thread runtime.
pub fn block_on<T>(f: impl Future<Output = Result<T, CliError>>) -> Result<T, CliError> {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| CliError {
            code: 1,
            message: format!("cannot start the runtime: {e}"),
        })?
        .block_on(f)
}

/// Prints `value` as one line of JSON.
pub fn print_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string(value).map_err(|e| CliError {
        code: 1,
        message: format!("cannot write JSON: {e}"),
    })?;
    println!("{text}");
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn code_names_are_words() {
        assert_eq!(code_name(Code::FailedPrecondition), "failed precondition");
        assert_eq!(code_name(Code::Internal), "internal");
    }
}
