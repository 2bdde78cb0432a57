//! Tests of the mission file format: the built-in files, the canonical text's round trip (a
//! property test), the refusals, and the geometry checks.

use super::*;
use crate::missions::{MissionId, MissionSpec};
use proptest::prelude::*;

fn circle(x: f64, y: f64, r: f64, boundary: Boundary) -> Region {
    Region::Circle {
        centre: [x, y],
        radius: r,
        boundary,
    }
}

#[test]
fn every_builtin_file_parses_and_its_canonical_text_round_trips() {
    for (id, text) in BUILTIN_FILES {
        let def = MissionDef::parse(text).unwrap_or_else(|e| panic!("{}: {e}", id.name()));
        assert_eq!(def.name, id.name());
        let info = crate::missions::MISSIONS
            .iter()
            .find(|m| m.id == *id)
            .unwrap();
        assert_eq!(def.description, info.description, "{}", id.name());
        assert_eq!(def.duration_s, info.default_duration_s);
        let canonical = def.to_text();
        assert_eq!(MissionDef::parse(&canonical).unwrap(), def);
        assert_eq!(MissionDef::parse(&canonical).unwrap().to_text(), canonical);
        check_geometry(&def, def.robots, 1.0).unwrap_or_else(|e| panic!("{}: {e}", id.name()));
    }
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e3..1e3f64,
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
        Just(0.1 + 0.2),
        Just(5e-324),
    ]
}

fn region() -> impl Strategy<Value = Region> {
    let b = prop_oneof![Just(Boundary::Included), Just(Boundary::Excluded)];
    prop_oneof![
        (finite(), finite(), finite(), b.clone()).prop_map(|(x, y, r, boundary)| Region::Circle {
            centre: [x, y],
            radius: r.abs(),
            boundary
        }),
        (finite(), finite(), finite(), finite(), b.clone()).prop_map(|(a, b2, c, d, boundary)| {
            Region::Rectangle {
                min: [a, b2],
                max: [c, d],
                boundary,
            }
        }),
        (finite(), finite(), finite(), b).prop_map(|(x, y, a, boundary)| Region::HalfPlane {
            point: [x, y],
            normal: [a, 1.0],
            boundary
        }),
        prop::collection::vec((finite(), finite()), 3..6).prop_map(|v| Region::Polygon {
            vertices: v.into_iter().map(|(x, y)| [x, y]).collect()
        }),
    ]
}

proptest! {
    #[test]
    fn the_printer_and_the_parser_round_trip_exactly(
        patches in prop::collection::vec(region(), 0..5),
        weight in finite(),
        offset in finite(),
        robots in 1u32..1000,
    ) {
        let mut def = builtin_def(MissionId::Aac).unwrap().unwrap().clone();
        def.robots = robots;
        def.score.offset = offset;
        def.floor.patches = patches
            .into_iter()
            .map(|region| Patch { colour: Colour::White, region })
            .collect();
        if let Term::RobotsInRegionPerStep { weight: w, .. } = &mut def.score.terms[0] {
            *w = weight;
        }
        let text = def.to_text();
        let back: MissionDef = toml::from_str(&text).unwrap();
        prop_assert_eq!(&back, &def);
        prop_assert_eq!(back.to_text(), text);
    }
}

fn refusal(text: &str) -> String {
    MissionDef::parse(text).unwrap_err()
}

#[test]
fn bad_files_are_refused_with_the_line_the_key_and_what_is_allowed() {
    let aac = builtin_text(MissionId::Aac).unwrap();
    let e = refusal(&aac.replace("radius = 1.2", "radious = 1.2"));
    assert!(
        e.contains("line") && e.contains("radious") && e.contains("radius"),
        "{e}"
    );
    let e = refusal(&aac.replace("shape = \"circle\"", "shape = \"oval\""));
    assert!(
        e.contains("line") && e.contains("oval") && e.contains("circle"),
        "{e}"
    );
    let e = refusal(&aac.replace("arlequin-mission/1", "arlequin-mission/9"));
    assert!(
        e.contains("format") && e.contains("arlequin-mission/1"),
        "{e}"
    );
    let e = refusal(&aac.replace("radius = 0.3, boundary", "radius = -0.3, boundary"));
    assert!(
        e.contains("floor.patches[0].region") && e.contains("radius"),
        "{e}"
    );
    let e = refusal(&aac.replace("robots = 20", "robots = 0"));
    assert!(e.contains("robots") && e.contains("1..="), "{e}");
    let e = refusal(&aac.replace("direction = \"maximise\"", "direction = \"up\""));
    assert!(
        e.contains("up") && e.contains("maximise") && e.contains("minimise"),
        "{e}"
    );
    let e = refusal(&aac.replace("name = \"aac\"", "name = \"My Mission\""));
    assert!(e.contains("name") && e.contains("lower-case"), "{e}");
}

