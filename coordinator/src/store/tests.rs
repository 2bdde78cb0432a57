//! Tests of the sled store through its public API: refusal of foreign stores and records, one
//! owner per directory, clear errors, and records that read back equal (also after reopening).

use super::*;
use crate::engine::JobSpec;
use crate::irace::iterated::RacingOptions;
use crate::methods::{MethodOptions, RacingJobOptions};
use crate::optimizer::{Candidate, DesignResult, Elite};
use sim_core::controllers::pfsm::parse_config;
use sim_core::{ControlSoftware, EvalKey, MissionId, MissionSpec, ModelParams};

fn spec() -> JobSpec {
    JobSpec {
        options: MethodOptions::Chocolate(RacingJobOptions {
            racing: RacingOptions {
                elitist: true,
                confidence: 0.9,
                ..RacingOptions::default()
            },
        }),
        mission: MissionSpec {
            ticks: 50,
            robots: 5,
            ..MissionSpec::new(MissionId::Foraging)
        },
        model: ModelParams::DESIGN,
        budget: 100,
        seed: 7,
    }
}

fn candidates() -> Vec<Candidate> {
    [
        "--nstates 1 --s0 0 --rwm0 50",
        "--nstates 2 --s0 0 --rwm0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1",
        "--nstates 1 --s0 4 --att0 2.5",
    ]
    .iter()
    .zip(0..)
    .map(|(text, id)| Candidate {
        id,
        control: ControlSoftware::Fsm(parse_config(text).unwrap()),
        text: (*text).to_owned(),
    })
    .collect()
}

#[test]
fn a_store_of_another_format_version_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    drop(Store::open(dir.path()).unwrap());
    let write_meta = |value: &[u8]| {
        let db = reopen_raw(dir.path());
        db.open_tree("meta")
            .unwrap()
            .insert("format", value)
            .unwrap();
        db.flush().unwrap();
    };
    write_meta(br#"{"format":"arlequin-store","version":99}"#);
    let err = Store::open(dir.path()).unwrap_err();
    assert!(
        matches!(
            err,
            StoreError::FormatVersion {
                found: 99,
                expected: 1,
                ..
            }
        ),
        "{err}"
    );
    let text = err.to_string();
    assert!(
        text.contains("format version 99") && text.contains("format version 1"),
        "{text}"
    );
    write_meta(b"garbage");
    let err = Store::open(dir.path()).unwrap_err();
    assert!(matches!(err, StoreError::BadFormat { .. }), "{err}");
}

#[test]
fn a_store_of_another_model_version_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    store.create_job(&spec()).unwrap();
    drop(store);
    // This build's own store reopens.
    drop(Store::open(dir.path()).unwrap());
    let set_model = |value: Option<&[u8]>| {
        let db = reopen_raw(dir.path());
        let meta = db.open_tree("meta").unwrap();
        match value {
            Some(v) => meta.insert(super::META_MODEL_KEY, v).map(|_| ()),
            None => meta.remove(super::META_MODEL_KEY).map(|_| ()),
        }
        .unwrap();
        db.flush().unwrap();
    };
    // A store that predates the key and holds jobs was made by model 1.
    set_model(None);
    let found_before_key = Store::open(dir.path()).map(drop);
    if sim_core::MODEL_VERSION == 1 {
        assert!(found_before_key.is_ok());
    } else {
        let err = found_before_key.unwrap_err();
        assert!(
            matches!(err, StoreError::ModelVersion { found: 1, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("model version 1"), "{err}");
    }
    set_model(Some(b"999"));
    let err = Store::open(dir.path()).unwrap_err();
    assert!(
        matches!(err, StoreError::ModelVersion { found: 999, .. }),
        "{err}"
    );
    set_model(Some(b"two"));
    let err = Store::open(dir.path()).unwrap_err();
    assert!(matches!(err, StoreError::BadFormat { .. }), "{err}");
}

#[test]
fn a_record_of_another_version_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let job = Store::open(dir.path())
        .unwrap()
        .create_job(&spec())
        .unwrap();
    {
        let db = reopen_raw(dir.path());
        let jobs = db.open_tree("jobs").unwrap();
        let bytes = jobs.get(job.to_be_bytes()).unwrap().unwrap();
        let text = String::from_utf8(bytes.to_vec()).unwrap();
        jobs.insert(
            job.to_be_bytes(),
            text.replacen(r#""version":1"#, r#""version":2"#, 1)
                .as_bytes(),
        )
        .unwrap();
        db.flush().unwrap();
    }
    let store = Store::open(dir.path()).unwrap();
    let err = store.job(job).unwrap_err();
    assert!(
        matches!(
            err,
            StoreError::RecordVersion {
                what: "job",
                found: 2,
                expected: 1
            }
        ),
        "{err}"
    );
}

#[test]
fn a_store_has_one_owner_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    // flock locks belong to an open file: a second open in the same process is refused too.
    let err = Store::open(dir.path()).unwrap_err();
    assert!(matches!(err, StoreError::InUse { .. }), "{err}");
    let expected = format!(
        "store {} is in use by another process",
        dir.path().display()
    );
    assert_eq!(err.to_string(), expected);
    // sled's own lock on DIR/db refuses a raw sled open as well.
    assert!(sled::open(dir.path()).is_err());
    drop(store);
    Store::open(dir.path()).unwrap();
}

#[test]
fn an_unusable_directory_gives_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("file");
    std::fs::write(&file, b"").unwrap();
    let path = file.join("store");
    let err = Store::open(&path).unwrap_err();
    assert!(matches!(err, StoreError::Open { .. }), "{err}");
    assert!(
        err.to_string().contains(&path.display().to_string()),
        "{err}"
    );
}

