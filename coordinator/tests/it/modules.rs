//! The Arlequin module-set file: JSON write/read round trip, every validation error, and the
//! export/import of modules as NEAT 1.2 genome files.

use coordinator::modules::{
    FORMAT, Module, ModuleError, ModuleSet, N_MODULES, NEAT_FILE_NAMES, Provenance,
};
use sim_core::controllers::neural::{Network, read_neat_genome};
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use sim_core::rng::{Rng, Stream};

fn provenance(k: usize) -> Provenance {
    Provenance {
        seed: 100 + k as u64,
        budget_per_design: 200_000,
        designs: 3,
        reevaluations: 20,
        design_scores: vec![0.1 + k as f64, -2.5e-7, 3038.123456789],
        reevaluation_mean: 1.0 / 3.0 + k as f64,
        mission: [
            "exploration",
            "stop",
            "phototaxis",
            "anti-phototaxis",
            "attraction",
            "repulsion",
        ][k]
            .to_owned(),
        model_version: sim_core::MODEL_VERSION,
    }
}

fn network(k: usize) -> Network {
    let mut rng = Rng::stream(k as u64, Stream::Model, 0);
    let w: [f64; 50] = std::array::from_fn(|_| 10.0 * rng.uniform() - 5.0);
    Network::new(w).unwrap()
}

fn sample() -> ModuleSet {
    let modules = (0..N_MODULES)
        .map(|k| Module::new(k, &network(k), provenance(k)))
        .collect();
    ModuleSet::new(modules, "sample").unwrap()
}

/// The JSON value of `sample()`, edited by `edit`, read back: the error's message.
fn reject(edit: impl FnOnce(&mut serde_json::Value)) -> (ModuleError, String) {
    let mut v: serde_json::Value = serde_json::from_str(&sample().to_json()).unwrap();
    edit(&mut v);
    let e = ModuleSet::from_json(&v.to_string()).unwrap_err();
    let m = e.to_string();
    (e, m)
}

fn has_all(m: &str, words: &[&str]) {
    assert!(words.iter().all(|w| m.contains(w)), "{m}");
}

#[test]
fn write_read_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("modules.json");
    let set = sample();
    set.write(&path).unwrap();
    let back = ModuleSet::read(&path).unwrap();
    assert_eq!(back, set);
    for (k, name) in BEHAVIOUR_NAMES.iter().enumerate() {
        assert_eq!(back.network(k), network(k), "exact weights");
        assert_eq!(back.modules[k].behaviour, *name);
    }
    assert_eq!(ModuleSet::from_json(&set.to_json()).unwrap(), set);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"format\": \"arlequin-modules\"") && text.contains("\"version\": 1"));
    assert!(text.contains("\"behaviour\": \"anti-phototaxis\""));
}

#[test]
fn refuses_other_versions_and_formats() {
    let (e, m) = reject(|v| v["version"] = 2.into());
    assert!(matches!(e, ModuleError::Version { .. }), "{e:?}");
    has_all(&m, &["<json>", "`version`", "version 2", "version 1"]);
    // A newer version is refused by its version, whatever fields it added.
    let (_, m) = reject(|v| {
        v["version"] = 3.into();
        v["extras"] = "new".into();
    });
    has_all(&m, &["version 3", "version 1"]);
    let (_, m) = reject(|v| v["version"] = "1".into());
    has_all(&m, &["`version`", "integer 1", "\"1\""]);
    let (_, m) = reject(|v| drop(v.as_object_mut().unwrap().remove("version")));
    has_all(&m, &["`version`", "found nothing"]);
    let (_, m) = reject(|v| v["format"] = "evostick".into());
    has_all(&m, &["`format`", FORMAT, "evostick"]);
    let (e, m) = reject(|v| *v = serde_json::json!([1, 2]));
    assert!(matches!(e, ModuleError::Invalid { .. }), "{m}");
    let e = ModuleSet::from_json("{ \"format\": ").unwrap_err();
    assert!(matches!(e, ModuleError::Json { .. }), "{e}");
}

#[test]
fn refuses_unknown_fields() {
    let (_, m) = reject(|v| v["comment"] = "hi".into());
    has_all(&m, &["unknown field `comment`", "`modules`"]);
    let (_, m) = reject(|v| v["modules"][2]["alpha"] = 1.into());
    has_all(&m, &["unknown field `alpha`", "`weights`"]);
    let (_, m) = reject(|v| v["modules"][0]["provenance"]["host"] = "x".into());
    has_all(&m, &["unknown field `host`", "`mission`"]);
    let (_, m) = reject(|v| {
        drop(
            v["modules"][0]["provenance"]
                .as_object_mut()
                .unwrap()
                .remove("seed"),
        )
    });
    has_all(&m, &["missing field `seed`"]);
}

#[test]
fn refuses_wrong_behaviours() {
    let (_, m) = reject(|v| drop(v["modules"].as_array_mut().unwrap().pop()));
    has_all(
        &m,
        &[
            "`modules`",
            "exactly 6",
            "found 5",
            "exploration, stop, phototaxis",
        ],
    );
    let (_, m) = reject(|v| {
        let extra = v["modules"][5].clone();
        v["modules"].as_array_mut().unwrap().push(extra);
    });
    has_all(&m, &["exactly 6", "found 7"]);
    let (_, m) = reject(|v| v["modules"].as_array_mut().unwrap().swap(1, 2));
    has_all(
        &m,
        &[
            "`modules[1].behaviour`",
            "\"phototaxis\" (behaviour 2)",
            "\"stop\" was expected",
            "id order",
        ],
    );
    let (_, m) = reject(|v| v["modules"][4]["behaviour"] = "anti-phototaxis".into());
    has_all(&m, &["`modules[4].behaviour`", "once, in id order"]);
    let (_, m) = reject(|v| v["modules"][3]["behaviour"] = "antiphototaxis".into());
    has_all(
        &m,
        &[
            "`modules[3].behaviour`",
            "unknown behaviour \"antiphototaxis\"",
            "anti-phototaxis, attraction",
        ],
    );
}