#[test]
fn geometry_that_cannot_work_is_refused() {
    let mut def = builtin_def(MissionId::Aac).unwrap().unwrap().clone();
    def.floor.patches[0].region = circle(5.0, 5.0, 0.3, Boundary::Included);
    let e = check_geometry(&def, 20, 1.0).unwrap_err();
    assert!(
        e.contains("floor.patches[0]") && e.contains("outside"),
        "{e}"
    );
    let mut def = builtin_def(MissionId::Aac).unwrap().unwrap().clone();
    def.placement = PlacementDef::Disc { radius: 0.1 };
    let e = check_geometry(&def, 20, 1.0).unwrap_err();
    assert!(
        e.contains("placement region") && e.contains("20 robots"),
        "{e}"
    );
    // A wall across the arena leaves two parts that robots start in.
    let mut def = builtin_def(MissionId::Aac).unwrap().unwrap().clone();
    def.arena.boxes.push(BoxDef {
        centre: [0.0, 0.0],
        size: [0.05, 2.6],
        angle_deg: 0.0,
        height: 0.2,
        after_placement: false,
    });
    let e = check_geometry(&def, 20, 1.0).unwrap_err();
    assert!(
        e.contains("2 separate parts") && e.contains("trapped"),
        "{e}"
    );
}

#[test]
fn a_polygon_arena_holds_its_robots() {
    // A 2 m square of walls, placement in a rectangle, no light.
    let text = builtin_text(MissionId::Aac)
        .unwrap()
        .replace("name = \"aac\"", "name = \"square\"")
        .replace(
            "shape = \"dodecagon\"\nscale = 1.0",
            "shape = \"polygon\"\nvertices = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]\nthickness = 0.02\nheight = 0.1",
        )
        .replace(
            "[placement]\nshape = \"disc\"\nradius = 1.2",
            "[placement]\nshape = \"rectangle\"\nmin = [-0.9, -0.9]\nmax = [0.9, 0.9]",
        );
    let def = MissionDef::parse(&text).unwrap();
    check_geometry(&def, 20, 1.0).unwrap();
    let spec = MissionSpec {
        robots: 20,
        ticks: 600,
        ..MissionSpec::new(MissionId::Aac)
    };
    let mission = crate::missions::MissionKind::Data(DataMission::new(&def, &spec, 3));
    let fsm = crate::controllers::pfsm::parse_config("--nstates 1 --s0 0 --rwm0 50").unwrap();
    let controllers = vec![crate::controllers::pfsm::Pfsm::new(&fsm); 20];
    let mut sim =
        crate::Simulation::new(mission, controllers, crate::ModelParams::DESIGN, 3).unwrap();
    for p in &sim.world().pos {
        assert!(p.x.abs() <= 0.9 && p.y.abs() <= 0.9, "{p}");
    }
    sim.run(600);
    for p in &sim.world().pos {
        assert!(p.x.abs() < 0.99 && p.y.abs() < 0.99, "left the square: {p}");
    }
    // Too many robots for the placement rectangle are refused.
    let e = check_geometry(&def, 2000, 1.0).unwrap_err();
    assert!(e.contains("2000 robots"), "{e}");
}

#[test]
fn a_spec_with_other_robots_checks_the_geometry_again() {
    let spec = |robots| MissionSpec {
        robots,
        ..MissionSpec::new(MissionId::Aac)
    };
    assert!(spec(20).check_geometry().is_ok() && spec(200).check_geometry().is_ok());
    let e = spec(3000).check_geometry().unwrap_err();
    assert!(
        e.contains("mission `aac`") && e.contains("3000 robots"),
        "{e}"
    );
    // Missions written in Rust have no file to check.
    let stop = MissionSpec {
        robots: 3000,
        ..MissionSpec::new(MissionId::Stop)
    };
    assert!(stop.check_geometry().is_ok());
}