#[test]
fn records_read_back_equal() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let spec = spec();
    let a = store.create_job(&spec).unwrap();
    let b = store
        .create_job(&JobSpec {
            seed: 5,
            ..spec.clone()
        })
        .unwrap();
    assert_eq!((a, b), (1, 2));
    let job = store.job(a).unwrap().unwrap();
    assert_eq!(
        (job.id, &job.spec, &job.status),
        (a, &spec, &JobStatus::Running)
    );
    assert!(job.result.is_none() && job.created_ms > 0);

    let candidates = candidates();
    assert_eq!(
        store.put_candidates(a, &candidates).unwrap(),
        candidates.len()
    );
    assert_eq!(store.put_candidates(a, &candidates).unwrap(), 0);
    assert_eq!(store.candidates(a).unwrap(), candidates);
    assert!(store.candidates(b).unwrap().is_empty());
    let mut changed = candidates[1].clone();
    changed.text.push(' ');
    let err = store.put_candidates(a, &[changed]).unwrap_err();
    assert!(
        matches!(err, StoreError::CandidateConflict { job: 1, id: 1 }),
        "{err}"
    );

    for status in [
        JobStatus::Cancelled,
        JobStatus::Failed("boom".into()),
        JobStatus::Running,
    ] {
        store.set_status(b, &status).unwrap();
        assert_eq!(store.job(b).unwrap().unwrap().status, status);
    }
    let result = DesignResult {
        elites: candidates[..2]
            .iter()
            .zip([(0.1 + 0.2, 3), (1.0 / 3.0, 2)])
            .map(|(c, (mean_score, runs))| Elite {
                candidate: c.clone(),
                mean_score,
                runs,
            })
            .collect(),
        budget_used: 9,
    };
    store.finish_job(a, &result).unwrap();
    store.flush().unwrap();
    drop(store);

    let store = Store::open(dir.path()).unwrap();
    let job = store.job(a).unwrap().unwrap();
    assert_eq!(
        (job.status, job.result),
        (JobStatus::Finished, Some(result))
    );
    assert_eq!(
        store
            .jobs()
            .unwrap()
            .iter()
            .map(|j| j.id)
            .collect::<Vec<_>>(),
        [1, 2]
    );
    assert_eq!(store.candidates(a).unwrap(), candidates);
    assert!(matches!(
        store.set_status(7, &JobStatus::Running),
        Err(StoreError::JobNotFound(7))
    ));
}

/// Opens the raw sled database once the store that used it has released it: sled's background
/// flusher may hold the file lock for a moment after the last handle is dropped.
fn reopen_raw(path: &std::path::Path) -> sled::Db {
    for _ in 0..200 {
        if let Ok(db) = sled::open(path) {
            return db;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    sled::open(path).expect("the store released its database")
}

#[test]
fn key_templates_give_the_canonical_keys() {
    use crate::store::keys::KeyTemplate;
    use sim_core::controllers::neural::Network;
    let network = Network::new(std::array::from_fn(|i| (i as f64 * 0.7).sin() * 3.0)).unwrap();
    let controls = [
        ControlSoftware::Fsm(
            parse_config("--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1")
                .unwrap(),
        ),
        ControlSoftware::Network(network),
    ];
    for control in controls {
        for model in [ModelParams::DESIGN, ModelParams::PSEUDO_REALITY] {
            let key = |seed| EvalKey {
                control: control.clone(),
                mission: MissionSpec::new(MissionId::Foraging),
                model,
                seed,
            };
            let template = KeyTemplate::new(&key(99)).unwrap();
            for seed in [0, 1, 10, 12345, u64::MAX] {
                assert_eq!(template.key(seed), StoredKey::new(&key(seed)).unwrap());
            }
        }
    }
}

#[test]
fn provenance_is_counted_per_producer_and_one_producer_is_purged() {
    use crate::evaluator::Origin;
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let fsm = parse_config("--nstates 1 --s0 0 --rwm0 50").unwrap();
    let key = |seed| {
        let k = EvalKey {
            control: ControlSoftware::Fsm(fsm.clone()),
            mission: MissionSpec::new(MissionId::Foraging),
            model: ModelParams::DESIGN,
            seed,
        };
        StoredKey::new(&k).unwrap()
    };
    let e = Evaluation {
        score: 3.0,
        ticks: 10,
        model_version: sim_core::MODEL_VERSION,
        diagnostics: Default::default(),
    };
    let by = |name: &str| Origin::Worker(name.into());
    store
        .put_attributed(
            1,
            &[
                (key(0), e, by("a")),
                (key(1), e, by("b")),
                (key(2), e, by("a")),
            ],
        )
        .unwrap();
    store.put_evaluations(1, &[(key(3), e)]).unwrap();
    let counts = store.workers().unwrap();
    let expected: Vec<(String, u64)> = vec![("a".into(), 2), ("b".into(), 1), ("local".into(), 1)];
    assert_eq!(counts.workers.into_iter().collect::<Vec<_>>(), expected);
    assert_eq!(store.provenance(&key(1)).unwrap().as_deref(), Some("b"));
    let purged = store.purge_worker("a").unwrap();
    assert_eq!(purged.evaluations, 2);
    assert!(store.evaluation(&key(0)).unwrap().is_none());
    assert!(store.evaluation(&key(2)).unwrap().is_none());
    assert!(
        store.evaluation(&key(1)).unwrap().is_some(),
        "only a's are removed"
    );
    assert_eq!(store.evaluation_count(), 2);
    assert_eq!(store.purge_worker("a").unwrap().evaluations, 0);
    assert_eq!(store.workers().unwrap().without_provenance, 0);
}
