//! `arlequin render` end to end: the SVG picture (one trajectory per robot, the score of
//! `arlequin eval`'s first run in its title) for a Chocolate PFSM, a network and an Arlequin
//! PFSM, the HTML replay (steps + 1 embedded frames, the state legend, no external resources),
//! and exit code 2 on bad input.

use super::common::{bad_input, json, ok};
use serde_json::Value;
use std::path::Path;

/// Attract, and stop once on black.
const FSM: &str = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";
/// Five robots for five seconds.
const TINY: [&str; 4] = ["--robots", "5", "--duration", "5"];

/// `arlequin render` of FSM on `mission` with seed 7, writing into `dir`; returns its JSON report.
fn render(dir: &Path, mission: &str, extra: &[&str]) -> Value {
    let svg = dir.join("run.svg");
    let html = dir.join("run.html");
    let mut args = vec!["render", "--mission", mission, "--fsm", FSM, "--seed", "7"];
    args.extend(TINY);
    args.extend(extra);
    args.extend([
        "--out",
        svg.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
        "--json",
    ]);
    json(&ok(&args))
}

/// The recording a replay page embeds (its `run-data` JSON).
fn run_data(html: &str) -> Value {
    let open = "<script type=\"application/json\" id=\"run-data\">";
    let start = html.find(open).unwrap() + open.len();
    let end = start + html[start..].find("</script>").unwrap();
    json(&html[start..end])
}

/// The first score of `arlequin eval --runs 1` with the same options.
fn eval_score(mission: &str, extra: &[&str]) -> f64 {
    let mut args = vec![
        "eval",
        "--mission",
        mission,
        "--fsm",
        FSM,
        "--seed",
        "7",
        "--runs",
        "1",
        "--json",
    ];
    args.extend(TINY);
    args.extend(extra);
    json(&ok(&args))["runs"][0]["score"].as_f64().unwrap()
}

/// The value of attribute `name` of the root `<svg>` element.
fn root_attribute<'a>(svg: &'a str, name: &str) -> &'a str {
    let root = &svg[..svg.find('>').unwrap()];
    let start = root.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
    let len = root[start..].find('"').unwrap();
    &root[start..start + len]
}

#[test]
fn svg_has_the_scene_one_trajectory_per_robot_and_evals_score() {
    for (mission, extra) in [
        ("aggregation-xor", &[][..]),
        ("foraging", &["--model", "pseudo-reality"][..]),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let report = render(dir.path(), mission, extra);
        let score = report["score"].as_f64().unwrap();
        assert_eq!(score, eval_score(mission, extra), "{mission}");
        assert_eq!(report["steps"], 50);
        let svg = std::fs::read_to_string(dir.path().join("run.svg")).unwrap();
        assert!(svg.starts_with("<svg"), "{mission}");
        assert!(svg.trim_end().ends_with("</svg>"), "{mission}");
        assert_eq!(svg.matches("<polyline").count(), 5, "{mission}");
        assert_eq!(svg.matches("<svg").count(), 1);
        assert_eq!(svg.matches("</svg>").count(), 1);
        // Twelve walls, five robots with their heading ticks.
        assert_eq!(svg.matches("<line").count(), 12 + 5, "{mission}");
        assert_eq!(
            svg.matches("<circle").count(),
            5 + usize::from(mission == "foraging")
        );
        // Black floor patches: two disks on either mission.
        assert!(svg.contains("fill=\"#000000\""), "{mission}");
        let title_score: f64 = root_attribute(&svg, "data-score").parse().unwrap();
        assert_eq!(title_score, score);
        let title = &svg[svg.find("<title>").unwrap() + 7..svg.find("</title>").unwrap()];
        assert!(
            title.starts_with(&format!("{mission}, seed 7: score ")),
            "{title}"
        );
        let shown: f64 = title.rsplit(' ').next().unwrap().parse().unwrap();
        assert_eq!(shown, score);
    }
}

