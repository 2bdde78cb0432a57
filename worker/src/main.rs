//! The `arlequin-worker` binary: parses the command line, sets up logging and signals, and
//! runs the worker (or, with `health`, checks a worker's health endpoint).
//!
//! Exit codes: 0 after SIGTERM or Ctrl-C, 1 when the coordinator refuses the worker or on a
//! fatal error, 2 for bad command-line input.

use clap::parser::ValueSource;
use clap::{ArgMatches, Args, CommandFactory, FromArgMatches, Parser, Subcommand};
use proto::transport::{Signal, TokenFlags, TransportError, resolve_token, shutdown_signal};
use std::future::Future;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;
use tokio_util::sync::CancellationToken;
use worker::config::{DEFAULT_COORDINATOR, MAX_NAME_BYTES, MAX_SLOTS};
use worker::{WorkerConfig, WorkerError};

/// How long the process waits for the worker to wind down after a signal before exiting anyway.
const SHUTDOWN_GRACE: Duration = Duration::from_millis(900);

/// Stateless arlequin worker: dials the coordinator and evaluates simulation runs for it.
#[derive(Debug, Parser)]
#[command(
    name = "arlequin-worker",
    version,
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check a worker's health endpoint: print "serving" and exit 0 if it is SERVING, else
    /// print why and exit 1 (for container health checks).
    Health(HealthArgs),
}

/// Options of the worker itself (the default action).
#[derive(Debug, Args)]
struct RunArgs {
    /// Coordinator URL, http://HOST:PORT or https://HOST:PORT (the latter needs --ca-cert).
    #[arg(long, value_name = "URL", env = "ARLEQUIN_COORDINATOR", default_value = DEFAULT_COORDINATOR)]
    coordinator: String,
    /// Runs evaluated at once, 1 to 4096 [default: the number of available cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=MAX_SLOTS as i64))]
    slots: Option<u32>,
    /// Name shown in the coordinator's logs, at most 256 bytes [default: HOST-PID].
    #[arg(long, value_name = "NAME", value_parser = parse_name)]
    name: Option<String>,
    /// Bearer token sent to the coordinator.
    #[arg(
        long,
        value_name = "TOKEN",
        env = "ARLEQUIN_TOKEN",
        hide_env_values = true
    )]
    token: Option<String>,
    /// File holding the bearer token (its content is trimmed).
    #[arg(long, value_name = "FILE", env = "ARLEQUIN_TOKEN_FILE")]
    token_file: Option<PathBuf>,
    /// PEM file of the CA that signed the coordinator's certificate (enables TLS; needs an
    /// https:// URL).
    #[arg(long, value_name = "FILE")]
    ca_cert: Option<PathBuf>,
    /// Name to verify in the coordinator's certificate [default: the URL's host].
    #[arg(long, value_name = "NAME", requires = "ca_cert")]
    tls_domain: Option<String>,
    /// Serve the gRPC health service on this address (SERVING only while connected).
    #[arg(long, value_name = "ADDR")]
    health_listen: Option<SocketAddr>,
    /// Benchmarking only: answer every task at once with a pseudo-score of its key.
    #[arg(long, hide = true)]
    trivial: bool,
}

/// Options of `arlequin-worker health`.
#[derive(Debug, Args)]
struct HealthArgs {
    /// Address of the health endpoint, HOST:PORT (or http://HOST:PORT).
    #[arg(long, value_name = "ADDR")]
    addr: String,
    /// Give up after this many milliseconds.
    #[arg(long, value_name = "MS", default_value_t = 2000)]
    timeout_ms: u64,
}

fn parse_name(s: &str) -> Result<String, String> {
    if s.is_empty() {
        Err("the name must not be empty".into())
    } else if s.len() > MAX_NAME_BYTES {
        Err(format!("{} bytes, at most {MAX_NAME_BYTES}", s.len()))
    } else {
        Ok(s.to_owned())
    }
}

