//! A user's mission file through the service: submitted with the job (`mission_file`), sent to
//! the workers with every task, it gives the design that `arlequin design --mission-file` gives
//! embedded; the mission is minimised, so the best elite has the lowest mean.

use super::cluster::{self, Coordinator, Worker};
use proto::v1;
use std::process::Command;
use std::time::Duration;

const BUDGET: u64 = 1350;
const SEED: u64 = 5;

/// SPC's file under another name, with 6 robots and 5-s runs.
fn mission_text() -> String {
    let out = Command::new(tests::arlequin_bin())
        .args(["missions", "--describe", "spc"])
        .output()
        .expect("arlequin missions runs");
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .expect("UTF-8")
        .replace("name = \"spc\"", "name = \"small-spc\"")
        .replace("robots = 20", "robots = 6")
        .replace("duration_s = 120", "duration_s = 5")
}

#[test]
fn a_mission_file_design_on_workers_equals_the_embedded_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    let file = dir.path().join("small-spc.toml");
    std::fs::write(&file, mission_text()).expect("write the mission file");
    let out = Command::new(tests::arlequin_bin())
        .args(["design", "--method", "chocolate", "--mission-file"])
        .arg(&file)
        .args(["--budget", &BUDGET.to_string(), "--seed", &SEED.to_string()])
        .args(["--assess", "0", "--threads", "2", "--json"])
        .output()
        .expect("arlequin design runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    let embedded: Vec<(String, f64)> = r["elites"]
        .as_array()
        .expect("elites")
        .iter()
        .map(|e| {
            (
                e["fsm"].as_str().unwrap().to_owned(),
                e["race_mean"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(r["mission"], "small-spc", "{r}");

    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", &[]);
    let _workers: Vec<Worker> = (0..2)
        .map(|_| Worker::start(dir.path(), &coordinator.url(), 1, &[]))
        .collect();
    let result = cluster::runtime().block_on(async {
        let mut client = cluster::client(&coordinator.url()).await;
        let spec = v1::JobSpec {
            method: "chocolate".into(),
            mission_file: std::fs::read_to_string(&file).unwrap(),
            budget: BUDGET,
            seed: SEED,
            ..Default::default()
        };
        let id = cluster::submit(&mut client, spec).await;
        cluster::wait_result(&mut client, id, Duration::from_secs(240)).await
    });
    let remote: Vec<(String, f64)> = result
        .elites
        .iter()
        .map(|e| (e.text.clone(), e.mean_score))
        .collect();
    assert_eq!(remote, embedded);
    // Minimised: the best (first) elite has the lowest race mean of SPC's own scores.
    let best = remote[0].1;
    assert!(remote.iter().all(|(_, m)| best <= *m), "{remote:?}");
    assert!((0.0..=20.625).contains(&best), "{best}");
}