#[test]
fn html_embeds_every_frame_and_nothing_external() {
    let dir = tempfile::tempdir().unwrap();
    render(dir.path(), "aggregation-xor", &[]);
    let html = std::fs::read_to_string(dir.path().join("run.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for needle in [
        "id=\"play\"",
        "id=\"scrub\"",
        "id=\"speed\"",
        "id=\"legend\"",
    ] {
        assert!(html.contains(needle), "{needle}");
    }
    assert!(!html.contains("src="), "external script or image");
    assert!(!html.contains("href="), "external link");
    let data = run_data(&html);
    let frames = data["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 50 + 1);
    assert_eq!(data["robots"], 5);
    for f in frames {
        assert_eq!(f["p"].as_array().unwrap().len(), 3 * 5);
        let states = f["s"].as_array().unwrap();
        assert_eq!(states.len(), 5);
        assert!(states.iter().all(|s| matches!(s.as_i64(), Some(0 | 1))));
    }
    assert_eq!(
        data["states"],
        serde_json::json!(["state 0: attraction", "state 1: stop"])
    );
    // Frame 0 is the placement, before any step: every robot in its start state.
    assert!(frames[0]["s"].as_array().unwrap().iter().all(|s| s == 0));
}

#[test]
fn a_network_renders_without_states_and_matches_eval() {
    let dir = tempfile::tempdir().unwrap();
    let weights: Vec<String> = (0..50)
        .map(|k| format!("{}", (k % 7) as f64 - 3.0))
        .collect();
    let net = dir.path().join("net.txt");
    std::fs::write(&net, weights.join(" ")).unwrap();
    let net = net.to_str().unwrap();
    let (svg, html) = (dir.path().join("n.svg"), dir.path().join("n.html"));
    let common = ["--mission", "phototaxis", "--network", net, "--seed", "3"];
    let mut args = vec!["render"];
    args.extend(common);
    args.extend(TINY);
    args.extend([
        "--out",
        svg.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&ok(&args));
    let mut args = vec!["eval", "--runs", "1", "--json"];
    args.extend(common);
    args.extend(TINY);
    let eval = json(&ok(&args));
    assert_eq!(report["score"], eval["runs"][0]["score"]);
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(svg.matches("<polyline").count(), 5);
    assert!(svg.contains("id=\"light\""), "phototaxis has its light on");
    let html = std::fs::read_to_string(&html).unwrap();
    assert!(html.contains("\"states\":[]"));
    assert!(html.contains("\"s\":[-1,-1,-1,-1,-1]"));
}

#[test]
fn an_arlequin_fsm_renders_with_its_modules_and_matches_eval() {
    use coordinator::modules::{Module, ModuleSet, N_MODULES, Provenance};
    use sim_core::controllers::neural::Network;
    let dir = tempfile::tempdir().unwrap();
    let modules = (0..N_MODULES)
        .map(|k| {
            let w: [f64; 50] = std::array::from_fn(|j| ((j * 7 + k * 3) % 11) as f64 - 5.0);
            let provenance = Provenance {
                seed: k as u64,
                budget_per_design: 1,
                designs: 1,
                reevaluations: 1,
                design_scores: vec![0.0],
                reevaluation_mean: 0.0,
                mission: "stop".to_owned(),
                model_version: sim_core::MODEL_VERSION,
            };
            Module::new(k, &Network::new(w).unwrap(), provenance)
        })
        .collect();
    let file = dir.path().join("modules.json");
    ModuleSet::new(modules, "test")
        .unwrap()
        .write(&file)
        .unwrap();
    let file = file.to_str().unwrap();
    let fsm = "--nstates 2 --s0 4 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.2 --s1 1";
    let (svg, html) = (dir.path().join("a.svg"), dir.path().join("a.html"));
    let common = [
        "--mission",
        "aggregation-xor",
        "--fsm",
        fsm,
        "--modules",
        file,
    ];
    let mut args = vec!["render"];
    args.extend(common);
    args.extend(TINY);
    args.extend([
        "--out",
        svg.to_str().unwrap(),
        "--html",
        html.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&ok(&args));
    let mut args = vec!["eval", "--runs", "1", "--json"];
    args.extend(common);
    args.extend(TINY);
    assert_eq!(report["score"], json(&ok(&args))["runs"][0]["score"]);
    let html = std::fs::read_to_string(&html).unwrap();
    assert!(
        html.contains("\"states\":[\"state 0: module attraction\",\"state 1: module stop\"]"),
        "state legend"
    );
}

#[test]
fn text_output_names_the_score_and_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("a.svg");
    let mut args = vec!["render", "--mission", "stop", "--fsm", "--nstates 1 --s0 1"];
    args.extend(TINY);
    args.extend(["--out", svg.to_str().unwrap()]);
    let out = ok(&args);
    assert!(out.contains("score "), "{out}");
    assert!(out.contains(&format!("wrote {}", svg.display())), "{out}");
    assert!(!out.contains(".html"), "{out}");
    assert!(svg.exists());
}

#[test]
fn bad_input_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.svg");
    let out = out.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec!["render"];
        args.extend(extra);
        bad_input(&args)
    };
    let e = run(&["--mission", "nope", "--fsm", FSM, "--out", out]);
    assert!(e.contains("unknown mission `nope`"), "{e}");
    let e = run(&["--mission", "stop", "--fsm", "--nstates 9", "--out", out]);
    assert!(e.contains("--fsm"), "{e}");
    let e = run(&[
        "--mission",
        "stop",
        "--fsm",
        "--nstates 1 --s0 1",
        "--out",
        "/no/such/dir/x.svg",
    ]);
    assert!(
        e.contains("--out") && e.contains("no such directory"),
        "{e}"
    );
    let d = dir.path().to_str().unwrap();
    let e = run(&[
        "--mission",
        "stop",
        "--fsm",
        "--nstates 1 --s0 1",
        "--out",
        out,
        "--html",
        d,
    ]);
    assert!(e.contains("--html") && e.contains("is a directory"), "{e}");
    let e = run(&[
        "--mission",
        "stop",
        "--fsm",
        "--nstates 1 --s0 1",
        "--out",
        out,
        "--model",
        "x",
    ]);
    assert!(
        e.contains("'x'") && e.contains("--model") && e.contains("pseudo-reality"),
        "{e}"
    );
    let e = run(&["--mission", "stop", "--out", out]);
    assert!(e.contains("--fsm") || e.contains("--network"), "{e}");
    assert!(!Path::new(out).exists(), "nothing written on bad input");
}

/// The headless Chromium of the machine: `ARLEQUIN_CHROMIUM`, else `chromium` or
/// `chromium-browser` on the PATH.
fn chromium() -> Option<std::path::PathBuf> {
    if let Some(path) = std::env::var_os("ARLEQUIN_CHROMIUM") {
        return Some(path.into());
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

/// The DOM of `page` after its scripts ran in headless Chromium, and Chromium's log.
fn chromium_dom(browser: &Path, dir: &Path, page: &str) -> (String, String) {
    let out = std::process::Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--enable-logging=stderr",
            "--v=0",
            "--virtual-time-budget=2000",
        ])
        .arg(format!("--user-data-dir={}", dir.join("profile").display()))
        .arg("--dump-dom")
        .arg(page)
        .output()
        .expect("chromium runs");
    let log = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "chromium failed: {log}");
    let errors: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("CONSOLE") || l.contains("Uncaught"))
        .collect();
    assert!(errors.is_empty(), "the page logged errors: {errors:#?}");
    (String::from_utf8(out.stdout).unwrap(), log)
}