#[test]
fn refuses_bad_weights() {
    let (_, m) = reject(|v| drop(v["modules"][1]["weights"].as_array_mut().unwrap().pop()));
    has_all(
        &m,
        &[
            "`modules[1].weights`",
            "expected 50 weights, got 49",
            "[-5, 5]",
        ],
    );
    let (_, m) = reject(|v| v["modules"][2]["weights"][17] = 5.5.into());
    has_all(&m, &["`modules[2].weights[17]`", "5.5", "[-5, 5]"]);
    let (_, m) = reject(|v| v["modules"][5]["weights"][0] = (-7).into());
    has_all(&m, &["`modules[5].weights[0]`", "-7"]);
    let (e, _) = reject(|v| v["modules"][5]["weights"][0] = "x".into());
    assert!(matches!(e, ModuleError::Json { .. }), "{e:?}");
    // Non-finite weights cannot be written: `write` validates first.
    let mut set = sample();
    set.modules[3].weights[9] = f64::NAN;
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.json");
    let m = set.write(&path).unwrap_err().to_string();
    has_all(
        &m,
        &["bad.json", "`modules[3].weights[9]`", "NaN", "finite"],
    );
    assert!(!path.exists());
}

#[test]
fn refuses_bad_provenance() {
    let (_, m) = reject(|v| v["modules"][0]["provenance"]["designs"] = 4.into());
    has_all(
        &m,
        &[
            "`modules[0].provenance.design_scores`",
            "holds 3 scores",
            "`designs` is 4",
        ],
    );
    let (_, m) = reject(|v| v["modules"][2]["provenance"]["mission"] = "dance".into());
    has_all(
        &m,
        &[
            "`modules[2].provenance.mission`",
            "unknown mission `dance`",
            "foraging",
        ],
    );
    let (_, m) = reject(|v| v["modules"][2]["provenance"]["seed"] = (-1).into());
    has_all(&m, &["invalid value", "u64"]);
    let mut set = sample();
    set.modules[1].provenance.reevaluation_mean = f64::INFINITY;
    let m = set.validate("x.json").unwrap_err().to_string();
    has_all(
        &m,
        &[
            "x.json",
            "`modules[1].provenance.reevaluation_mean`",
            "finite",
        ],
    );
    set.modules[1].provenance.reevaluation_mean = 0.0;
    set.modules[1].provenance.design_scores[2] = f64::NAN;
    let m = set.validate("x.json").unwrap_err().to_string();
    has_all(&m, &["`modules[1].provenance.design_scores[2]`", "finite"]);
}

#[test]
fn read_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("absent.json");
    let e = ModuleSet::read(&path).unwrap_err();
    assert!(matches!(e, ModuleError::Io { .. }) && e.to_string().contains("absent.json"));
    std::fs::write(
        &path,
        sample()
            .to_json()
            .replace("\"version\": 1", "\"version\": 9"),
    )
    .unwrap();
    has_all(
        &ModuleSet::read(&path).unwrap_err().to_string(),
        &["absent.json", "version 9"],
    );
}

#[test]
fn neat_export_import_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let gen_dir = dir.path().join("gen");
    let set = sample();
    let path = set.export_neat(3, &gen_dir).unwrap();
    assert_eq!(path, gen_dir.join("antiphototaxis"));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("genomestart 1\ntrait 1 0.1 0 0 0 0 0 0 0\nnode 1 1 1 1\n"));
    assert_eq!(read_neat_genome(&text).unwrap(), network(3));
    let paths = set.export_neat_all(&gen_dir).unwrap();
    let names: Vec<String> = paths
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, NEAT_FILE_NAMES);
    let back = ModuleSet::import_neat(&gen_dir, std::array::from_fn(provenance)).unwrap();
    assert_eq!(back, set);
}

#[test]
fn neat_import_names_the_bad_file() {
    let dir = tempfile::tempdir().unwrap();
    sample().export_neat_all(dir.path()).unwrap();
    let attraction = dir.path().join("attraction");
    let text = std::fs::read_to_string(&attraction).unwrap();
    std::fs::write(
        &attraction,
        text.replace("node 27 1 0 2\n", "node 27 1 0 2\nnode 28 1 0 0\n"),
    )
    .unwrap();
    let e = ModuleSet::import_neat(dir.path(), std::array::from_fn(provenance)).unwrap_err();
    assert!(matches!(e, ModuleError::Neat { .. }), "{e:?}");
    has_all(
        &e.to_string(),
        &["attraction", "line 30", "hidden node", "outputs 26-27"],
    );
    std::fs::remove_file(dir.path().join("stop")).unwrap();
    let e = ModuleSet::import_neat(dir.path(), std::array::from_fn(provenance)).unwrap_err();
    assert!(
        matches!(e, ModuleError::Io { .. }) && e.to_string().contains("stop"),
        "{e}"
    );
    // A provenance that does not validate is refused too.
    std::fs::write(&attraction, text).unwrap();
    sample().export_neat(1, dir.path()).unwrap();
    let mut p: [Provenance; 6] = std::array::from_fn(provenance);
    p[4].mission = "nowhere".into();
    let m = ModuleSet::import_neat(dir.path(), p)
        .unwrap_err()
        .to_string();
    has_all(&m, &["`modules[4].provenance.mission`", "nowhere"]);
}
