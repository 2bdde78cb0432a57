//! `arlequin experiment --coordinator URL`: a study whose designs run as jobs of a coordinator
//! with workers gives the same results as the embedded study; killed mid-study and started
//! again, it follows the jobs it submitted instead of submitting them again; a part of the
//! study (`--cells`) submits only its designs and merges with an embedded part into the embedded
//! results; a finished study run again asks the coordinator nothing; a coordinator with no room for another job makes it
//! wait, not fail.

use super::cluster::{self, Coordinator, Worker};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn config(dir: &Path) -> std::path::PathBuf {
    let modules = tests::workspace_root().join("docs/modules-reduced.json");
    let text = format!(
        r#"
missions = ["foraging"]
methods = ["chocolate", "evostick", "arlequin"]
designs = 1
budget = 2000
assessment_seeds = 3
seed = 5
robots = 5
duration = 5
modules = "{}"
"#,
        modules.display()
    );
    let path = dir.join("study.toml");
    std::fs::write(&path, text).expect("write the configuration");
    path
}

fn experiment(config: &Path, out: &Path, coordinator: Option<&str>) -> Command {
    let mut cmd = Command::new(tests::arlequin_bin());
    cmd.args(["experiment", "--threads", "1", "--json", "--config"])
        .arg(config)
        .arg("--out")
        .arg(out);
    if let Some(url) = coordinator {
        cmd.args(["--coordinator", url]);
    }
    cmd
}

fn run_json(mut cmd: Command) -> serde_json::Value {
    let out = cmd.output().expect("arlequin experiment runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON summary")
}

fn designs(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("results.json")).expect("results.json");
    let value: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    value["designs"].clone()
}

fn remote_job_count(out: &Path) -> usize {
    std::fs::read_to_string(out.join("remote-jobs.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| {
            v["coordinators"].as_object().map(|m| {
                m.values()
                    .filter_map(|c| c.as_object())
                    .map(|c| c.len())
                    .sum()
            })
        })
        .unwrap_or(0)
}

#[test]
fn a_study_on_a_coordinator_equals_the_embedded_study_and_resumes_its_jobs() {
    let dir = tempfile::tempdir().expect("temp dir");
    let config = config(dir.path());
    let embedded_out = dir.path().join("embedded");
    let embedded = run_json(experiment(&config, &embedded_out, None));
    assert_eq!(embedded["designs_remote"], 0);

    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", &[]);
    let url = coordinator.url();
    let _workers: Vec<Worker> = (0..2)
        .map(|_| Worker::start(dir.path(), &url, 1, &[]))
        .collect();
    let remote_out = dir.path().join("remote");

    // Killed as soon as it has submitted every design, then started again.
    let mut first = experiment(&config, &remote_out, Some(&url))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("arlequin experiment starts");
    let started = Instant::now();
    while remote_job_count(&remote_out) < 3 {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the experiment did not submit its three designs"
        );
        if first.try_wait().expect("status").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = first.kill();
    let _ = first.wait();

    let second = run_json(experiment(&config, &remote_out, Some(&url)));
    assert_eq!(designs(&remote_out), designs(&embedded_out));
    let rt = cluster::runtime();
    let jobs = rt.block_on(async {
        let mut client = cluster::client(&url).await;
        client
            .list(proto::v1::ListRequest {})
            .await
            .expect("list")
            .into_inner()
            .jobs
    });
    assert_eq!(jobs.len(), 3, "a design was submitted twice: {jobs:?}");
    assert_eq!(
        second["designs_remote"].as_u64().unwrap_or(0)
            + second["designs_resumed"].as_u64().unwrap_or(0),
        3,
        "{second}"
    );

    // A part of the study on the coordinator submits only its cells' designs, and merges with
    // an embedded part into the embedded study's results.json, byte for byte.
    let part_out = dir.path().join("part-remote");
    let mut cmd = experiment(&config, &part_out, Some(&url));
    cmd.args(["--cells", "foraging:chocolate,foraging:evostick"]);
    let part = run_json(cmd);
    assert_eq!(part["designs"], 2, "{part}");
    assert_eq!(part["designs_remote"], 2, "{part}");
    assert_eq!(remote_job_count(&part_out), 2);
    let mut cmd = experiment(&config, &dir.path().join("part-local"), None);
    cmd.args(["--cells", "foraging:arlequin"]);
    let local = run_json(cmd);
    let merged = dir.path().join("merged");
    let out = Command::new(tests::arlequin_bin())
        .args(["experiment", "merge"])
        .arg(part["part"].as_str().expect("the part's file"))
        .arg(local["part"].as_str().expect("the part's file"))
        .arg("--out")
        .arg(&merged)
        .output()
        .expect("arlequin experiment merge runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        std::fs::read(merged.join("results.json")).expect("merged")
            == std::fs::read(embedded_out.join("results.json")).expect("embedded")
    );

    // Everything is in the experiment's store now: nothing is asked of the coordinator.
    drop(coordinator);
    let third = run_json(experiment(&config, &remote_out, Some(&url)));
    assert_eq!(third["designs_resumed"], 3, "{third}");
    assert_eq!(third["designs_remote"], 0, "{third}");
    assert_eq!(third["simulated_now"], 0, "{third}");

    // A coordinator that runs one job at a time answers RESOURCE_EXHAUSTED to the second and
    // third submissions: the experiment waits for room and still gives the same designs.
    let single = Coordinator::start(
        &dir.path().join("store1"),
        "127.0.0.1:0",
        &["--max-jobs", "1"],
    );
    let url = single.url();
    let _worker = Worker::start(dir.path(), &url, 2, &[]);
    let queued_out = dir.path().join("queued");
    let out = experiment(&config, &queued_out, Some(&url))
        .env("ARLEQUIN_LOG", "info")
        .output()
        .expect("arlequin experiment runs");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{log}");
    assert!(
        log.contains("waiting for room"),
        "no submission was refused: {log}"
    );
    let queued: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    assert_eq!(queued["designs_remote"], 3, "{queued}");
    assert_eq!(designs(&queued_out), designs(&embedded_out));
}