/// The value of attribute `name` in the first element of `dom` from `from` on.
fn attribute_after<'a>(dom: &'a str, from: usize, name: &str) -> &'a str {
    let key = format!(" {name}=\"");
    let at = from + dom[from..].find(&key).expect(name) + key.len();
    &dom[at..at + dom[at..].find('"').unwrap()]
}

#[test]
fn the_replay_draws_and_plays_in_headless_chromium_without_errors() {
    let Some(browser) = chromium() else {
        // CI installs the browser (.ci/run); there a missing one is a failure, unless .ci/run
        // could not install it and said so in its own visible line (ARLEQUIN_NO_CHROMIUM=1).
        let declared = std::env::var("ARLEQUIN_NO_CHROMIUM").is_ok_and(|v| v == "1");
        assert!(
            std::env::var("CI").is_err() || declared,
            "no chromium on the PATH under CI: .ci/run installs Debian's chromium package"
        );
        eprintln!(
            "skipped: no chromium on the PATH (Debian's chromium package); set ARLEQUIN_CHROMIUM"
        );
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    render(dir.path(), "aggregation-xor", &[]);
    let page = dir.path().join("run.html");
    let html = std::fs::read_to_string(&page).unwrap();
    let data = run_data(&html);

    // Opened at step 30 and playing: the clock, the button and every robot drawn where the
    // embedded frame of the clock's step puts it (the animation may have moved on a little).
    let url = format!("file://{}#step=30&play", page.display());
    let (dom, _) = chromium_dom(&browser, dir.path(), &url);
    let at = dom.find("id=\"clock\">").expect("the clock") + "id=\"clock\">".len();
    let clock = &dom[at..at + dom[at..].find('<').unwrap()];
    let step: usize = clock
        .strip_prefix("step ")
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("clock {clock:?}"));
    assert!(
        (30..=50).contains(&step) && clock.contains("/ 50"),
        "{clock}"
    );
    let bots = dom.find("<g id=\"bots\">").expect("the robots' group");
    assert_eq!(dom[bots..].matches("<circle").count(), 5, "{dom}");
    let frame = &data["frames"][step]["p"];
    let mut from = bots;
    for i in 0..5 {
        from += dom[from..].find("<circle").unwrap() + 1;
        let cx: f64 = attribute_after(&dom, from, "cx").parse().unwrap();
        let cy: f64 = attribute_after(&dom, from, "cy").parse().unwrap();
        assert_eq!(
            cx,
            frame[3 * i].as_f64().unwrap(),
            "robot {i} x at step {step}"
        );
        assert_eq!(
            cy,
            -frame[3 * i + 1].as_f64().unwrap(),
            "robot {i} y at step {step}"
        );
    }
    if step < 50 {
        assert!(dom.contains(">Pause</button>"), "not playing: {clock}");
    }
}
