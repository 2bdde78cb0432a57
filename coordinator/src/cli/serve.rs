//! `arlequin serve`: the design service on a store, until SIGTERM or Ctrl-C; and `arlequin
//! health`, the exit-code health check of a running coordinator (for container health checks).

use super::CliError;
use super::client::block_on;
use coordinator::service::{self, ServeConfig, spec::Limits};
use proto::transport::{TokenFlags, health_check, resolve_token, shutdown_signal};
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Duration;
use tokio_util::sync::CancellationToken;

/// Arguments of `arlequin serve`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Address to listen on (port 0: any free port; the address is printed on stdout).
    #[arg(long, default_value = "127.0.0.1:50051", env = "ARLEQUIN_LISTEN")]
    listen: String,
    /// Store directory (created if absent); unfinished jobs in it resume at start.
    #[arg(long, env = "ARLEQUIN_STORE")]
    store: PathBuf,
    /// Shared token required from clients and workers (authorization: Bearer <token>).
    #[arg(long, env = "ARLEQUIN_TOKEN", hide_env_values = true)]
    token: Option<String>,
    /// File holding the token (trimmed), e.g. a container secret.
    #[arg(long, env = "ARLEQUIN_TOKEN_FILE", conflicts_with = "token")]
    token_file: Option<PathBuf>,
    /// TLS certificate (PEM); with --tls-key, serves TLS only.
    #[arg(long, requires = "tls_key")]
    tls_cert: Option<PathBuf>,
    /// TLS private key (PEM).
    #[arg(long, requires = "tls_cert")]
    tls_key: Option<PathBuf>,
    /// Largest budget of one job, in runs.
    #[arg(long, default_value_t = Limits::default().max_budget)]
    max_budget: u64,
    /// Largest number of robots of one job.
    #[arg(long, default_value_t = Limits::default().max_robots)]
    max_robots: u32,
    /// Longest run of one job, in seconds.
    #[arg(long, default_value_t = Limits::default().max_duration_s)]
    max_duration: f64,
    /// Largest number of jobs running at once.
    #[arg(long, default_value_t = Limits::default().max_jobs)]
    max_jobs: usize,
    /// Largest request message, in bytes.
    #[arg(long, default_value_t = 4 << 20)]
    max_message_bytes: usize,
    /// Shortest task lease, in seconds (a lease is also at least 10 x the median run time).
    #[arg(long, default_value_t = 10.0)]
    min_lease: f64,
    /// A worker silent for this many seconds is dropped and its runs re-queued.
    #[arg(long, default_value_t = 10.0)]
    worker_timeout: f64,
    /// Share of the workers' results verified by re-execution, in [0, 1]: a worker's first
    /// result and then every ceil(1/F)-th one (0: off, 1: every result); results are held
    /// until a later result of the same worker is verified.
    #[arg(long, default_value_t = 0.01)]
    verify_fraction: f64,
}

/// Checks a `--verify-fraction` value.
pub fn verify_fraction(v: f64) -> Result<f64, CliError> {
    if (0.0..=1.0).contains(&v) {
        Ok(v)
    } else {
        Err(CliError::usage(format!(
            "--verify-fraction {v}: must be a number from 0 (off) to 1 (every result)"
        )))
    }
}

/// Runs `arlequin serve`.
pub fn run(args: ServeArgs) -> Result<(), CliError> {
    let token = resolve_token(
        args.token.as_deref(),
        args.token_file.as_deref(),
        TokenFlags::ARLEQUIN,
    )?;
    let seconds = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 && v < 1e6 {
            Ok(Duration::from_secs_f64(v))
        } else {
            Err(CliError::usage(format!(
                "--{name} {v}: must be a positive number of seconds"
            )))
        }
    };
    let mut config = ServeConfig::new(args.store.clone());
    config.token = token;
    config.tls = args.tls_cert.clone().zip(args.tls_key.clone());
    config.limits = Limits {
        max_budget: args.max_budget,
        max_robots: args.max_robots,
        max_duration_s: args.max_duration,
        max_jobs: args.max_jobs,
    };
    config.max_message_bytes = args.max_message_bytes;
    config.dispatch.min_lease = seconds("min-lease", args.min_lease)?;
    config.dispatch.worker_timeout = seconds("worker-timeout", args.worker_timeout)?;
    config.dispatch.verify_fraction = verify_fraction(args.verify_fraction)?;
    tracing::info!(
        verify_fraction = config.dispatch.verify_fraction,
        "verification by re-execution"
    );
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|e| CliError {
            code: 1,
            message: format!("cannot start the runtime: {e}"),
        })?;
    runtime.block_on(async move {
        let listener = tokio::net::TcpListener::bind(&args.listen)
            .await
            .map_err(|e| CliError::usage(format!("--listen {}: {e}", args.listen)))?;
        if let Ok(addr) = listener.local_addr() {
            println!("listening on {addr}");
            let _ = std::io::stdout().flush();
        }
        let shutdown = CancellationToken::new();
        let signals = shutdown.clone();
        let signal = shutdown_signal();
        tokio::spawn(async move {
            signal.await;
            signals.cancel();
        });
        service::serve(config, listener, shutdown)
            .await
            .map_err(|e| match e {
                service::ServeError::Store(e) => CliError::usage(e.to_string()),
                e => CliError {
                    code: 1,
                    message: e.to_string(),
                },
            })
    })
}

/// Arguments of `arlequin health`.
#[derive(Debug, clap::Args)]
pub struct HealthArgs {
    /// Address of the coordinator (host:port or URL).
    #[arg(long, default_value = "127.0.0.1:50051")]
    addr: String,
    /// Service to check ("" = the whole server).
    #[arg(long, default_value = "")]
    service: String,
    /// Give up after this many milliseconds.
    #[arg(long, default_value_t = 2000)]
    timeout_ms: u64,
}

/// Runs `arlequin health`: exit 0 when serving, 1 otherwise (2 for a malformed address).
pub fn health(args: HealthArgs) -> Result<(), CliError> {
    let timeout = Duration::from_millis(args.timeout_ms);
    block_on(async { Ok(health_check(&args.addr, &args.service, timeout).await?) })?;
    println!("serving");
    Ok(())
}
