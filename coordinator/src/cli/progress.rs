//! Progress bars of the long commands: an indicatif bar on a terminal, and, when stderr is not
//! one (a job under `nohup`, in a container, in CI), one log line a minute with the same
//! counters, so that a run of hours still says how far it is.

use indicatif::{ProgressBar, ProgressStyle, WeakProgressBar};
use std::time::Duration;

/// The usual bar: runs done of the total, elapsed time, estimated time left and a message.
pub const RUNS: &str = "{bar:30} {pos}/{len} runs [{elapsed_precise}<{eta_precise}] {msg}";

/// Interval of the log lines written in place of a hidden bar, unless the environment
/// variable `ARLEQUIN_PROGRESS_EVERY` gives another number of seconds (at least 0.1, decimals
/// allowed).
pub const LOG_INTERVAL: Duration = Duration::from_secs(60);

/// The interval of the log lines: `ARLEQUIN_PROGRESS_EVERY` seconds, else [`LOG_INTERVAL`].
fn log_interval() -> Duration {
    let Ok(text) = std::env::var("ARLEQUIN_PROGRESS_EVERY") else {
        return LOG_INTERVAL;
    };
    match text.trim().parse::<f64>() {
        Ok(s) if (0.1..=1e6).contains(&s) => Duration::from_secs_f64(s),
        _ => {
            tracing::warn!(
                "ARLEQUIN_PROGRESS_EVERY={text}: not a number of seconds from 0.1 to 1000000; using {}",
                LOG_INTERVAL.as_secs()
            );
            LOG_INTERVAL
        }
    }
}

/// A bar of `len` steps drawn with `template`; `what` names the work in the log lines.
pub fn bar(len: u64, template: &str, what: &'static str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(ProgressStyle::with_template(template).expect("static template"));
    if bar.is_hidden() {
        log_while_alive(bar.downgrade(), what);
    }
    bar
}

/// Logs the bar's counters every [`log_interval`] (target `progress`, level info) until it is
/// finished or dropped. The thread holds only a weak reference, so it never keeps a bar alive.
fn log_while_alive(weak: WeakProgressBar, what: &'static str) {
    let interval = log_interval();
    let spawned = std::thread::Builder::new()
        .name("progress-log".into())
        .spawn(move || {
            let tick = Duration::from_millis(50).min(interval);
            let mut waited = Duration::ZERO;
            loop {
                std::thread::sleep(tick);
                waited += tick;
                let Some(bar) = weak.upgrade() else { return };
                if bar.is_finished() {
                    return;
                }
                if waited < interval {
                    continue;
                }
                waited = Duration::ZERO;
                let done = bar.position();
                let total = bar.length().unwrap_or(0);
                let eta = bar.eta().as_secs();
                tracing::info!(
                    target: "progress",
                    done,
                    total,
                    elapsed_s = bar.elapsed().as_secs(),
                    eta_s = eta,
                    "{what}: {done}/{total} runs {}",
                    bar.message()
                );
            }
        });
    if let Err(e) = spawned {
        tracing::warn!("no progress log lines: cannot start their thread: {e}");
    }
}