fn main() -> ExitCode {
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match cli.command {
        Some(Command::Health(args)) => health(&args),
        None => match token(&cli.run, &matches) {
            Ok(token) => run(cli.run, token),
            Err(e) => config_error(&e.to_string()),
        },
    }
}

/// The token to send: `--token` or `--token-file` (or their environment variables); one given
/// on the command line overrides the other's environment variable; both on the command line,
/// or both from the environment, clash.
fn token(args: &RunArgs, matches: &ArgMatches) -> Result<Option<String>, TransportError> {
    let from_command_line = |id| matches.value_source(id) == Some(ValueSource::CommandLine);
    let (mut token, mut file) = (args.token.as_deref(), args.token_file.as_deref());
    if token.is_some() && file.is_some() {
        match (from_command_line("token"), from_command_line("token_file")) {
            (true, false) => file = None,
            (false, true) => token = None,
            _ => return Err(TransportError::TokenTwice(TokenFlags::ARLEQUIN)),
        }
    }
    // An empty token (say, ARLEQUIN_TOKEN= in a compose file) means none.
    let token = token.filter(|t| !t.trim().is_empty());
    resolve_token(token, file, TokenFlags::ARLEQUIN)
}

fn runtime() -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .thread_name("worker-io")
        .enable_all()
        .build()
}

fn health(args: &HealthArgs) -> ExitCode {
    let checked = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(rt) => rt.block_on(worker::health::check(
            &args.addr,
            Duration::from_millis(args.timeout_ms),
        )),
        Err(e) => Err(format!("cannot start a runtime: {e}")),
    };
    match checked {
        Ok(()) => {
            println!("serving");
            ExitCode::SUCCESS
        }
        Err(why) => {
            eprintln!("{why}");
            ExitCode::FAILURE
        }
    }
}

fn config_error(message: &str) -> ExitCode {
    eprintln!("error: {message}");
    ExitCode::from(2)
}

fn run(args: RunArgs, token: Option<String>) -> ExitCode {
    init_logging();
    let mut config = WorkerConfig::new(args.coordinator);
    if let Some(slots) = args.slots {
        config.slots = slots;
    }
    if let Some(name) = args.name {
        config.name = name;
    }
    config.token = token;
    config.ca_cert = args.ca_cert;
    config.tls_domain = args.tls_domain;
    config.health_listen = args.health_listen;
    config.trivial = args.trivial;

    let rt = match runtime() {
        Ok(rt) => rt,
        Err(e) => {
            eprintln!("error: cannot start the async runtime: {e}");
            return ExitCode::FAILURE;
        }
    };
    let result = rt.block_on(async {
        let shutdown = CancellationToken::new();
        tokio::spawn(on_signal(shutdown_signal(), shutdown.clone()));
        worker::run(config, shutdown).await
    });
    let code = match result {
        Ok(()) => {
            tracing::info!("worker stopped");
            0
        }
        Err(WorkerError::Config(message)) => {
            eprintln!("error: {message}");
            2
        }
        Err(e) => {
            tracing::error!("worker failed: {e}");
            1
        }
    };
    // Abandoned simulations may still occupy the pool: do not wait for them.
    std::process::exit(code)
}

/// Cancels `shutdown` when `signal` (SIGTERM or Ctrl-C) arrives, then makes sure the process
/// ends promptly.
async fn on_signal(signal: impl Future<Output = Signal>, shutdown: CancellationToken) {
    match signal.await {
        Signal::Interrupt => tracing::info!("interrupted: shutting down"),
        Signal::Terminate => tracing::info!("SIGTERM: shutting down"),
    }
    shutdown.cancel();
    tokio::time::sleep(SHUTDOWN_GRACE).await;
    tracing::warn!("the worker did not stop in time: exiting");
    std::process::exit(0);
}

fn init_logging() {
    use std::io::IsTerminal;
    use tracing_subscriber::EnvFilter;
    let filter = EnvFilter::try_from_env("ARLEQUIN_LOG").unwrap_or_else(|_| EnvFilter::new("info"));
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .with_env_filter(filter)
        .init();
}
